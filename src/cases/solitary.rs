//! The solitary wave: crest celerity, height loss and profile against Boussinesq's.

use super::analysis::crest;
use super::measure::{paddle_rest_x_m, CaseError, G};
use crate::scene::Scene;
use crate::sph::ProbeKind;

/// The solitary wave's figures.
#[derive(Clone, Debug)]
pub struct Solitary {
    pub celerity_m_s: f64,
    pub celerity_theory_m_s: f64,
    /// Relative celerity error.
    pub celerity_error: f64,
    /// Crest elevation at the three gauges (m).
    pub crests_m: [f64; 3],
    /// Height loss between the first and last gauge (relative).
    pub height_loss: f64,
    /// RMS of the profile at `profile_time_s` against Boussinesq, relative to H, over |x − x_c| < 2/k.
    pub profile_rms: f64,
    /// Simulated crest position minus theory's at `profile_time_s` (m).
    pub crest_offset_m: f64,
    pub profile_time_s: f64,
    pub steps: u64,
}

/// A Goring solitary wave of height H in depth d (from the scene's paddle motion and still level) with its
/// first three probes as gauges (the first and third 2 m apart, as the seed's): crest celerity between the first
/// and third against √(g(d + H)); height loss between them; the profile at `profile_time_s` against
/// `H sech²(k(x − x_c))` with x_c taken from the simulation (the comparison is of shape; the crest's offset
/// from theory is reported separately). Runs until the crest has passed the third gauge.
pub fn solitary(scene: &Scene, profile_time_s: f64) -> Result<Solitary, CaseError> {
    let (h, d) = match scene.paddle_motion {
        crate::sph::PaddleMotion::SolitaryGoring1978 {
            wave_height_m,
            depth_m,
        } => (
            wave_height_m,
            depth_m.unwrap_or(scene.geometry.still_level_m()),
        ),
        _ => {
            return Err(CaseError::Setup(
                "the paddle must make a solitary wave".into(),
            ))
        }
    };
    if scene.probes.len() < 3 {
        return Err(CaseError::Setup(
            "three surface-elevation gauges are needed".into(),
        ));
    }
    let x_paddle = paddle_rest_x_m(scene);
    let gauges: Vec<f64> = scene.probes[..3]
        .iter()
        .map(|p| p.location().0.unwrap_or(0.0))
        .collect();
    let k = (3.0 * h / (4.0 * d * d * d)).sqrt();
    let c_theory = (G * (d + h)).sqrt();
    let lead = 3.8 / (k * c_theory);
    let t_end =
        (lead + (gauges[2] - x_paddle) / c_theory + 3.0 / (k * c_theory)).max(profile_time_s);
    let xs: Vec<f64> = (0..)
        .map(|i| x_paddle + 0.5 + 0.5 * scene.params.dx_m * i as f64)
        .take_while(|&x| x < scene.geometry.tank.length_m - 0.1)
        .collect();
    let mut flume = scene.flume();
    let (mut t, mut g) = (vec![], vec![vec![]; 3]);
    let dt_out = 0.005;
    let mut eta = vec![];
    let n = (t_end / dt_out).ceil() as usize;
    let i_profile = (profile_time_s / dt_out).round() as usize;
    for i in 0..=n {
        flume.advance_to(i as f64 * dt_out)?;
        let o = flume.observe(&scene.probes[..3]);
        t.push(o.t_s);
        for (c, v) in g.iter_mut().zip(o.values) {
            c.push(v);
        }
        if i == i_profile {
            eta = xs
                .iter()
                .map(|&x| flume.measure(&ProbeKind::SurfaceElevation { x_m: x }))
                .collect();
        }
    }
    let crests: Vec<(f64, f64)> = g.iter().map(|e| crest(&t, e)).collect();
    let c = (gauges[2] - gauges[0]) / (crests[2].0 - crests[0].0);
    let ic = (0..eta.len())
        .max_by(|&a, &b| eta[a].total_cmp(&eta[b]))
        .ok_or_else(|| CaseError::Setup("no profile".into()))?;
    let xc = xs[ic];
    let (mut se, mut m) = (0.0, 0);
    for (&x, &e) in xs.iter().zip(&eta) {
        if (k * (x - xc)).abs() < 2.0 {
            se += (e - h / (k * (x - xc)).cosh().powi(2)).powi(2);
            m += 1;
        }
    }
    // The crest leaves the paddle's rest position when the drive's phase k(ct − X) − 3.8 passes 0.
    let xc_theory = x_paddle + c_theory * (profile_time_s - lead);
    Ok(Solitary {
        celerity_m_s: c,
        celerity_theory_m_s: c_theory,
        celerity_error: (c - c_theory) / c_theory,
        crests_m: [crests[0].1, crests[1].1, crests[2].1],
        height_loss: (crests[0].1 - crests[2].1) / crests[0].1,
        profile_rms: (se / m.max(1) as f64).sqrt() / h,
        crest_offset_m: xc - xc_theory,
        profile_time_s,
        steps: flume.stats().steps,
    })
}
