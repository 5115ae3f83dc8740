//! The one log–log chart frame of the studies, so that the sweep's chart (error against wall time) and the
//! neighbour-search chart (time of one search against N) read alike: a 900 × 640 SVG with a caption, both axes
//! labelled in decades, the caller's curves, and a legend.
//!
//! plotters' SVG backend writes text as SVG `<text>` elements, laid out with the font of [`register_font`].

use plotters::coord::cartesian::Cartesian2d;
use plotters::prelude::*;
use std::fmt::Display;
use std::ops::Range;
use std::path::Path;

/// Register DejaVu Sans (from the `dejavu` crate: the font's bytes, under its free licence) as `sans-serif`, once.
/// plotters lays text out with it in every backend: the PNG backend draws its glyphs, the SVG backend measures
/// them. No system fonts or C libraries are involved. Every chart calls this before drawing.
pub fn register_font() {
    static FONT: std::sync::Once = std::sync::Once::new();
    FONT.call_once(|| {
        // The bytes are a valid font built into the binary: registration cannot fail for want of a file, and a
        // failure would show as the chart's own font error.
        let _ = plotters::style::register_font(
            "sans-serif",
            FontStyle::Normal,
            dejavu::sans::regular(),
        );
    });
}

/// The plotting area the curves are drawn on: log x against log y.
pub type LogLog<'a, 'b> =
    ChartContext<'a, SVGBackend<'b>, Cartesian2d<LogCoord<f64>, LogCoord<f64>>>;

/// What the frame says around the curves.
pub struct Frame<'a> {
    pub caption: &'a str,
    /// The caption's font size (px).
    pub caption_px: i32,
    pub x: Range<f64>,
    pub y: Range<f64>,
    pub x_desc: &'a str,
    pub y_desc: &'a str,
    /// Where the legend goes (the corner the curves leave free).
    pub legend: SeriesLabelPosition,
}

/// The whole decades around `lo..hi` (both positive): the axis range that puts a labelled tick at each end.
///
/// Widened by a part in 10⁶: plotters finds its first tick as 10^⌈log₁₀ start⌉, and log₁₀ 0.1 rounds to
/// −0.99999…, so a range starting exactly at 0.1 lost its ticks below 1 (a chart with a single y label).
pub fn decades(lo: f64, hi: f64) -> Range<f64> {
    10f64.powf(lo.log10().floor()) * (1.0 - 1e-6)..10f64.powf(hi.log10().ceil()) * (1.0 + 1e-6)
}

/// Draw `frame` into the SVG file `out` (its folder created if missing), then `curves` on it, then the legend
/// of the series they labelled. Every plotters or file error is worded by `err`, the caller's.
pub fn loglog(
    out: &Path,
    frame: &Frame,
    err: &dyn Fn(&dyn Display) -> String,
    curves: impl FnOnce(&mut LogLog) -> Result<(), String>,
) -> Result<(), String> {
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|x| err(&x))?;
    }
    register_font();
    let root = SVGBackend::new(out, (900, 640)).into_drawing_area();
    root.fill(&WHITE).map_err(|x| err(&x))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(frame.caption, ("sans-serif", frame.caption_px))
        .margin(16)
        .x_label_area_size(48)
        .y_label_area_size(72)
        .build_cartesian_2d(frame.x.clone().log_scale(), frame.y.clone().log_scale())
        .map_err(|x| err(&x))?;
    chart
        .configure_mesh()
        .x_desc(frame.x_desc)
        .y_desc(frame.y_desc)
        // Enough labels that a range within one or two decades still gets several (1, 2, 5 of each decade).
        .x_labels(12)
        .y_labels(12)
        .x_label_formatter(&tick)
        .y_label_formatter(&tick)
        .draw()
        .map_err(|x| err(&x))?;
    curves(&mut chart)?;
    chart
        .configure_series_labels()
        .position(frame.legend.clone())
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(|x| err(&x))?;
    root.present().map_err(|x| err(&x))?;
    Ok(())
}

/// A log axis's tick label to two significant digits, plain between 0.001 and 10⁵ (`0.02`, `150`), else in
/// exponent form (`2e-5`): `{:.0e}` alone printed 95 and 100 both as `1e2`.
pub fn tick(v: &f64) -> String {
    let a = v.abs();
    if !(1e-3..1e5).contains(&a) {
        return format!("{v:.1e}").replace(".0e", "e");
    }
    let decimals = (1 - a.log10().floor() as i32).max(0) as usize;
    let s = format!("{v:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// One labelled curve: `pts` joined by a line `width` px wide, a dot of `radius` px at each, and its legend
/// entry (a 2 px line in its colour).
pub fn curve(
    chart: &mut LogLog,
    pts: Vec<(f64, f64)>,
    colour: RGBColor,
    width: u32,
    radius: i32,
    label: impl Into<String>,
    err: &dyn Fn(&dyn Display) -> String,
) -> Result<(), String> {
    chart
        .draw_series(LineSeries::new(pts.clone(), colour.stroke_width(width)))
        .map_err(|x| err(&x))?
        .label(label)
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2)));
    chart
        .draw_series(pts.iter().map(|&p| Circle::new(p, radius, colour.filled())))
        .map_err(|x| err(&x))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::tick;

    #[test]
    fn ticks_are_short_and_distinct() {
        let labels: Vec<String> = [0.02, 0.05, 0.15, 1.0, 95.0, 100.0, 2e-5, 3e6]
            .iter()
            .map(tick)
            .collect();
        assert_eq!(
            labels,
            ["0.02", "0.05", "0.15", "1", "95", "100", "2e-5", "3e6"]
        );
    }
}
