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
    /// The comparison split by frequency band ([`IrregularBand`]), so that a miss can be placed: a gain short in
    /// every band is the paddle's, one that falls with frequency the resolution's, a lag the celerity's.
    pub bands: Vec<IrregularBand>,
}

/// One frequency band of one gauge's record against linear theory's, over the window.
#[derive(Clone, Debug)]
pub struct IrregularBand {
    /// The band's edges (Hz): [`BAND_EDGES`] times the peak frequency of linear theory's surface at the gauge.
    pub f_lo_hz: f64,
    pub f_hi_hz: f64,
    /// Linear theory's share of its variance over the window that falls in this band.
    pub linear_share: f64,
    /// √(measured variance / linear variance) in the band: the height's ratio for that band's waves.
    pub gain: f64,
    /// The time (s) by which the measured band lags linear theory's, from the phase of the cross-spectrum at the
    /// band's energy-weighted frequency (`τ = −arg Σ S L* / (2π f)`; positive: the waves arrive late, as when the
    /// celerity is low). Taken modulo one period of that frequency, so a lag above half a period wraps.
    pub lag_s: f64,
    /// |Σ S L*| / √(Σ|S|² Σ|L|²) over the band's bins: 1 when the measured band is linear theory's shifted in
    /// phase and scaled, lower when it holds waves that linear theory does not make (then `lag_s` means little).
    pub coherence: f64,
}

/// The band edges as multiples of the peak frequency f_p: below the peak, about it, its free and bound second
/// harmonics' reach (2 f_p, 3 f_p), and above, where a paddle that drives to 3 f_p puts nothing and any variance
/// is noise or a third-order wave. The last edge is the sampling's Nyquist frequency.
pub const BAND_EDGES: [f64; 5] = [0.0, 0.7, 1.3, 2.0, 3.0];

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
                bands: bands(&sim, &lin, DT_S),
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

