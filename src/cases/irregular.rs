//! Irregular waves (a spectrum's sea, irregular cycles, a paddle time series): the significant height and the
//! surface itself at each gauge against linear wavemaker theory driven by the scene's own paddle signal.
//!
//! No laboratory record of the seed's irregular case is public (data/reference/README.md), so the reference is
//! analytical: each Fourier component of the paddle's displacement X(t) makes a progressive wave of height
//! (H/S)(k) times its stroke (Biesel's transfer function for the piston, its flap form for a flap), a quarter
//! period ahead of the displacement (in phase with the paddle's velocity), travelling by linear dispersion
//! (Dean & Dalrymple 1991, ch. 6). Summed, that is the linear surface at every gauge, ramp and all, so the record
//! can be compared phase by phase from the first wave on, not only in its statistics, and the random phases of a
//! short record cancel out of the comparison.

use super::measure::{paddle_rest_x_m, sample, CaseError, G};
use crate::scene::Scene;
use crate::sph::paddle::{dispersion_k, transfer_height_over_stroke, PaddleType};
use crate::sph::ProbeKind;
use rustfft::num_complex::Complex64;
use rustfft::FftPlanner;

/// One gauge's figures over the window.
#[derive(Clone, Debug)]
pub struct IrregularGauge {
    pub name: String,
    /// Distance from the paddle at rest (m).
    pub x_from_paddle_m: f64,
    /// Significant height H_m0 = 4 σ_η of the measured surface (m), of linear theory's, and the relative error.
    pub hm0_m: f64,
    pub hm0_linear_m: f64,
    pub hm0_error: f64,
    /// Correlation of the measured surface with linear theory's over the window, with no time shift: 1 when
    /// every component arrives with its phase, lower when the celerity is off or the wave's shape is not linear.
    pub correlation: f64,
}

/// Irregular waves' figures.
#[derive(Clone, Debug)]
pub struct Irregular {
    pub gauges: Vec<IrregularGauge>,
    pub window_s: (f64, f64),
    pub steps: u64,
}

/// The interval at which the gauges are read and linear theory is evaluated (s): 50 Hz, above twice the
/// highest component that a flume's paddle drives (3 f_p for the spectra, f_p ≥ 0.5 Hz in flumes of this size).
const DT_S: f64 = 0.02;

/// Run the scene to the window's end and compare every surface-elevation gauge with linear theory over the
/// window `(t0, t1)` (s).
pub fn irregular(scene: &Scene, window_s: (f64, f64)) -> Result<Irregular, CaseError> {
    let (t0, t1) = window_s;
    if !(t0 >= 0.0 && t1 > t0 + 10.0 * DT_S) {
        return Err(CaseError::Setup(format!(
            "the window {t0}–{t1} s must start at or after 0 and be longer than {} s",
            10.0 * DT_S
        )));
    }
    let Some((drive, kind)) = scene.paddle_drive() else {
        return Err(CaseError::Setup("the scene has no paddle".into()));
    };
    let gauges: Vec<(usize, String, f64)> = scene
        .probes
        .iter()
        .enumerate()
        .filter_map(|(i, p)| match p.kind {
            ProbeKind::SurfaceElevation { x_m } => Some((i, p.name.clone(), x_m)),
            _ => None,
        })
        .collect();
    if gauges.is_empty() {
        return Err(CaseError::Setup(
            "the scene has no surface_elevation probe".into(),
        ));
    }
    let depth = scene.geometry.still_level_m();
    let x_paddle = paddle_rest_x_m(scene);
    let (t, cols, steps) = sample(scene, DT_S, t1)?;
    let stroke: Vec<f64> = t.iter().map(|&ti| drive.at(ti).x_m).collect();
    let theory = LinearWavemaker::new(&stroke, DT_S, depth, kind, G);
    let in_window: Vec<usize> = (0..t.len()).filter(|&k| t[k] >= t0 && t[k] <= t1).collect();
    let gauges = gauges
        .into_iter()
        .map(|(i, name, x)| {
            let dist = x - x_paddle;
            let lin = theory.surface_at(dist);
            let sim: Vec<f64> = in_window.iter().map(|&k| cols[i][k]).collect();
            let lin: Vec<f64> = in_window.iter().map(|&k| lin[k]).collect();
            let (hm0, hm0_lin) = (4.0 * std_dev(&sim), 4.0 * std_dev(&lin));
            IrregularGauge {
                name,
                x_from_paddle_m: dist,
                hm0_m: hm0,
                hm0_linear_m: hm0_lin,
                hm0_error: hm0 / hm0_lin - 1.0,
                correlation: correlation(&sim, &lin),
            }
        })
        .collect();
    Ok(Irregular {
        gauges,
        window_s,
        steps,
    })
}

