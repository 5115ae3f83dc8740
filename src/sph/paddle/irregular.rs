//! The irregular-wave drives: the seed's blended cycles ([`Cycles`]) and a random-phase sea from a spectrum
//! ([`SpectralSea`]), with the scene types that describe them.

use super::theory::{dispersion_k, transfer_height_over_stroke, PaddleType};
use super::{smoothstep, PaddleDrive, PaddleState};
use crate::sph::rng::SplitMix64;
use serde::{Deserialize, Serialize};
// Doc links only: these doc comments are also the scene schema's descriptions, which keep the short link text.
#[cfg(doc)]
use super::PaddleMotion;

/// One cycle of an [`PaddleMotion::IrregularCycles`] signal.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct WaveCycle {
    /// Paddle amplitude A_i (m).
    pub amplitude_m: f64,
    /// Period T_i (s); the cycle lasts one period.
    pub period_s: f64,
}

/// How the cycles of an irregular signal are joined.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum CycleBlending {
    /// tanh blending at each junction t_{i+1}, steepness ω_i + ω_{i+1} (seed eqs. 1.15–1.16, after
    /// Gómez-Gesteira et al. 2005). The weights form a partition of unity and U is the exact derivative of X
    /// (the seed's eq. 1.14 drops the weights' derivative, so its U is not dX/dt), so the motion is C¹.
    #[default]
    TanhGomezGesteira2005,
    /// No blending: the velocity jumps at every junction. The seed reports this unstable; it is refused unless
    /// the scene also sets `paddle.allow_discontinuous = true` (for stability studies).
    None,
}

/// Spectral shapes.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "shape", rename_all = "snake_case", deny_unknown_fields)]
pub enum SeaSpectrum {
    /// Pierson & Moskowitz (1964), in the form `S(f) ∝ f⁻⁵ exp(−5/4 (f_p/f)⁴)`.
    PiersonMoskowitz,
    /// JONSWAP (Hasselmann et al. 1973): Pierson–Moskowitz times `γ^exp(−(f − f_p)²/(2σ² f_p²))`,
    /// σ = 0.07 below f_p and 0.09 above.
    Jonswap {
        /// Peak enhancement γ. Default 3.3.
        #[serde(default)]
        gamma: Option<f64>,
    },
}

/// The seed's irregular signal: cycles joined by tanh blending (eqs. 1.13–1.16), see
/// [`PaddleMotion::IrregularCycles`].
#[derive(Clone, Debug)]
pub struct Cycles {
    /// (start time, amplitude, ω) per cycle, and the end of the last.
    cycles: Vec<(f64, f64, f64)>,
    end: f64,
    blending: CycleBlending,
    ramp: f64,
}

impl Cycles {
    pub fn new(cycles: &[WaveCycle], blending: CycleBlending, ramp_s: f64) -> Cycles {
        let mut t = 0.0;
        let cycles = cycles
            .iter()
            .map(|c| {
                let start = t;
                t += c.period_s;
                (
                    start,
                    c.amplitude_m,
                    2.0 * std::f64::consts::PI / c.period_s,
                )
            })
            .collect();
        Cycles {
            cycles,
            end: t,
            blending,
            ramp: ramp_s,
        }
    }

    /// Blending step σ at a junction t_j with steepness s, and its derivative.
    fn step(t: f64, tj: f64, steep: f64) -> (f64, f64) {
        let th = (steep * (t - tj)).tanh();
        (0.5 * (1.0 + th), 0.5 * steep * (1.0 - th * th))
    }

    /// Weight of cycle i and its derivative: σ_i − σ_{i+1} (σ of the first cycle's start is 1).
    fn weight(&self, i: usize, t: f64) -> (f64, f64) {
        let n = self.cycles.len();
        let omega = |j: usize| self.cycles[j].2;
        let (lo, dlo) = if i == 0 {
            (1.0, 0.0)
        } else {
            Self::step(t, self.cycles[i].0, omega(i - 1) + omega(i))
        };
        let (next_t, steep) = if i + 1 < n {
            (self.cycles[i + 1].0, omega(i) + omega(i + 1))
        } else {
            (self.end, 2.0 * omega(i))
        };
        let (hi, dhi) = Self::step(t, next_t, steep);
        (lo - hi, dlo - dhi)
    }
}