/// The comparison of `sim` with `lin` (equal lengths, sampled every `dt_s`) in the bands of [`BAND_EDGES`]
/// about linear theory's peak frequency (its periodogram's largest bin in the peak region found by smoothing over
/// five bins). Both records lose their means; neither is tapered, as both are cut by the same window and leak
/// alike.
pub fn bands(sim: &[f64], lin: &[f64], dt_s: f64) -> Vec<IrregularBand> {
    let n = sim.len().min(lin.len());
    if n < 8 {
        return vec![];
    }
    let forward = FftPlanner::new().plan_fft_forward(n);
    let transform = |v: &[f64]| {
        let m = mean(&v[..n]);
        let mut z: Vec<Complex64> = v[..n].iter().map(|&x| Complex64::new(x - m, 0.0)).collect();
        forward.process(&mut z);
        z
    };
    let (s, l) = (transform(sim), transform(lin));
    let half = n / 2;
    let df = 1.0 / (n as f64 * dt_s);
    let power: Vec<f64> = (0..=half).map(|j| l[j].norm_sqr()).collect();
    let smoothed = |j: usize| -> f64 {
        let (a, b) = (j.saturating_sub(2).max(1), (j + 2).min(half));
        power[a..=b].iter().sum::<f64>() / (b + 1 - a) as f64
    };
    let region = (1..=half)
        .max_by(|&a, &b| smoothed(a).total_cmp(&smoothed(b)))
        .unwrap_or(1);
    // The smoothing finds the spectrum's peak region against one spiky bin; the peak is its largest bin.
    let peak = (region.saturating_sub(2).max(1)..=(region + 2).min(half))
        .max_by(|&a, &b| power[a].total_cmp(&power[b]))
        .unwrap_or(region);
    let f_p = peak as f64 * df;
    let total: f64 = power[1..=half].iter().sum();
    let mut edges: Vec<f64> = BAND_EDGES.iter().map(|e| e * f_p).collect();
    edges.push(half as f64 * df + 0.5 * df);
    edges
        .windows(2)
        .map(|w| {
            let (mut ss, mut ll, mut fl) = (0.0, 0.0, 0.0);
            let mut cross = Complex64::new(0.0, 0.0);
            for j in (1..=half).filter(|&j| (j as f64 * df) >= w[0] && (j as f64 * df) < w[1]) {
                ss += s[j].norm_sqr();
                ll += l[j].norm_sqr();
                fl += j as f64 * df * l[j].norm_sqr();
                cross += s[j] * l[j].conj();
            }
            let f_c = if ll > 0.0 {
                fl / ll
            } else {
                0.5 * (w[0] + w[1])
            };
            IrregularBand {
                f_lo_hz: w[0],
                f_hi_hz: w[1].min(half as f64 * df),
                linear_share: if total > 0.0 { ll / total } else { 0.0 },
                gain: if ll > 0.0 { (ss / ll).sqrt() } else { f64::NAN },
                lag_s: if f_c > 0.0 {
                    -cross.arg() / (2.0 * std::f64::consts::PI * f_c)
                } else {
                    0.0
                },
                coherence: if ss > 0.0 && ll > 0.0 {
                    cross.norm() / (ss * ll).sqrt()
                } else {
                    0.0
                },
            }
        })
        .collect()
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

    /// Two components, one at the peak and one at 2.4 f_p: the measured record is the first at 0.9 of its height
    /// and 0.05 s late, the second at 1.5 of its height and on time. Each band returns its own gain and lag, at
    /// full coherence, and the empty bands hold no variance. Then a third component that linear theory lacks, in
    /// the second's band, at a bin of its own and as large: that band's coherence falls to 1/√2.
    #[test]
    fn the_bands_place_a_gain_and_a_lag_in_their_own_band() {
        let (dt, n) = (0.02, 1500);
        // Whole periods in the record, so that neither component leaks into the other's band.
        let (f1, f2) = (20.0 / (n as f64 * dt), 48.0 / (n as f64 * dt));
        let w = |f: f64, t: f64| (2.0 * std::f64::consts::PI * f * t).cos();
        let lin: Vec<f64> = (0..n)
            .map(|k| k as f64 * dt)
            .map(|t| 0.03 * w(f1, t) + 0.005 * w(f2, t))
            .collect();
        let sim: Vec<f64> = (0..n)
            .map(|k| k as f64 * dt)
            .map(|t| 0.9 * 0.03 * w(f1, t - 0.05) + 1.5 * 0.005 * w(f2, t))
            .collect();
        let b = bands(&sim, &lin, dt);
        assert_eq!(b.len(), BAND_EDGES.len());
        assert!((b[1].f_lo_hz - 0.7 * f1).abs() < 1e-9, "{b:?}");
        assert!(
            (b[1].gain - 0.9).abs() < 1e-6 && (b[1].lag_s - 0.05).abs() < 1e-6,
            "{b:?}"
        );
        assert!(
            (b[3].gain - 1.5).abs() < 1e-6 && b[3].lag_s.abs() < 1e-6,
            "{b:?}"
        );
        assert!(
            (b[1].coherence - 1.0).abs() < 1e-9 && (b[3].coherence - 1.0).abs() < 1e-9,
            "{b:?}"
        );
        let share = 0.03f64.powi(2) / (0.03f64.powi(2) + 0.005f64.powi(2));
        assert!((b[1].linear_share - share).abs() < 1e-9, "{b:?}");
        for i in [0, 2, 4] {
            assert!(b[i].linear_share < 1e-20, "{b:?}");
        }
        let f3 = 50.0 / (n as f64 * dt);
        let extra: Vec<f64> = sim
            .iter()
            .enumerate()
            .map(|(k, s)| s + 1.5 * 0.005 * w(f3, k as f64 * dt))
            .collect();
        let b = bands(&extra, &lin, dt);
        assert!((b[3].coherence - 0.5f64.sqrt()).abs() < 1e-6, "{b:?}");
    }
}