/// Linear wavemaker theory for one paddle record: the displacement's transform, taken once, then sent to any
/// gauge. Per Fourier component of angular frequency ω: `η̂ = i (H/S)(k) X̂ e^{−ikx}`, `ω² = g k tanh kd`. The
/// record is tapered to rest after its end over a fifth of its length and padded with as much rest again, so that
/// the transform's periodic copy does not reach back into it (the fastest linear wave, √(gd), would need the
/// padding's length to bring the taper's waves round).
pub struct LinearWavemaker {
    /// X̂ with the mean and Nyquist bins zeroed (a displaced paddle at rest makes no wave; the Nyquist bin has no
    /// phase to give it).
    spectrum: Vec<Complex64>,
    inverse: std::sync::Arc<dyn rustfft::Fft<f64>>,
    n_rec: usize,
    dt_s: f64,
    depth_m: f64,
    kind: PaddleType,
    g: f64,
}

impl LinearWavemaker {
    /// From the paddle's displacement `stroke` (m), sampled every `dt_s` from rest at t = 0.
    pub fn new(stroke: &[f64], dt_s: f64, depth_m: f64, kind: PaddleType, g: f64) -> Self {
        let n_rec = stroke.len();
        let n_taper = (n_rec / 5).max(1);
        let n = 2 * (n_rec + n_taper);
        let last = stroke.last().copied().unwrap_or(0.0);
        let mut spectrum: Vec<Complex64> = stroke
            .iter()
            .map(|&x| Complex64::new(x, 0.0))
            .chain((1..=n_taper).map(|j| {
                let s = j as f64 / n_taper as f64;
                Complex64::new(last * (1.0 - s * s * (3.0 - 2.0 * s)), 0.0)
            }))
            .chain(std::iter::repeat_n(
                Complex64::new(0.0, 0.0),
                n - n_rec - n_taper,
            ))
            .collect();
        let mut planner = FftPlanner::new();
        planner.plan_fft_forward(n).process(&mut spectrum);
        spectrum[0] = Complex64::new(0.0, 0.0);
        if n % 2 == 0 {
            spectrum[n / 2] = Complex64::new(0.0, 0.0);
        }
        LinearWavemaker {
            spectrum,
            inverse: planner.plan_fft_inverse(n),
            n_rec,
            dt_s,
            depth_m,
            kind,
            g,
        }
    }

    /// The surface elevation (m) at `x_m` from the paddle, at the record's times.
    pub fn surface_at(&self, x_m: f64) -> Vec<f64> {
        let n = self.spectrum.len();
        let mut z = self.spectrum.clone();
        for j in 1..n.div_ceil(2) {
            let omega = 2.0 * std::f64::consts::PI * j as f64 / (n as f64 * self.dt_s);
            let k = dispersion_k(omega, self.depth_m, self.g);
            let f = Complex64::new(0.0, transfer_height_over_stroke(self.kind, k, self.depth_m))
                * Complex64::from_polar(1.0, -k * x_m);
            z[j] *= f;
            z[n - j] *= f.conj();
        }
        self.inverse.process(&mut z);
        z[..self.n_rec].iter().map(|c| c.re / n as f64).collect()
    }
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len().max(1) as f64
}

fn std_dev(v: &[f64]) -> f64 {
    let m = mean(v);
    (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / v.len().max(1) as f64).sqrt()
}

/// Pearson's correlation of two equally long series (0 when either is constant).
fn correlation(a: &[f64], b: &[f64]) -> f64 {
    let (ma, mb) = (mean(a), mean(b));
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        sab += (x - ma) * (y - mb);
        saa += (x - ma).powi(2);
        sbb += (y - mb).powi(2);
    }
    if saa > 0.0 && sbb > 0.0 {
        sab / (saa * sbb).sqrt()
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sph::paddle::{Biesel, PaddleDrive};

    /// A regular Biesel paddle, X = (S/2) sin ωt, once its ramp's waves have passed: linear theory's surface is
    /// the progressive wave of the height the paddle was set for, (H/2) cos(ωt − kx) (Dean & Dalrymple 1991,
    /// §6.2).
    #[test]
    fn a_regular_paddle_makes_its_linear_wave_at_every_gauge() {
        let (h, period, d) = (0.05, 1.2, 0.5);
        let drive = Biesel::new(h, period, d, 2.0 * period, G);
        let stroke: Vec<f64> = (0..3000).map(|k| drive.at(k as f64 * DT_S).x_m).collect();
        let theory = LinearWavemaker::new(&stroke, DT_S, d, PaddleType::Piston, G);
        let omega = 2.0 * std::f64::consts::PI / period;
        let k = dispersion_k(omega, d, G);
        for x in [0.0, 1.7, 4.0] {
            let eta = theory.surface_at(x);
            // The steady wave, from well after the ramp's slowest waves reach x to well before the taper.
            let mut worst: f64 = 0.0;
            for (k_t, e) in eta.iter().enumerate().take(2500).skip(1500) {
                let t = k_t as f64 * DT_S;
                let want = 0.5 * h * (omega * t - k * x).cos();
                worst = worst.max((e - want).abs());
            }
            assert!(worst < 0.02 * h, "x = {x} m: worst {worst} m");
        }
    }
}
