//! The dam break's surge front against Martin & Moyce (1952), on the laboratory's clock: the simulated time is
//! delayed by the time their gate took to clear the column, one value for their apparatus.

use super::analysis::{best_gate_shift, front_rms_error};
use super::measure::{reference, CaseError, G};
use crate::scene::Scene;
use crate::sph::ProbeKind;
use std::path::Path;

/// Martin & Moyce's column width a (2.25 in): both of their columns, n² = 1 and 2, stood in the same apparatus.
pub const MARTIN_MOYCE_A_M: f64 = 0.05715;

/// The delay (s) of the laboratory's clock behind an instantaneous release: their gate took time to clear the
/// column, and the front they timed from the release signal starts late by about that. One value for the
/// apparatus, used for both columns, every resolution and every method (the sweeps, the stability map).
///
/// It was fitted once, on 2026-12-20, as the delay that minimises the sum of the two shipped scenes' squared RMS
/// front errors (`dam_break_martin_moyce.toml`, `dam_break_zheng2012.toml`, as shipped), on a 0.25 ms grid: 11.25
/// ms, where the errors are 3.84 % (n² = 1) and 1.56 % (n² = 2). Each column alone fits 10.75 and 11.5 ms, and
/// `cargo test --test validation -- dam_break --nocapture` prints each run's own best beside this one. In each
/// column's time unit it is ΔT = 0.147 (n² = 1) and 0.208 (n² = 2), about the 0.1–0.2 that published comparisons
/// use.
pub const MARTIN_MOYCE_GATE_DELAY_S: f64 = 0.01125;

/// The delays a run's own best fit is searched over (s). A best fit at either end is a miss: the delay would
/// then be set by the range, not by the run.
pub const GATE_DELAY_RANGE_S: f64 = 0.02;

/// `(T, Z)` points of a Martin & Moyce table. The n² = 1 file lists up to three transcriptions of T per Z:
/// their mean is used, as its header says.
pub fn martin_moyce(text: &str, t_first: bool) -> Vec<(f64, f64)> {
    text.lines()
        .filter(|l| !l.starts_with('#') && l.chars().next().is_some_and(|c| c.is_ascii_digit()))
        .filter_map(|l| {
            let v: Vec<Option<f64>> = l.split(',').map(|s| s.trim().parse().ok()).collect();
            if t_first {
                Some((v.first().copied()??, v.get(1).copied()??))
            } else {
                let ts: Vec<f64> = v.get(1..)?.iter().flatten().copied().collect();
                (!ts.is_empty()).then(|| {
                    (
                        ts.iter().sum::<f64>() / ts.len() as f64,
                        v[0].unwrap_or(f64::NAN),
                    )
                })
            }
        })
        .collect()
}

/// The dam break's surge front against Martin & Moyce (1952).
#[derive(Clone, Debug)]
pub struct DamBreak {
    /// n² (column height over width).
    pub n2: f64,
    /// The apparatus's gate delay in this column's time unit T (`MARTIN_MOYCE_GATE_DELAY_S` · n √(g/a)).
    pub shift: f64,
    /// RMS relative front error over 0.8 ≤ T ≤ 3 with the clock delayed by `shift`: the comparison.
    pub error: f64,
    /// The same with no delay.
    pub unshifted: f64,
    /// This run's own best delay (s) in [0, `GATE_DELAY_RANGE_S`] and its error: a check on `shift`, not used
    /// for the comparison.
    pub best_delay_s: f64,
    pub best_error: f64,
    /// The surge front z/a against T on the simulated clock.
    pub front: Vec<(f64, f64)>,
    /// Residual column height at the back wall over the initial height, against T on the simulated clock (add
    /// `shift` for the laboratory's). There are no laboratory heights in `data/reference/` to compare with.
    pub column: Vec<(f64, f64)>,
    /// Time steps the run took (the sweep's cost column beside wall time).
    pub steps: u64,
}

impl DamBreak {
    /// Whether the run's own best delay sits at an end of its range: then the fit is a miss.
    pub fn best_at_edge(&self) -> bool {
        self.best_delay_s <= 0.0 || self.best_delay_s >= GATE_DELAY_RANGE_S
    }
}

/// Run a dam-break scene (column of width a, height n² a) and compare its surge front with Martin & Moyce:
/// `n² = 1` reads `martin_moyce_1952_n1_front.csv`, `n² = 2` Table 2.
pub fn dam_break(scene: &Scene, reference_dir: Option<&Path>) -> Result<DamBreak, CaseError> {
    dam_break_sampled(scene, reference_dir, None)
}

/// [`dam_break`] with the front sampled every `dt_out_s` seconds (default: every 0.02 in T). Each sample is a
/// landing point of the step, so a coarser one lets a fixed step run unclipped (the stability map's).
pub fn dam_break_sampled(
    scene: &Scene,
    reference_dir: Option<&Path>,
    dt_out_s: Option<f64>,
) -> Result<DamBreak, CaseError> {
    let block = scene
        .geometry
        .fluid
        .first()
        .ok_or_else(|| CaseError::Setup("no fluid block".into()))?;
    let a = block.width_m;
    let n2 = (block.height_m / a).round();
    let (file, t_first) = match n2 as i64 {
        1 => ("dam_break/martin_moyce_1952_n1_front.csv", false),
        2 => ("dam_break/martin_moyce_1952_n2_front.csv", true),
        _ => {
            return Err(CaseError::Setup(format!(
                "Martin & Moyce have n² = 1 and 2; this column has n² = {:.2}",
                block.height_m / a
            )))
        }
    };
    let exp = martin_moyce(&reference(reference_dir, file)?, t_first);
    let t_scale = (n2 * G / a).sqrt();
    let mut flume = scene.flume();
    let (mut sim, mut column) = (vec![], vec![]);
    let dt_out = dt_out_s.unwrap_or(0.02 / t_scale);
    let mut k = 0;
    while (k as f64) * dt_out * t_scale <= 3.4 {
        flume.advance_to(k as f64 * dt_out)?;
        let t = flume.time() * t_scale;
        sim.push((t, flume.measure(&ProbeKind::SurgeFront) / a));
        column.push((t, flume.measure(&ProbeKind::ColumnHeight) / block.height_m));
        k += 1;
    }
    // The delay in the laboratory's T: its column had the same n² but width MARTIN_MOYCE_A_M.
    let per_second = (n2 * G / MARTIN_MOYCE_A_M).sqrt();
    let shift = MARTIN_MOYCE_GATE_DELAY_S * per_second;
    let (best, best_error) = best_gate_shift(&sim, &exp, GATE_DELAY_RANGE_S * per_second);
    Ok(DamBreak {
        n2,
        shift,
        error: front_rms_error(&sim, &exp, shift),
        unshifted: front_rms_error(&sim, &exp, 0.0),
        best_delay_s: best / per_second,
        best_error,
        front: sim,
        column,
        steps: flume.stats().steps,
    })
}
