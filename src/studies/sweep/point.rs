//! One point of a sweep: the case's scene at one spacing with one variant, run and timed (the caller's clock,
//! `std::time::Instant`), and the Pareto front of the points.

use super::case::SweepCase;
use super::variants::{variant, VARIANTS};
use crate::cases::CaseError;
use crate::scene::Scene;
use serde::Serialize;
use std::path::Path;
use std::time::Instant;

/// One point of a sweep.
#[derive(Clone, Debug, Serialize)]
pub struct Point {
    pub case: &'static str,
    pub variant: &'static str,
    pub dx_m: f64,
    /// The length resolution is counted in ([`crate::studies::accuracy::resolution_scale`]) and particles per it
    /// (e.g. H/dx), so that `run --target-error` can carry a point to another scene.
    pub scale: &'static str,
    pub per_scale: f64,
    pub particles: usize,
    pub wall_s: f64,
    /// Time steps the run took (a cost that does not depend on the machine); none when the run failed.
    pub steps: Option<u64>,
    /// The case's error (relative); NaN when the run failed.
    pub error: f64,
    /// "ok", or the typed failure the core reported.
    pub status: String,
    /// On the Pareto front of (wall time, error) among the points that ran.
    pub pareto: bool,
    /// Where it ran: `local`, or the id of the `sphflume worker` that ran it.
    pub worker: String,
}

/// Run one point: the case's scene at `dx` with `variant`, in the current rayon pool.
pub fn run_point(
    case: SweepCase,
    scenes: &crate::scene::ShippedScenes,
    reference_dir: Option<&Path>,
    dx: f64,
    variant_name: &str,
) -> Result<Point, String> {
    let (file, sets) = case.scene();
    let (path, text) = scenes.read(file).map_err(|e| e.to_string())?;
    point_from_text(case, &path, &text, &sets, reference_dir, dx, variant_name)
}

/// [`run_point`] of a scene already read: `path` names it (and is where files it refers to are looked for),
/// `case_sets` are the case's overrides. The one code path of a point, local or on a `sphflume worker`.
pub fn point_from_text(
    case: SweepCase,
    path: &Path,
    text: &str,
    case_sets: &[String],
    reference_dir: Option<&Path>,
    dx: f64,
    variant_name: &str,
) -> Result<Point, String> {
    let mut sets = case_sets.to_vec();
    sets.push(format!("sph.dx_m={dx}"));
    let base = Scene::from_text(path, text, &sets).map_err(|e| e.to_string())?;
    let v = variant(
        variant_name,
        dx,
        base.params.c0_m_s,
        base.params.h_m / base.params.dx_m,
    )
    .ok_or_else(|| {
        format!(
            "unknown variant {variant_name:?}; known: {}",
            VARIANTS.join(", ")
        )
    })?;
    sets.extend(v.sets.iter().cloned());
    let (scale, length) = crate::studies::accuracy::resolution_scale(&base);
    // A variant this case's scene refuses is a row of the sweep (its reason in `status`), not the sweep's end.
    let scene = match Scene::from_text(path, text, &sets) {
        Ok(s) => s,
        Err(e) => {
            return Ok(Point {
                case: case.name(),
                variant: v.name,
                dx_m: dx,
                scale,
                per_scale: length / dx,
                particles: 0,
                wall_s: 0.0,
                steps: None,
                error: f64::NAN,
                status: format!("refused: {e}"),
                pareto: false,
                worker: "local".into(),
            })
        }
    };
    let particles = crate::sph::Particles::layout(&scene.geometry, &scene.params).len();
    let t0 = Instant::now();
    let r = case.error(&scene, reference_dir);
    let wall_s = t0.elapsed().as_secs_f64();
    let (error, steps, status) = match r {
        Ok((e, steps)) => (e, Some(steps), "ok".to_string()),
        Err(CaseError::Sim(e)) => (f64::NAN, None, e.to_string()),
        Err(e) => return Err(e.to_string()),
    };
    Ok(Point {
        case: case.name(),
        variant: v.name,
        dx_m: dx,
        scale,
        per_scale: length / dx,
        particles,
        wall_s,
        steps,
        error,
        status,
        pareto: false,
        worker: "local".into(),
    })
}

/// Mark the points no other point beats in both wall time and error.
pub fn mark_pareto(points: &mut [Point]) {
    let ok: Vec<(f64, f64)> = points.iter().map(|p| (p.wall_s, p.error)).collect();
    for (i, p) in points.iter_mut().enumerate() {
        p.pareto = p.error.is_finite()
            && !ok.iter().enumerate().any(|(j, &(w, e))| {
                j != i
                    && e.is_finite()
                    && w <= p.wall_s
                    && e <= p.error
                    && (w < p.wall_s || e < p.error)
            });
    }
}
