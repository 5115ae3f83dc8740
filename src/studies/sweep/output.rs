//! What a sweep writes and prints: `sweep.csv`, `sweep.json`, the chart `sweep.svg`, and a line per point.

use super::case::SweepCase;
use super::point::{mark_pareto, Point};
use super::variants::VARIANTS;
use crate::studies::chart::{curve, decades, loglog, Frame};
use std::path::{Path, PathBuf};

/// `sweep.csv`: one row per point.
pub fn csv(points: &[Point]) -> String {
    let mut s = String::from(
        "case,variant,dx_m,scale,per_scale,particles,wall_s,steps,error,pareto,status,worker\n",
    );
    for p in points {
        s += &format!(
            "{},{},{},{},{},{},{:.3},{},{},{},\"{}\",{}\n",
            p.case,
            p.variant,
            p.dx_m,
            p.scale,
            p.per_scale,
            p.particles,
            p.wall_s,
            p.steps.map_or(String::new(), |n| n.to_string()),
            p.error,
            p.pareto,
            p.status.replace('"', "'"),
            p.worker
        );
    }
    s
}

const COLOURS: &[(u8, u8, u8)] = &[
    (31, 119, 180),
    (255, 127, 14),
    (44, 160, 44),
    (214, 39, 40),
    (148, 103, 189),
    (140, 86, 75),
    (227, 119, 194),
];

/// Error against wall time, log–log, one colour per variant (points joined by resolution), the Pareto front
/// as a black line; failed runs are listed in the caption's corner, not drawn.
pub fn chart(points: &[Point], title: &str, out: &Path) -> Result<(), String> {
    use plotters::prelude::*;
    let e = |e: &dyn std::fmt::Display| format!("chart {}: {e}", out.display());
    let ok: Vec<&Point> = points
        .iter()
        .filter(|p| p.error.is_finite() && p.error > 0.0)
        .collect();
    if ok.is_empty() {
        return Err(format!("chart {}: no point ran", out.display()));
    }
    let (w0, w1) = ok.iter().fold((f64::MAX, f64::MIN), |(a, b), p| {
        (a.min(p.wall_s), b.max(p.wall_s))
    });
    let (e0, e1) = ok.iter().fold((f64::MAX, f64::MIN), |(a, b), p| {
        (a.min(p.error), b.max(p.error))
    });
    let frame = Frame {
        caption: title,
        caption_px: 18,
        x: decades(w0.max(1e-3), w1.max(1e-3)),
        y: decades(e0, e1),
        x_desc: "wall time (s)",
        y_desc: "error (relative)",
        legend: SeriesLabelPosition::UpperRight,
    };
    loglog(out, &frame, &e, |chart| {
        for (k, name) in VARIANTS.iter().enumerate() {
            let mut pts: Vec<(f64, f64)> = ok
                .iter()
                .filter(|p| p.variant == *name)
                .map(|p| (p.wall_s, p.error))
                .collect();
            if pts.is_empty() {
                continue;
            }
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            let (r, g, b) = COLOURS[k % COLOURS.len()];
            curve(chart, pts, RGBColor(r, g, b), 1, 4, *name, &e)?;
        }
        let mut front: Vec<(f64, f64)> = ok
            .iter()
            .filter(|p| p.pareto)
            .map(|p| (p.wall_s, p.error))
            .collect();
        front.sort_by(|a, b| a.0.total_cmp(&b.0));
        chart
            .draw_series(LineSeries::new(front.clone(), BLACK.stroke_width(2)))
            .map_err(|x| e(&x))?
            .label("Pareto front")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(2)));
        chart
            .draw_series(
                front
                    .iter()
                    .map(|&p| Circle::new(p, 7, BLACK.stroke_width(1))),
            )
            .map_err(|x| e(&x))?;
        Ok(())
    })
}

/// Where a sweep writes: `DIR/sweep.csv`, `DIR/sweep.json`, `DIR/sweep.svg`.
pub fn outputs(dir: &Path) -> (PathBuf, PathBuf, PathBuf) {
    (
        dir.join("sweep.csv"),
        dir.join("sweep.json"),
        dir.join("sweep.svg"),
    )
}

