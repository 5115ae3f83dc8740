//! What every case measures with: the reference data under `shared/reference/`, why a case could not be
//! measured, the probes sampled at a fixed interval, and where the paddle rests.

use crate::scene::Scene;
use crate::sph::{Flume, SimError};
use std::path::{Path, PathBuf};

/// Gravity (m/s²) of the theories the cases compare with.
pub(super) const G: f64 = 9.81;

/// Why a case could not be measured.
#[derive(Debug, thiserror::Error)]
pub enum CaseError {
    #[error("{path}: {source} (the reference data live in ../shared/reference)")]
    Reference {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{0}")]
    Sim(#[from] SimError),
    #[error("{0}")]
    Setup(String),
}

/// Read a reference file under `reference_dir`.
pub fn reference(reference_dir: &Path, rel: &str) -> Result<String, CaseError> {
    let path = reference_dir.join(rel);
    std::fs::read_to_string(&path).map_err(|source| CaseError::Reference { path, source })
}

/// Every probe sampled every `dt_out` to `t_end`: times, one column per probe, and the steps taken.
pub fn sample(
    scene: &Scene,
    dt_out: f64,
    t_end: f64,
) -> Result<(Vec<f64>, Vec<Vec<f64>>, u64), SimError> {
    sample_with(scene, dt_out, t_end, |_| {})
}

/// [`sample`], handing the flume to `at_sample` after each sample, for measures that no probe kind makes.
pub fn sample_with(
    scene: &Scene,
    dt_out: f64,
    t_end: f64,
    mut at_sample: impl FnMut(&Flume),
) -> Result<(Vec<f64>, Vec<Vec<f64>>, u64), SimError> {
    let mut flume = scene.flume();
    let mut t = vec![];
    let mut cols = vec![vec![]; scene.probes.len()];
    let n = (t_end / dt_out).round() as usize;
    for k in 0..=n {
        flume.advance_to((k as f64 * dt_out).min(t_end))?;
        let o = flume.observe(&scene.probes);
        t.push(o.t_s);
        for (c, v) in cols.iter_mut().zip(o.values) {
            c.push(v);
        }
        at_sample(&flume);
    }
    Ok((t, cols, flume.stats().steps))
}

/// The paddle's rest abscissa (m), 0 without a paddle: where a paddle-made wave starts from.
pub(super) fn paddle_rest_x_m(scene: &Scene) -> f64 {
    scene
        .geometry
        .tank
        .paddle
        .as_ref()
        .map_or(0.0, |p| p.x_rest_m)
}
