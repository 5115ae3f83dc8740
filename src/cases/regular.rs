//! Regular waves: celerity against linear and Stokes theory, heights and their decay, the second harmonic, the
//! return current, and the reflection of what lies beyond the gauges.

use super::analysis::{
    cabs, carg, harmonics, log_slope, two_gauge_reflection, zero_crossing_height, Complex,
};
use super::measure::{sample_with, CaseError, G};
use crate::scene::Scene;
use crate::sph::paddle::dispersion_k;

/// Regular waves' figures.
#[derive(Clone, Debug)]
pub struct Regular {
    pub celerity_m_s: f64,
    /// Linear dispersion's celerity, and the relative error against it (the target).
    pub celerity_theory_m_s: f64,
    pub celerity_error: f64,
    /// Stokes third order's celerity at the measured amplitude, and the error against it (reported only).
    pub celerity_stokes3_m_s: f64,
    pub celerity_error_stokes3: f64,
    /// Mean horizontal velocity of the water well below the trough (below d − H) between the first and last
    /// incident gauges over the incident window (m/s): in a closed flume the waves' mass transport returns as a
    /// current under them, which carries the wave back. Beside it the theory's `−Q/d`, Q = ω a²/(2 tanh kd)
    /// (linear Stokes drift, a the measured amplitude).
    pub mean_current_m_s: f64,
    pub return_current_theory_m_s: f64,
    /// The current as the wave feels it, weighted by `cosh 2k(z + d)` over the water that stays wet (below d −
    /// H/2), after Stewart & Joshi (1974): the mean current is sheared (weaker under the trough), and the wave's
    /// Doppler shift is k times this weighted mean. The celerity relative to it, against Stokes third order, is
    /// the solver's own dispersion error (reported only).
    pub wave_weighted_current_m_s: f64,
    pub celerity_error_stokes3_relative_to_current: f64,
    /// Mean zero-crossing height at each incident gauge (m), and the worst relative error against the target.
    pub heights_m: Vec<f64>,
    pub height_error: f64,
    /// Height lost per wavelength (relative), from a fit of ln H against x.
    pub decay_per_wavelength: f64,
    /// Twice the first harmonic's amplitude at each incident gauge (m), and the height it loses per wavelength
    /// (the same fit). Unlike the zero-crossing height it leaves out the free second harmonic's beating with the
    /// bound one, which modulates the train along the flume.
    pub first_harmonic_heights_m: Vec<f64>,
    pub decay_per_wavelength_first_harmonic: f64,
    pub wavelength_m: f64,
    /// Mean second-harmonic amplitude (m) against Stokes second order, and the relative error.
    pub second_harmonic_m: f64,
    pub second_harmonic_stokes_m: f64,
    pub second_harmonic_error: f64,
    /// Reflection coefficient of what lies beyond the last two gauges, and the separated amplitudes (m).
    pub reflection: f64,
    pub incident_m: f64,
    pub reflected_m: f64,
    pub steps: u64,
}