/// Mark the Pareto front of `points` and write them as `sweep.csv`, `sweep.json` and `sweep.svg` in `out`.
pub(super) fn write_outputs(
    case: SweepCase,
    points: &mut [Point],
    out: &Path,
) -> Result<(PathBuf, PathBuf, PathBuf), String> {
    mark_pareto(points);
    let (csv_path, json_path, svg_path) = outputs(out);
    crate::run::write_atomic(&csv_path, csv(points).as_bytes()).map_err(|e| e.to_string())?;
    crate::run::write_atomic(
        &json_path,
        &serde_json::to_vec_pretty(points).expect("points serialise"),
    )
    .map_err(|e| e.to_string())?;
    let title = format!(
        "{}: {} against wall time ({} threads)",
        case.name(),
        case.metric(),
        rayon::current_num_threads()
    );
    chart(points, &title, &svg_path)?;
    Ok((csv_path, json_path, svg_path))
}

/// A point as `sweep.json` holds it.
#[derive(serde::Deserialize)]
struct SavedPoint {
    case: String,
    variant: String,
    dx_m: f64,
    scale: String,
    per_scale: f64,
    particles: usize,
    wall_s: f64,
    #[serde(default)]
    steps: Option<u64>,
    // NaN is written as null.
    error: Option<f64>,
    status: String,
    #[serde(default = "local")]
    worker: String,
}

fn local() -> String {
    "local".into()
}

/// Draw `dir/sweep.svg` again from `dir/sweep.json` (a chart made before its drawing changed), with `threads` in
/// the title as the sweep ran. Refuses a file of unknown cases or variants, naming it.
pub fn redraw(dir: &Path, threads: usize) -> Result<PathBuf, String> {
    let (_, json_path, svg_path) = outputs(dir);
    let text =
        std::fs::read_to_string(&json_path).map_err(|e| format!("{}: {e}", json_path.display()))?;
    let saved: Vec<SavedPoint> =
        serde_json::from_str(&text).map_err(|e| format!("{}: {e}", json_path.display()))?;
    let bad = |what: &str, v: &str| format!("{}: unknown {what} {v:?}", json_path.display());
    let mut case = None;
    let mut points = vec![];
    for p in saved {
        let c = SweepCase::parse(&p.case).ok_or_else(|| bad("case", &p.case))?;
        case = Some(c);
        let variant = super::VARIANTS
            .iter()
            .find(|v| **v == p.variant)
            .copied()
            .ok_or_else(|| bad("variant", &p.variant))?;
        let scale = crate::studies::accuracy::SCALES
            .iter()
            .find(|s| **s == p.scale)
            .copied()
            .ok_or_else(|| bad("scale", &p.scale))?;
        points.push(Point {
            case: c.name(),
            variant,
            dx_m: p.dx_m,
            scale,
            per_scale: p.per_scale,
            particles: p.particles,
            wall_s: p.wall_s,
            steps: p.steps,
            error: p.error.unwrap_or(f64::NAN),
            status: p.status,
            pareto: false,
            worker: p.worker,
        });
    }
    let case = case.ok_or_else(|| format!("{}: no points", json_path.display()))?;
    super::mark_pareto(&mut points);
    let title = format!(
        "{}: {} against wall time ({threads} threads)",
        case.name(),
        case.metric()
    );
    chart(&points, &title, &svg_path)?;
    Ok(svg_path)
}

/// The line `sphflume sweep` prints for a point.
pub fn point_line(p: &Point) -> String {
    format!(
        "{} {:<22} dx = {:<8} {:>7} particles {:>9.2} s  error {:.4}  {}{}",
        p.case,
        p.variant,
        p.dx_m,
        p.particles,
        p.wall_s,
        p.error,
        p.status,
        if p.worker == "local" {
            String::new()
        } else {
            format!("  (worker {})", p.worker)
        }
    )
}
