//! The published curves a scene names in `[[references]]`, scaled to its dimensions and put on its clock, so
//! that `sphflume run` can write them beside its series and `sphflume plot` draw them. Each is scaled as its
//! validation case compares with it (`wall_pressure`, `dam_break`).

use super::dam_break::{martin_moyce, MARTIN_MOYCE_A_M, MARTIN_MOYCE_GATE_DELAY_S};
use super::measure::{reference, CaseError, G};
use super::wall_pressure::digitised_curve;
use crate::scene::{ReferenceCurve, Scene};
use std::path::Path;

/// A reference curve in the probe's unit against simulated time (s), and how it was scaled (one line, for the
/// file's header and the chart's legend).
#[derive(Clone, Debug)]
pub struct ScaledCurve {
    pub probe: String,
    pub curve: ReferenceCurve,
    pub points: Vec<(f64, f64)>,
    pub scaling: String,
}

/// Every curve the scene names, read from `reference_dir` (or the copy built in) and scaled.
pub fn reference_curves(
    scene: &Scene,
    reference_dir: Option<&Path>,
) -> Result<Vec<ScaledCurve>, CaseError> {
    let block = scene
        .geometry
        .fluid
        .first()
        .ok_or_else(|| CaseError::Setup("no fluid block".into()))?;
    let mut out = vec![];
    for (probe, curve) in &scene.references {
        let text = reference(reference_dir, curve.file())?;
        let (points, scaling) = match curve {
            ReferenceCurve::BuchnerP1 | ReferenceCurve::BuchnerP2 => {
                let h = block.height_m;
                let (t_unit, p_unit) = ((h / G).sqrt(), scene.params.rho0_kg_m3 * G * h);
                let points = digitised_curve(&text)
                    .into_iter()
                    .map(|(t, p)| (t * t_unit, p * p_unit))
                    .collect();
                (
                    points,
                    format!("t = t*·√(H/g), p = p*·ρgH with H = {h} m (no time shift)"),
                )
            }
            ReferenceCurve::MartinMoyceN1Front | ReferenceCurve::MartinMoyceN2Front => {
                let (n2, t_first) = match curve {
                    ReferenceCurve::MartinMoyceN1Front => (1.0, false),
                    _ => (2.0, true),
                };
                let a = block.width_m;
                let per_t = (n2 * G / a).sqrt();
                // The gate delay in the laboratory's T, then T on this column's clock.
                let shift = MARTIN_MOYCE_GATE_DELAY_S * (n2 * G / MARTIN_MOYCE_A_M).sqrt();
                let points = martin_moyce(&text, t_first)
                    .into_iter()
                    .map(|(t, z)| ((t - shift) / per_t, z * a))
                    .collect();
                (
                    points,
                    format!(
                        "t = (T − {shift:.3})/√(n²g/a), z = Z·a with a = {a} m, n² = {n2}: the laboratory's \
                         clock less its gate delay ({:.1} ms)",
                        1e3 * MARTIN_MOYCE_GATE_DELAY_S
                    ),
                )
            }
        };
        out.push(ScaledCurve {
            probe: probe.clone(),
            curve: *curve,
            points,
            scaling,
        });
    }
    Ok(out)
}
