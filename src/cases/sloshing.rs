//! A closed tank's free sloshing: the first mode's period against linear theory, and its amplitude.

use super::analysis::zero_crossing_period;
use super::measure::{sample, CaseError};
use crate::scene::Scene;

/// A closed tank's free sloshing in its first mode.
#[derive(Clone, Debug)]
pub struct Sloshing {
    /// Mean zero up-crossing period at each probe (s), over the free oscillation.
    pub periods_s: Vec<f64>,
    /// Linear theory's first-mode period: ω² = g k tanh kd, k = π/W, W the fluid's width, d its depth.
    pub period_theory_s: f64,
    /// The probes' errors against it, relative.
    pub period_errors: Vec<f64>,
    /// Half the largest crest-to-trough range over the free oscillation at each probe (m).
    pub amplitudes_m: Vec<f64>,
    /// The mode's k d.
    pub kd: f64,
    /// Time steps taken.
    pub steps: u64,
}

/// Run a sloshing scene (one fluid block between the paddle and the far wall, surface-elevation probes) to its
/// end time and measure the period of the free oscillation after `free_from_s`, when the paddle stands still.
pub fn sloshing(scene: &Scene, free_from_s: f64) -> Result<Sloshing, CaseError> {
    let [block] = &scene.geometry.fluid[..] else {
        return Err(CaseError::Setup("one fluid block is needed".into()));
    };
    if scene.probes.is_empty() {
        return Err(CaseError::Setup(
            "a surface_elevation probe is needed".into(),
        ));
    }
    let (w, d) = (block.width_m, block.height_m);
    let k = std::f64::consts::PI / w;
    let g = scene.params.gravity_m_s2[0].hypot(scene.params.gravity_m_s2[1]);
    let period_theory_s = 2.0 * std::f64::consts::PI / (g * k * (k * d).tanh()).sqrt();
    let t_end = scene.end_time_s;
    let (t, cols, steps) = sample(scene, scene.output_interval_s, t_end)?;
    let periods_s: Vec<f64> = cols
        .iter()
        .map(|e| zero_crossing_period(&t, e, free_from_s, t_end).unwrap_or(f64::NAN))
        .collect();
    let amplitudes_m = cols
        .iter()
        .map(|e| {
            let free = t
                .iter()
                .zip(e)
                .filter(|(&t, _)| t >= free_from_s)
                .map(|(_, &v)| v);
            let (lo, hi) = free.fold((f64::MAX, f64::MIN), |(lo, hi), v| (lo.min(v), hi.max(v)));
            0.5 * (hi - lo)
        })
        .collect();
    Ok(Sloshing {
        period_errors: periods_s
            .iter()
            .map(|p| (p - period_theory_s) / period_theory_s)
            .collect(),
        periods_s,
        period_theory_s,
        amplitudes_m,
        kd: k * d,
        steps,
    })
}
