//! The non-breaking solitary wave on a plane beach: run-up against Synolakis's (1987) law and profiles against
//! his laboratory's.

use super::measure::{paddle_rest_x_m, reference, CaseError, G};
use crate::scene::Scene;
use crate::sph::{ProbeKind, Shoreline};
use std::path::Path;

/// Non-breaking beach run-up and profiles against Synolakis (1987).
#[derive(Clone, Debug)]
pub struct Beach {
    pub runup_over_d: f64,
    pub law_over_d: f64,
    pub runup_error: f64,
    /// Simulated time of the laboratory's t = 0 (s) and its τ.
    pub t_lab0_s: f64,
    /// (τ, RMS of η/d, points) per laboratory profile.
    pub profiles: Vec<(u32, f64, usize)>,
    pub steps: u64,
}

/// The non-breaking solitary wave on the plane beach: maximum run-up against the run-up law
/// `R/d = 2.831 √(cot β) (H/d)^(5/4)`, and profiles at τ = t √(g/d) = 30 … 70 against the laboratory's. Time
/// origin: the laboratory's t = 0 has the crest at X₀ + L offshore of the shoreline (X₀ = d cot β,
/// L = arccosh(√20)/k); the simulated crest leaves the paddle at 3.8/(kc) and runs at c over the flat bed.
pub fn beach(scene: &Scene, reference_dir: Option<&Path>) -> Result<Beach, CaseError> {
    let d = scene.geometry.still_level_m();
    let beach = scene
        .geometry
        .tank
        .beach
        .ok_or_else(|| CaseError::Setup("the scene has no beach".into()))?;
    let h = match scene.paddle_motion {
        crate::sph::PaddleMotion::SolitaryGoring1978 { wave_height_m, .. } => wave_height_m,
        _ => {
            return Err(CaseError::Setup(
                "the paddle must make a solitary wave".into(),
            ))
        }
    };
    let eps = h / d;
    let cot = 1.0 / beach.tan_beta;
    let x_shore = beach.x_toe_m + d * cot;
    let x_paddle = paddle_rest_x_m(scene);
    let k = (3.0 * eps / 4.0).sqrt() / d;
    let c = (G * d * (1.0 + eps)).sqrt();
    let l = (20f64.sqrt()).acosh() / k;
    let x_crest0 = x_shore - (d * cot + l);
    let t_lab0 = 3.8 / (k * c) + (x_crest0 - x_paddle) / c;
    let mut flume = scene.flume();
    let mut rmax = f64::MIN;
    let mut profiles = vec![];
    let dt_out = 0.01;
    let mut step = 0usize;
    let mut taus = [30u32, 40, 50, 60, 70].into_iter().peekable();
    while let Some(&tau) = taus.peek() {
        let t_target = t_lab0 + tau as f64 / (G / d).sqrt();
        let t = (step as f64 * dt_out).min(t_target);
        flume.advance_to(t)?;
        // The rule the figures of its test (tests/validation.rs) were measured with; not remeasured since.
        rmax = rmax.max(flume.measure(&ProbeKind::Runup {
            shoreline: Shoreline::HighestParticle,
        }));
        if t < t_target {
            step += 1;
            continue;
        }
        let lab = reference(
            reference_dir,
            &format!("beach_runup/synolakis_hd0.0185_tau{tau}.txt"),
        )?;
        let (mut se, mut n) = (0.0, 0);
        for line in lab.lines().filter(|l| !l.starts_with('#')) {
            let v: Vec<f64> = line
                .split_whitespace()
                .filter_map(|x| x.parse().ok())
                .collect();
            if v.len() < 2 {
                continue;
            }
            let x = x_shore - v[0] * d;
            if x <= x_paddle + 0.1 || x >= scene.geometry.tank.length_m {
                continue;
            }
            // A dry line reads the bed at y = 0; on the beach the dry surface is the beach itself.
            let bed = ((x - beach.x_toe_m).max(0.0) * beach.tan_beta - d) / d;
            let eta = (flume.measure(&ProbeKind::SurfaceElevation { x_m: x }) / d).max(bed);
            se += (eta - v[1]).powi(2);
            n += 1;
        }
        profiles.push((tau, (se / n.max(1) as f64).sqrt(), n));
        taus.next();
    }
    let law = 2.831 * cot.sqrt() * eps.powf(1.25);
    Ok(Beach {
        runup_over_d: rmax / d,
        law_over_d: law,
        runup_error: (rmax / d - law) / law,
        t_lab0_s: t_lab0,
        profiles,
        steps: flume.stats().steps,
    })
}