/// Regular waves from a `regular_biesel` paddle. The probes are the incident gauges (at least two, the first
/// and last spanning about a wavelength, read over `incident_window_s`), then the last two, a pair spaced near
/// L/4 for the two-gauge reflection (read over `reflection_window_s`).
pub fn regular(
    scene: &Scene,
    incident_window_s: (f64, f64),
    reflection_window_s: (f64, f64),
) -> Result<Regular, CaseError> {
    let (h, period, d) = match scene.paddle_motion {
        crate::sph::PaddleMotion::RegularBiesel {
            wave_height_m,
            period_s,
            depth_m,
            ..
        } => (
            wave_height_m,
            period_s,
            depth_m.unwrap_or(scene.geometry.still_level_m()),
        ),
        _ => {
            return Err(CaseError::Setup(
                "the paddle must make regular waves".into(),
            ))
        }
    };
    let n_inc = scene.probes.len().saturating_sub(2);
    if n_inc < 2 {
        return Err(CaseError::Setup("at least four gauges are needed".into()));
    }
    let omega = 2.0 * std::f64::consts::PI / period;
    let k = dispersion_k(omega, d, G);
    let wavelength = 2.0 * std::f64::consts::PI / k;
    let t_end = incident_window_s.1.max(reflection_window_s.1);
    let xs: Vec<f64> = scene
        .probes
        .iter()
        .map(|p| p.location().0.unwrap_or(0.0))
        .collect();
    let (t0, t1) = incident_window_s;
    let (x_first, x_last) = (xs[0].min(xs[n_inc - 1]), xs[0].max(xs[n_inc - 1]));
    let still = scene.geometry.still_level_m();
    let (mut current_sum, mut current_n) = (0.0, 0usize);
    let mut weighted_sum = 0.0;
    let (t, cols, steps) = sample_with(scene, 0.01, t_end, |f| {
        if !(t0..=t1).contains(&f.time()) {
            return;
        }
        let p = f.particles();
        let (mut su, mut n, mut suw, mut sw) = (0.0, 0usize, 0.0, 0.0);
        for i in p.n_boundary..p.len() {
            if (x_first..=x_last).contains(&p.x[i]) && p.y[i] < still - 0.5 * h {
                let w = (2.0 * k * p.y[i]).cosh();
                suw += w * p.vx[i];
                sw += w;
                if p.y[i] < still - h {
                    su += p.vx[i];
                    n += 1;
                }
            }
        }
        if n > 0 {
            current_sum += su / n as f64;
            weighted_sum += suw / sw;
            current_n += 1;
        }
    })?;
    let mean_current = current_sum / current_n.max(1) as f64;
    let weighted_current = weighted_sum / current_n.max(1) as f64;
    let inc: Vec<[Complex; 2]> = cols[..n_inc]
        .iter()
        .map(|e| harmonics(&t, e, omega, t0, t1))
        .collect();
    // Phase lag of the first harmonic between the first and last incident gauges, on the branch nearest theory.
    let c_theory = omega / k;
    let guess = k * (xs[n_inc - 1] - xs[0]);
    let mut dphi = carg(inc[0][0]) - carg(inc[n_inc - 1][0]);
    while dphi < guess - std::f64::consts::PI {
        dphi += 2.0 * std::f64::consts::PI;
    }
    while dphi > guess + std::f64::consts::PI {
        dphi -= 2.0 * std::f64::consts::PI;
    }
    let c = omega * (xs[n_inc - 1] - xs[0]) / dphi;
    let heights: Vec<f64> = cols[..n_inc]
        .iter()
        .map(|e| zero_crossing_height(&t, e, t0, t1).unwrap_or(0.0))
        .collect();
    let height_error =
        heights
            .iter()
            .map(|&x| (x - h) / h)
            .fold(0.0f64, |m, e| if e.abs() > m.abs() { e } else { m });
    let nf = n_inc as f64;
    let first_harmonic_heights: Vec<f64> = inc.iter().map(|z| 2.0 * cabs(z[0])).collect();
    let decay = |hs: &[f64]| 1.0 - (log_slope(&xs[..n_inc], hs) * wavelength).exp();
    // Stokes third order (e.g. Dean & Dalrymple 1991; ω² carries twice this factor): a wave of amplitude a runs faster than linear theory
    // by (ka)²(9 − 8 cosh² kd + 8 cosh⁴ kd)/(16 sinh⁴ kd), about (ka)²/2 in deep water; a from the mean measured
    // height. Reported beside the linear target, which the tests assert.
    let a_measured = heights.iter().sum::<f64>() / (2.0 * nf);
    let (ch2, sh4) = ((k * d).cosh().powi(2), (k * d).sinh().powi(4));
    let c_stokes3 = c_theory
        * (1.0 + (k * a_measured).powi(2) * (9.0 - 8.0 * ch2 + 8.0 * ch2 * ch2) / (16.0 * sh4));
    let return_current = -omega * a_measured * a_measured / (2.0 * (k * d).tanh() * d);
    let c_relative = c - weighted_current;
    let sigma = (k * d).tanh();
    let a2_stokes = k * h * h / 16.0 * (3.0 - sigma * sigma) / sigma.powi(3);
    let a2 = inc.iter().map(|z| cabs(z[1])).sum::<f64>() / nf;
    let (r0, r1) = reflection_window_s;
    let z1 = harmonics(&t, &cols[n_inc], omega, r0, r1)[0];
    let z2 = harmonics(&t, &cols[n_inc + 1], omega, r0, r1)[0];
    let (a_i, a_r) = two_gauge_reflection(z1, z2, xs[n_inc], xs[n_inc + 1], k);
    Ok(Regular {
        celerity_m_s: c,
        celerity_theory_m_s: c_theory,
        celerity_error: (c - c_theory) / c_theory,
        celerity_stokes3_m_s: c_stokes3,
        celerity_error_stokes3: (c - c_stokes3) / c_stokes3,
        mean_current_m_s: mean_current,
        return_current_theory_m_s: return_current,
        wave_weighted_current_m_s: weighted_current,
        celerity_error_stokes3_relative_to_current: (c_relative - c_stokes3) / c_stokes3,
        decay_per_wavelength: decay(&heights),
        decay_per_wavelength_first_harmonic: decay(&first_harmonic_heights),
        heights_m: heights,
        first_harmonic_heights_m: first_harmonic_heights,
        height_error,
        wavelength_m: wavelength,
        second_harmonic_m: a2,
        second_harmonic_stokes_m: a2_stokes,
        second_harmonic_error: (a2 - a2_stokes) / a2_stokes,
        reflection: a_r / a_i,
        incident_m: a_i,
        reflected_m: a_r,
        steps,
    })
}
