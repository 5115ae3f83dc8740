//! Speed against accuracy: one validation case over resolutions and method variants, each point's wall time
//! and its error against the case's reference (the metric of its validation test, from [`crate::cases`]), as
//! CSV and an SVG chart of error against wall time with the Pareto front marked.
//!
//! This module is the caller's clock (`std::time::Instant`), not the core's.
//!
//! The parts: [`SweepCase`] (what is run and how its error is measured), [`Variant`] (the method overrides),
//! [`Point`] (one run, timed, and the Pareto front), the outputs (CSV, JSON, chart); here, the sweep itself and
//! its [`Runner`]s.

mod case;
mod output;
mod point;
#[cfg(test)]
mod tests;
mod variants;

pub use case::{SweepCase, CASES};
pub use output::{chart, csv, outputs, point_line, redraw};
pub use point::{mark_pareto, point_from_text, run_point, Point};
pub use variants::{variant, Variant, VARIANTS};

use output::write_outputs;
use std::path::PathBuf;

/// What `sphflume sweep` was asked.
pub struct SweepArgs {
    pub case: String,
    pub dx: Option<Vec<f64>>,
    pub variants: Option<Vec<String>>,
    pub out: PathBuf,
    /// Where the case's shipped scene is read (built in by default).
    pub scenes: crate::scene::ShippedScenes,
    pub reference_dir: Option<PathBuf>,
}

/// Runs a sweep's points: [`Local`] in this process, or spread over `sphflume worker`s (`bus::workers`).
/// `run` gets `(dx, variant)` pairs and returns their points in the same order (or the first error, as a local
/// run would), calling `done` for each point as it completes.
pub trait Runner {
    fn run(
        &mut self,
        case: SweepCase,
        a: &SweepArgs,
        jobs: &[(f64, String)],
        done: &mut dyn FnMut(&Point),
    ) -> Result<Vec<Point>, String>;
}

/// Every point here, one after another, in the current rayon pool.
pub struct Local;

impl Runner for Local {
    fn run(
        &mut self,
        case: SweepCase,
        a: &SweepArgs,
        jobs: &[(f64, String)],
        done: &mut dyn FnMut(&Point),
    ) -> Result<Vec<Point>, String> {
        let mut points = vec![];
        for (dx, v) in jobs {
            let p = run_point(case, &a.scenes, a.reference_dir.as_deref(), *dx, v)?;
            done(&p);
            points.push(p);
        }
        Ok(points)
    }
}

/// Run a sweep, printing a line per point, and write its CSV, JSON and chart. Every resolution runs with the
/// defaults; the variants run at every resolution too.
pub fn sweep_cli(a: &SweepArgs, say: impl FnMut(&str)) -> Result<Vec<Point>, String> {
    sweep_cli_with(a, &mut Local, say)
}

/// [`sweep_cli`] with its points run by `runner`.
pub fn sweep_cli_with(
    a: &SweepArgs,
    runner: &mut dyn Runner,
    mut say: impl FnMut(&str),
) -> Result<Vec<Point>, String> {
    let case = SweepCase::parse(&a.case)
        .ok_or_else(|| format!("unknown case {:?}; known: {}", a.case, CASES.join(", ")))?;
    let dxs = a.dx.clone().unwrap_or_else(|| case.default_dx());
    if dxs.is_empty() || dxs.iter().any(|d| !(d.is_finite() && *d > 0.0)) {
        return Err("--dx: spacings must be positive".into());
    }
    let variants: Vec<String> = a
        .variants
        .clone()
        .unwrap_or_else(|| VARIANTS.iter().map(|s| s.to_string()).collect());
    for v in &variants {
        if !VARIANTS.contains(&v.as_str()) {
            return Err(format!(
                "--variants: unknown {v:?}; known: {}",
                VARIANTS.join(", ")
            ));
        }
    }
    std::fs::create_dir_all(&a.out).map_err(|e| format!("{}: {e}", a.out.display()))?;
    let jobs: Vec<(f64, String)> = variants
        .iter()
        .flat_map(|v| dxs.iter().map(move |&dx| (dx, v.clone())))
        .collect();
    // The outputs are rewritten after every point, so a long sweep stopped part-way keeps what it measured.
    let mut so_far: Vec<Point> = vec![];
    let mut points = runner.run(case, a, &jobs, &mut |p| {
        say(&point_line(p));
        so_far.push(p.clone());
        let _ = write_outputs(case, &mut so_far, &a.out);
    })?;
    let (csv_path, json_path, svg_path) = write_outputs(case, &mut points, &a.out)?;
    say(&format!(
        "wrote {}, {}, {}",
        csv_path.display(),
        json_path.display(),
        svg_path.display()
    ));
    Ok(points)
}
