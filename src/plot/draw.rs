//! One chart drawn through plotters into SVG or PNG (by the file's extension): the simulation's curves as
//! lines, the published ones as points, a legend, both axes labelled with their units.
//!
//! Text is laid out (and in PNG drawn) with the font the studies' charts register (`studies::chart`).

use super::Chart;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

const SIZE: (u32, u32) = (960, 540);

/// Draw `chart` into `file` (`.svg` or `.png`), atomically: a temporary file renamed into place.
pub(super) fn chart(chart: &Chart, file: &Path) -> Result<(), String> {
    crate::studies::chart::register_font();
    let tmp = file.with_extension(format!(
        "{}.partial",
        file.extension().and_then(|e| e.to_str()).unwrap_or("")
    ));
    match file.extension().and_then(|e| e.to_str()) {
        Some("svg") => {
            let root = SVGBackend::new(&tmp, SIZE).into_drawing_area();
            draw(chart, &root)?;
            root.present().map_err(|e| e.to_string())?;
        }
        Some("png") => {
            // The bitmap encoder picks the format from the extension, so the temporary keeps `.png` last.
            let tmp = file.with_extension("partial.png");
            {
                let root = BitMapBackend::new(&tmp, SIZE).into_drawing_area();
                draw(chart, &root)?;
                root.present().map_err(|e| e.to_string())?;
            }
            return std::fs::rename(&tmp, file).map_err(|e| e.to_string());
        }
        _ => return Err("a chart is .svg or .png".into()),
    }
    std::fs::rename(&tmp, file).map_err(|e| e.to_string())
}

/// The ranges of every curve's points, padded by 5 % (and made non-empty when a curve is flat).
fn ranges(chart: &Chart) -> (std::ops::Range<f64>, std::ops::Range<f64>) {
    let pts = chart.curves.iter().flat_map(|c| c.points.iter());
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(x, y) in pts {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    if x0 > x1 {
        return (0.0..1.0, 0.0..1.0);
    }
    let pad = |a: f64, b: f64| {
        let d = if b > a {
            0.05 * (b - a)
        } else {
            0.5 * a.abs().max(1e-9)
        };
        (a - d)..(b + d)
    };
    (pad(x0, x1), pad(y0, y1))
}

fn draw<DB: DrawingBackend>(chart: &Chart, root: &DrawingArea<DB, Shift>) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(err)?;
    let (x, y) = ranges(chart);
    let mut c = ChartBuilder::on(root)
        .caption(&chart.title, ("sans-serif", 22))
        .margin(16)
        .x_label_area_size(44)
        .y_label_area_size(80)
        .build_cartesian_2d(x, y)
        .map_err(err)?;
    c.configure_mesh()
        .x_desc("t (s)")
        .y_desc(chart.y_desc.as_str())
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        .draw()
        .map_err(err)?;
    for (k, curve) in chart.curves.iter().enumerate() {
        let colour = Palette99::pick(k).to_rgba();
        if curve.reference {
            c.draw_series(
                curve
                    .points
                    .iter()
                    .map(|&p| Circle::new(p, 3, BLACK.stroke_width(1))),
            )
            .map_err(err)?
            .label(curve.label.as_str())
            .legend(|(x, y)| Circle::new((x + 10, y), 3, BLACK.stroke_width(1)));
        } else {
            c.draw_series(LineSeries::new(
                curve.points.iter().copied(),
                colour.stroke_width(2),
            ))
            .map_err(err)?
            .label(curve.label.as_str())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
            });
        }
    }
    c.configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .position(SeriesLabelPosition::UpperRight)
        .draw()
        .map_err(err)?;
    Ok(())
}