impl PaddleDrive for Cycles {
    fn at(&self, t_s: f64) -> PaddleState {
        let t = t_s.max(0.0);
        let (x, u) = match self.blending {
            CycleBlending::TanhGomezGesteira2005 => {
                self.cycles
                    .iter()
                    .enumerate()
                    .fold((0.0, 0.0), |(x, u), (i, &(ti, a, w))| {
                        let (wt, dwt) = self.weight(i, t);
                        let (sin, cos) = (w * (t - ti)).sin_cos();
                        (x + wt * a * sin, u + dwt * a * sin + wt * a * w * cos)
                    })
            }
            CycleBlending::None => match self.cycles.iter().rev().find(|c| c.0 <= t) {
                Some(&(ti, a, w)) if t < self.end => {
                    let (sin, cos) = (w * (t - ti)).sin_cos();
                    (a * sin, a * w * cos)
                }
                _ => (0.0, 0.0),
            },
        };
        let (s, ds) = smoothstep(t, self.ramp);
        PaddleState {
            x_m: s * x,
            u_m_s: ds * x + s * u,
        }
    }
}

/// A sum of linear components with random phases, see [`PaddleMotion::Spectrum`](super::PaddleMotion::Spectrum).
#[derive(Clone, Debug)]
pub struct SpectralSea {
    /// (paddle amplitude, ω, phase) per component.
    components: Vec<(f64, f64, f64)>,
    ramp: f64,
    /// Surface amplitudes a_n (m) and frequencies f_n (Hz), for checks.
    pub surface: Vec<(f64, f64)>,
}

impl SpectralSea {
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        kind: PaddleType,
        spectrum: SeaSpectrum,
        hs: f64,
        tp: f64,
        depth: f64,
        n: usize,
        seed: u64,
        ramp_s: f64,
        g: f64,
    ) -> SpectralSea {
        let fp = 1.0 / tp;
        let (f0, f1) = (0.5 * fp, 3.0 * fp);
        let df = (f1 - f0) / n as f64;
        let gamma = match spectrum {
            SeaSpectrum::PiersonMoskowitz => 1.0,
            SeaSpectrum::Jonswap { gamma } => gamma.unwrap_or(3.3),
        };
        let shape = |f: f64| {
            let pm = f.powi(-5) * (-1.25 * (fp / f).powi(4)).exp();
            let sigma = if f <= fp { 0.07 } else { 0.09 };
            pm * gamma.powf((-(f - fp).powi(2) / (2.0 * sigma * sigma * fp * fp)).exp())
        };
        let freqs: Vec<f64> = (0..n).map(|i| f0 + (i as f64 + 0.5) * df).collect();
        let m0: f64 = freqs.iter().map(|&f| shape(f) * df).sum();
        // Scale so that 4 √m₀ = H_s.
        let scale = (hs / 4.0).powi(2) / m0;
        let mut rng = SplitMix64(seed);
        let mut surface = Vec::with_capacity(n);
        let components = freqs
            .iter()
            .map(|&f| {
                let a = (2.0 * scale * shape(f) * df).sqrt();
                let omega = 2.0 * std::f64::consts::PI * f;
                let k = dispersion_k(omega, depth, g);
                let phase = 2.0 * std::f64::consts::PI * rng.next_f64();
                surface.push((a, f));
                // H/S = 2a / (2 X_amp).
                (
                    a / transfer_height_over_stroke(kind, k, depth),
                    omega,
                    phase,
                )
            })
            .collect();
        SpectralSea {
            components,
            ramp: ramp_s,
            surface,
        }
    }
}

impl PaddleDrive for SpectralSea {
    fn at(&self, t_s: f64) -> PaddleState {
        let t = t_s.max(0.0);
        let (x, u) = self
            .components
            .iter()
            .fold((0.0, 0.0), |(x, u), &(a, w, ph)| {
                let (sin, cos) = (w * t + ph).sin_cos();
                (x + a * sin, u + a * w * cos)
            });
        // The sum does not start at rest: ramp it in, and start from X = 0 by subtracting X(0) under the ramp.
        let x_start = self
            .components
            .iter()
            .map(|&(a, _, ph)| a * ph.sin())
            .sum::<f64>();
        let (s, ds) = smoothstep(t, self.ramp);
        PaddleState {
            x_m: s * (x - x_start),
            u_m_s: ds * (x - x_start) + s * u,
        }
    }
}
