//! The wavemaker: a vertical piston of paddle particles, and what drives it.
//!
//! A drive gives the paddle's displacement from rest X(t) (m, positive into the flume) and velocity U(t) (m/s).
//! Every drive here is C¹ from t = 0 (X(0) = U(0) = 0): jumps in position or velocity blow SPH up, which is why
//! the seed smooths its irregular signal.

use super::rng::SplitMix64;
use serde::{Deserialize, Serialize};

/// Paddle displacement (m) and velocity (m/s) at one time.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PaddleState {
    pub x_m: f64,
    pub u_m_s: f64,
}

/// Something that moves the paddle. Pure: the same time gives the same state.
pub trait PaddleDrive: Send + Sync {
    fn at(&self, t_s: f64) -> PaddleState;
}

/// A paddle at rest.
#[derive(Clone, Copy, Debug, Default)]
pub struct Still;

impl PaddleDrive for Still {
    fn at(&self, _t_s: f64) -> PaddleState {
        PaddleState::default()
    }
}

/// Paddle motions, as a scene names them. Every one is C¹ from rest at t = 0; X is the displacement at the still
/// water level (for a flap, the hinge is at the bed and lower particles move proportionally less).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "method", rename_all = "snake_case", deny_unknown_fields)]
pub enum PaddleMotion {
    /// Paddle at rest.
    Still,
    /// Solitary wave by Goring (1978), first-order Boussinesq (the seed's eq. 1.11):
    /// `dX/dt = c η(X, t) / (d + η(X, t))`, `η = H sech²(k(c t − X) − k x_c)`, `k = √(3H/(4d³))`,
    /// `c = √(g(d + H))`; total stroke `S = 2H/(k d)`. The crest leaves the paddle `3.8/(k c)` s after the start
    /// (so that the motion starts from rest to within sech²(3.8) = 0.2 %), and a smoothstep over the first
    /// `0.5/(k c)` s (where the motion has barely begun) makes the start exactly C¹.
    SolitaryGoring1978 {
        /// Wave height H (m).
        wave_height_m: f64,
        /// Still water depth d (m). Default: the highest fluid top above the bed.
        #[serde(default)]
        depth_m: Option<f64>,
    },
    /// Regular waves: first-order Biesel transfer function (piston `H/S = 2(cosh 2kd − 1)/(sinh 2kd + 2kd)`,
    /// flap `H/S = 4 (sinh kd/kd)(kd sinh kd − cosh kd + 1)/(sinh 2kd + 2kd)`), with a smoothstep ramp over the
    /// first periods and, for a piston, Madsen's (1971) second-order stroke
    /// `X₂ = (H²/(32d)) (3 cosh kd/sinh³ kd − 2/m₁) sin 2ωt` (m₁ = H/S) that cancels the spurious free second
    /// harmonic a sinusoidal piston radiates.
    RegularBiesel {
        /// Wave height H (m).
        wave_height_m: f64,
        /// Period T (s).
        period_s: f64,
        /// Still water depth d (m). Default: the highest fluid top above the bed.
        #[serde(default)]
        depth_m: Option<f64>,
        /// Ramp-up time (s). Default 2 periods.
        #[serde(default)]
        ramp_s: Option<f64>,
        /// Madsen's second-order correction (piston only). Default true for a piston.
        #[serde(default)]
        second_order: Option<bool>,
    },
    /// Irregular waves from cycles of different amplitude and period, cycle i being `A_i sin(ω_i (t − t_i))` over
    /// one period from `t_i`, joined by the tanh blending of the seed (eqs. 1.13–1.16, after Gómez-Gesteira et al.
    /// 2005), and ramped in from rest.
    IrregularCycles {
        /// The cycles, in order.
        cycles: Vec<WaveCycle>,
        /// How cycles are joined. Default `tanh_gomez_gesteira2005`.
        #[serde(default)]
        blending: CycleBlending,
        /// Ramp-up time (s). Default half the first period.
        #[serde(default)]
        ramp_s: Option<f64>,
    },
    /// Irregular waves from a spectrum: `components` linear waves at equally spaced frequencies in
    /// [0.5 f_p, 3 f_p], amplitudes `a_n = √(2 S(f_n) Δf)` scaled so that `4√m₀ = H_s`, random phases from
    /// `seed` (SplitMix64: the same seed gives the same sea on every machine), each through the paddle's
    /// transfer function; ramped in from rest.
    Spectrum {
        /// The spectral shape.
        spectrum: SeaSpectrum,
        /// Significant wave height H_s = H_m0 (m).
        significant_height_m: f64,
        /// Peak period T_p (s).
        peak_period_s: f64,
        /// Still water depth d (m). Default: the highest fluid top above the bed.
        #[serde(default)]
        depth_m: Option<f64>,
        /// Number of components. Default 64.
        #[serde(default)]
        components: Option<usize>,
        /// Seed of the random phases. Default 1.
        #[serde(default)]
        seed: Option<u64>,
        /// Ramp-up time (s). Default 2 peak periods.
        #[serde(default)]
        ramp_s: Option<f64>,
    },
    /// A paddle signal from a CSV file of `t_s,x_m[,u_m_s]` rows (header optional, `#` comments), joined by cubic
    /// Hermite segments (velocities from the file, or centred differences) and braked to rest after the last
    /// row over `ramp_s`. A signal that does not start at rest is ramped in over `ramp_s`
    /// (`on_discontinuity = "smooth"`, the default) or refused (`"reject"`).
    TimeSeries {
        /// CSV file, relative to the scene file.
        file: String,
        /// Ramp in (and brake) time (s). Default 0.5.
        #[serde(default)]
        ramp_s: Option<f64>,
        /// What to do with a signal that does not start at rest. Default smooth.
        #[serde(default)]
        on_discontinuity: OnDiscontinuity,
        /// The rows, read by the scene loader (not part of the file format).
        #[serde(skip)]
        #[schemars(skip)]
        samples: Vec<[f64; 3]>,
    },
    /// External commands (t, x, u) from a controller over the bus, the FMU's inputs or a replayed log, joined into
    /// C¹ motion as [`CommandDrive`] documents. Commands outside the limits are rejected with a reason.
    External {
        /// Largest |X| (m). Default: the most the tank allows both ways (room behind the paddle, and ahead of it).
        #[serde(default)]
        max_travel_m: Option<f64>,
        /// Largest |U| (m/s). Default 1.
        #[serde(default)]
        max_speed_m_s: Option<f64>,
        /// After the last command the paddle brakes to rest over this time (s). Default 0.5.
        #[serde(default)]
        brake_s: Option<f64>,
    },
}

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

/// What a prescribed signal that is not C¹ from rest does.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum OnDiscontinuity {
    /// Ramp it in (smoothstep) so that the motion is C¹.
    #[default]
    Smooth,
    /// Refuse the scene, naming the row.
    Reject,
}

/// Piston or flap.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum PaddleType {
    #[default]
    Piston,
    /// Hinged at the bed: a particle at height y moves by X y/d.
    Flap,
}

/// First-order transfer function H/S of a piston or a bed-hinged flap (Biesel 1951; Dean & Dalrymple 1991).
pub fn transfer_height_over_stroke(kind: PaddleType, k: f64, depth: f64) -> f64 {
    match kind {
        PaddleType::Piston => biesel_height_over_stroke(k, depth),
        PaddleType::Flap => {
            let kd = k * depth;
            4.0 * (kd.sinh() / kd) * (kd * kd.sinh() - kd.cosh() + 1.0)
                / ((2.0 * kd).sinh() + 2.0 * kd)
        }
    }
}

impl PaddleMotion {
    /// The command limits of an [`PaddleMotion::External`] motion (defaults applied, travel `default_travel_m`).
    pub fn command_limits(&self, default_travel_m: f64) -> Option<CommandLimits> {
        match *self {
            PaddleMotion::External {
                max_travel_m,
                max_speed_m_s,
                brake_s,
            } => Some(CommandLimits {
                max_travel_m: max_travel_m.unwrap_or(default_travel_m),
                max_speed_m_s: max_speed_m_s.unwrap_or(1.0),
                brake_s: brake_s.unwrap_or(0.5),
            }),
            _ => None,
        }
    }
}

/// `s(τ) = 3τ² − 2τ³` on [0, 1] and its derivative: the C¹ smoothstep used for every start.
fn smoothstep(t: f64, duration: f64) -> (f64, f64) {
    if duration <= 0.0 || t >= duration {
        return (1.0, 0.0);
    }
    if t <= 0.0 {
        return (0.0, 0.0);
    }
    let tau = t / duration;
    (
        tau * tau * (3.0 - 2.0 * tau),
        6.0 * tau * (1.0 - tau) / duration,
    )
}

/// Wavenumber k (1/m) of linear waves of angular frequency ω in depth d: `ω² = g k tanh(k d)` (Newton).
pub fn dispersion_k(omega: f64, depth: f64, g: f64) -> f64 {
    let mut k = omega * omega / g / (omega * omega * depth / g).sqrt().tanh().max(1e-12);
    for _ in 0..50 {
        let t = (k * depth).tanh();
        let f = g * k * t - omega * omega;
        let df = g * t + g * k * depth * (1.0 - t * t);
        let step = f / df;
        k -= step;
        if step.abs() < 1e-14 * k {
            break;
        }
    }
    k
}

/// Biesel's piston transfer function H/S.
pub fn biesel_height_over_stroke(k: f64, depth: f64) -> f64 {
    let kd2 = 2.0 * k * depth;
    2.0 * (kd2.cosh() - 1.0) / (kd2.sinh() + kd2)
}

/// Goring's solitary-wave paddle.
#[derive(Clone, Copy, Debug)]
pub struct Goring {
    h: f64,
    d: f64,
    k: f64,
    c: f64,
    /// Time shift: the crest's phase k(c t − X) starts at −`lead`.
    lead: f64,
    x0: f64,
    ramp: f64,
}

impl Goring {
    pub fn new(wave_height_m: f64, depth_m: f64, g: f64) -> Goring {
        let (h, d) = (wave_height_m, depth_m);
        let k = (3.0 * h / (4.0 * d * d * d)).sqrt();
        let c = (g * (d + h)).sqrt();
        let lead = 3.8;
        let mut s = Goring {
            h,
            d,
            k,
            c,
            lead,
            x0: 0.0,
            // Over phase 0.5 of the 3.8 lead-in the raw motion grows by under 0.3 % of the stroke, so the ramp
            // removes the start offset without reshaping the wave's front (a ramp over the whole lead-in did).
            ramp: 0.5 / (k * c),
        };
        s.x0 = s.raw(0.0).0;
        s
    }
    /// Total stroke S = 2H/(k d) (m).
    pub fn stroke(&self) -> f64 {
        2.0 * self.h / (self.k * self.d)
    }
    /// Goring's motion before the start correction: X solves `X = (H/(kd)) (1 + tanh(k(c t − X) − lead))`.
    fn raw(&self, t: f64) -> (f64, f64) {
        let a = self.h / (self.k * self.d);
        let mut x = a;
        for _ in 0..60 {
            let th = (self.k * (self.c * t - x) - self.lead).tanh();
            let f = x - a * (1.0 + th);
            let df = 1.0 + a * self.k * (1.0 - th * th);
            let step = f / df;
            x -= step;
            if step.abs() < 1e-15 * a.max(1e-12) {
                break;
            }
        }
        let sech2 = 1.0 - (self.k * (self.c * t - x) - self.lead).tanh().powi(2);
        let eta = self.h * sech2;
        (x, self.c * eta / (self.d + eta))
    }
}

impl PaddleDrive for Goring {
    fn at(&self, t_s: f64) -> PaddleState {
        let (x, u) = self.raw(t_s.max(0.0));
        let (s, ds) = smoothstep(t_s, self.ramp);
        PaddleState {
            x_m: s * (x - self.x0),
            u_m_s: ds * (x - self.x0) + s * u,
        }
    }
}

/// Regular waves through the first-order transfer function, with Madsen's (1971) second-order stroke for a
/// piston, ramped in.
#[derive(Clone, Copy, Debug)]
pub struct Biesel {
    half_stroke: f64,
    /// Amplitude of the second-order stroke (m), 0 without the correction.
    second: f64,
    omega: f64,
    ramp: f64,
}

impl Biesel {
    /// First-order piston.
    pub fn new(wave_height_m: f64, period_s: f64, depth_m: f64, ramp_s: f64, g: f64) -> Biesel {
        Biesel::with(
            PaddleType::Piston,
            false,
            wave_height_m,
            period_s,
            depth_m,
            ramp_s,
            g,
        )
    }

    pub fn with(
        kind: PaddleType,
        second_order: bool,
        wave_height_m: f64,
        period_s: f64,
        depth_m: f64,
        ramp_s: f64,
        g: f64,
    ) -> Biesel {
        let (h, d) = (wave_height_m, depth_m);
        let omega = 2.0 * std::f64::consts::PI / period_s;
        let k = dispersion_k(omega, d, g);
        let m1 = transfer_height_over_stroke(kind, k, d);
        let kd = k * d;
        let second = if second_order && kind == PaddleType::Piston {
            h * h / (32.0 * d) * (3.0 * kd.cosh() / kd.sinh().powi(3) - 2.0 / m1)
        } else {
            0.0
        };
        Biesel {
            half_stroke: 0.5 * h / m1,
            second,
            omega,
            ramp: ramp_s,
        }
    }
    /// Full first-order stroke S (m).
    pub fn stroke(&self) -> f64 {
        2.0 * self.half_stroke
    }
    /// Amplitude of the second-order stroke (m).
    pub fn second_order_amplitude(&self) -> f64 {
        self.second
    }
}

impl PaddleDrive for Biesel {
    fn at(&self, t_s: f64) -> PaddleState {
        // X = (S/2) sin ωt + X₂ sin 2ωt starts at rest in position but not in velocity: the ramp makes it C¹.
        let t = t_s.max(0.0);
        let (s, ds) = smoothstep(t, self.ramp);
        let (sin, cos) = (self.omega * t).sin_cos();
        let (sin2, cos2) = (2.0 * sin * cos, cos * cos - sin * sin);
        let x = self.half_stroke * sin + self.second * sin2;
        let u = self.half_stroke * self.omega * cos + 2.0 * self.omega * self.second * cos2;
        PaddleState {
            x_m: s * x,
            u_m_s: ds * x + s * u,
        }
    }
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

/// A sum of linear components with random phases, see [`PaddleMotion::Spectrum`].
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

/// A sampled paddle signal, see [`PaddleMotion::TimeSeries`].
#[derive(Clone, Debug)]
pub struct Sampled {
    knots: Vec<Knot>,
    /// Ramp-in time (s; 0 for a signal that starts at rest) and brake time after the last row (s).
    ramp: f64,
    brake: f64,
}

impl Sampled {
    /// From rows `[t, x, u]` (u NaN where the file gave none), in increasing time. Velocities missing are centred
    /// differences (one-sided at the ends).
    pub fn new(rows: &[[f64; 3]], ramp_s: f64, brake_s: f64) -> Sampled {
        let n = rows.len();
        let knots = (0..n)
            .map(|i| {
                let [t, x, u] = rows[i];
                let u = if u.is_nan() {
                    let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
                    if a == b {
                        0.0
                    } else {
                        (rows[b][1] - rows[a][1]) / (rows[b][0] - rows[a][0])
                    }
                } else {
                    u
                };
                Knot { t, x, u }
            })
            .collect();
        Sampled {
            knots,
            ramp: ramp_s,
            brake: brake_s,
        }
    }
}

impl PaddleDrive for Sampled {
    fn at(&self, t_s: f64) -> PaddleState {
        let first = self.knots[0];
        let last = *self.knots.last().expect("at least one row");
        let (x, u) = if t_s <= first.t {
            (first.x, 0.0)
        } else if t_s >= last.t {
            // Brake to rest, then hold.
            let end = Knot {
                t: last.t + self.brake.max(1e-9),
                x: last.x + 0.5 * last.u * self.brake,
                u: 0.0,
            };
            if t_s < end.t {
                hermite(&last, &end, t_s)
            } else {
                (end.x, 0.0)
            }
        } else {
            let i = self.knots.partition_point(|k| k.t <= t_s);
            hermite(&self.knots[i - 1], &self.knots[i], t_s)
        };
        // Ramp in from rest at t = 0 (the identity when the signal starts at rest and ramp is 0).
        let (s, ds) = smoothstep(t_s.max(0.0), self.ramp);
        if self.ramp <= 0.0 {
            return PaddleState { x_m: x, u_m_s: u };
        }
        PaddleState {
            x_m: s * x,
            u_m_s: ds * x + s * u,
        }
    }
}

impl PaddleMotion {
    /// The drive of a piston, with depth defaulting to `still_depth_m`.
    pub fn drive(&self, still_depth_m: f64, g: f64) -> Box<dyn PaddleDrive> {
        self.drive_for(PaddleType::Piston, still_depth_m, g)
    }

    /// The drive of a piston or flap, with depth defaulting to `still_depth_m`.
    pub fn drive_for(&self, kind: PaddleType, still_depth_m: f64, g: f64) -> Box<dyn PaddleDrive> {
        match *self {
            PaddleMotion::Still | PaddleMotion::External { .. } => Box::new(Still),
            PaddleMotion::IrregularCycles {
                ref cycles,
                blending,
                ramp_s,
            } => Box::new(Cycles::new(
                cycles,
                blending,
                ramp_s.unwrap_or(0.5 * cycles.first().map_or(0.0, |c| c.period_s)),
            )),
            PaddleMotion::Spectrum {
                spectrum,
                significant_height_m,
                peak_period_s,
                depth_m,
                components,
                seed,
                ramp_s,
            } => Box::new(SpectralSea::new(
                kind,
                spectrum,
                significant_height_m,
                peak_period_s,
                depth_m.unwrap_or(still_depth_m),
                components.unwrap_or(64),
                seed.unwrap_or(1),
                ramp_s.unwrap_or(2.0 * peak_period_s),
                g,
            )),
            PaddleMotion::TimeSeries {
                ref samples,
                ramp_s,
                ..
            } => {
                let ramp = ramp_s.unwrap_or(0.5);
                let at_rest = samples
                    .first()
                    .is_some_and(|r| r[1].abs() <= 1e-9 && (r[2].is_nan() || r[2].abs() <= 1e-9));
                Box::new(Sampled::new(
                    samples,
                    if at_rest { 0.0 } else { ramp },
                    ramp,
                ))
            }
            PaddleMotion::SolitaryGoring1978 {
                wave_height_m,
                depth_m,
            } => Box::new(Goring::new(
                wave_height_m,
                depth_m.unwrap_or(still_depth_m),
                g,
            )),
            PaddleMotion::RegularBiesel {
                wave_height_m,
                period_s,
                depth_m,
                ramp_s,
                second_order,
            } => Box::new(Biesel::with(
                kind,
                second_order.unwrap_or(kind == PaddleType::Piston),
                wave_height_m,
                period_s,
                depth_m.unwrap_or(still_depth_m),
                ramp_s.unwrap_or(2.0 * period_s),
                g,
            )),
        }
    }
}

/// One external paddle command: reach displacement `x_m` (m from rest, positive into the flume) with velocity
/// `u_m_s` (m/s) at simulated time `t_s` (s).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct PaddleCommand {
    pub t_s: f64,
    pub x_m: f64,
    pub u_m_s: f64,
}

/// Limits a command must respect, along the whole path to it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CommandLimits {
    /// Largest |X| (m).
    pub max_travel_m: f64,
    /// Largest |U| (m/s).
    pub max_speed_m_s: f64,
    /// After the last command the paddle brakes to rest over this time (s).
    pub brake_s: f64,
}

/// Why a command was not applied. Nothing changes when one is rejected.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum CommandError {
    #[error("the paddle is not taking commands (no paddle, or a prescribed motion drives it)")]
    NotCommanded,
    #[error("commands can only take over a paddle at rest")]
    NotAtRest,
    #[error("command has a non-finite value (t = {t_s}, x = {x_m}, u = {u_m_s})")]
    NonFinite { t_s: f64, x_m: f64, u_m_s: f64 },
    #[error(
        "command time {t_s} s is not after {after_s} s (the present, or the last accepted command)"
    )]
    NotAfter { t_s: f64, after_s: f64 },
    #[error(
        "the path to this command reaches |x| = {reach_m:.4} m, over the travel limit {limit_m} m"
    )]
    Travel { reach_m: f64, limit_m: f64 },
    #[error("the path to this command reaches |u| = {reach_m_s:.4} m/s, over the speed limit {limit_m_s} m/s")]
    Speed { reach_m_s: f64, limit_m_s: f64 },
    #[error("{limit} commands are already waiting for future times; this one is dropped")]
    QueueFull { limit: usize },
}

/// Most commands for future times held at once: a flood of commands cannot grow memory without bound.
pub const MAX_PENDING_COMMANDS: usize = 4096;

/// A knot of the paddle's path: time, displacement, velocity.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub(crate) struct Knot {
    t: f64,
    x: f64,
    u: f64,
}

/// The paddle following external commands: the one interpolation contract the bus, the FMU and replay share.
///
/// - Between knots the path is the cubic Hermite through both knots' positions and velocities, so position and
///   velocity are continuous (C¹) whatever arrives. The first knot is rest at t = 0.
/// - A command is for a future time: when it arrives at `now` past the last knot, the present state is pinned as
///   a knot first, so the path already travelled never changes.
/// - After the last knot the paddle brakes to rest over `brake_s` (a Hermite to u = 0, ending at x + u·brake/2),
///   then holds. Nothing is extrapolated beyond that.
/// - A command that is non-finite, not after the present and the last knot, or whose path would pass the travel
///   or speed limit is rejected with the reason and not applied; so is one arriving while
///   [`MAX_PENDING_COMMANDS`] future knots already wait. Knots in the past (all but the last at or before the
///   present) are dropped, so memory stays bounded.
#[derive(Clone, Debug)]
pub struct CommandDrive {
    limits: CommandLimits,
    knots: Vec<Knot>,
}

/// Hermite position and velocity between knots `a` and `b` at time `t`.
fn hermite(a: &Knot, b: &Knot, t: f64) -> (f64, f64) {
    let h = b.t - a.t;
    let s = ((t - a.t) / h).clamp(0.0, 1.0);
    let (s2, s3) = (s * s, s * s * s);
    let (h00, h10, h01, h11) = (
        2.0 * s3 - 3.0 * s2 + 1.0,
        s3 - 2.0 * s2 + s,
        -2.0 * s3 + 3.0 * s2,
        s3 - s2,
    );
    let (d00, d10, d01, d11) = (
        6.0 * s2 - 6.0 * s,
        3.0 * s2 - 4.0 * s + 1.0,
        -6.0 * s2 + 6.0 * s,
        3.0 * s2 - 2.0 * s,
    );
    let x = h00 * a.x + h10 * h * a.u + h01 * b.x + h11 * h * b.u;
    let u = (d00 * a.x + d01 * b.x) / h + d10 * a.u + d11 * b.u;
    (x, u)
}

/// Largest |x| and |u| along the Hermite from `a` to `b`, by dense sampling (64 points: a cubic's extremum is
/// found to well under 0.1 % of its range).
fn hermite_extremes(a: &Knot, b: &Knot) -> (f64, f64) {
    (0..=64).fold((0.0f64, 0.0f64), |(mx, mu), i| {
        let t = a.t + (b.t - a.t) * i as f64 / 64.0;
        let (x, u) = hermite(a, b, t);
        (mx.max(x.abs()), mu.max(u.abs()))
    })
}

impl CommandDrive {
    pub fn new(limits: CommandLimits) -> CommandDrive {
        CommandDrive {
            limits,
            knots: vec![Knot {
                t: 0.0,
                x: 0.0,
                u: 0.0,
            }],
        }
    }

    /// The brake segment after the last knot.
    fn brake(&self) -> (Knot, Knot) {
        let k = *self.knots.last().expect("the first knot is never removed");
        let end = Knot {
            t: k.t + self.limits.brake_s,
            x: k.x + 0.5 * k.u * self.limits.brake_s,
            u: 0.0,
        };
        (k, end)
    }

    /// Accept `cmd` at simulated time `now_s`, or say why not (and change nothing).
    pub fn push(&mut self, now_s: f64, cmd: PaddleCommand) -> Result<(), CommandError> {
        let PaddleCommand { t_s, x_m, u_m_s } = cmd;
        if !(t_s.is_finite() && x_m.is_finite() && u_m_s.is_finite()) {
            return Err(CommandError::NonFinite { t_s, x_m, u_m_s });
        }
        let last = self
            .knots
            .last()
            .expect("the first knot is never removed")
            .t;
        let after = now_s.max(last);
        if t_s <= after {
            return Err(CommandError::NotAfter {
                t_s,
                after_s: after,
            });
        }
        // The path before the present is never read again: keep only the last knot at or before `now_s`.
        let past = self.knots.partition_point(|k| k.t <= now_s);
        if past > 1 {
            self.knots.drain(..past - 1);
        }
        if self.knots.len() > MAX_PENDING_COMMANDS {
            return Err(CommandError::QueueFull {
                limit: MAX_PENDING_COMMANDS,
            });
        }
        let pinned = (now_s > last).then(|| {
            let s = self.at(now_s);
            Knot {
                t: now_s,
                x: s.x_m,
                u: s.u_m_s,
            }
        });
        let from = pinned.unwrap_or(*self.knots.last().expect("non-empty"));
        let to = Knot {
            t: t_s,
            x: x_m,
            u: u_m_s,
        };
        let brake_end = {
            let b = self.limits.brake_s;
            Knot {
                t: to.t + b,
                x: to.x + 0.5 * to.u * b,
                u: 0.0,
            }
        };
        let (x1, u1) = hermite_extremes(&from, &to);
        let (x2, u2) = if self.limits.brake_s > 0.0 {
            hermite_extremes(&to, &brake_end)
        } else {
            (0.0, 0.0)
        };
        let (reach_x, reach_u) = (x1.max(x2).max(x_m.abs()), u1.max(u2).max(u_m_s.abs()));
        if reach_x > self.limits.max_travel_m {
            return Err(CommandError::Travel {
                reach_m: reach_x,
                limit_m: self.limits.max_travel_m,
            });
        }
        if reach_u > self.limits.max_speed_m_s {
            return Err(CommandError::Speed {
                reach_m_s: reach_u,
                limit_m_s: self.limits.max_speed_m_s,
            });
        }
        if let Some(p) = pinned {
            self.knots.push(p);
        }
        self.knots.push(to);
        Ok(())
    }

    /// Time of the last accepted command (s), 0 before any.
    pub fn last_command_s(&self) -> f64 {
        self.knots.last().map_or(0.0, |k| k.t)
    }

    /// The knots, for a state snapshot.
    pub(crate) fn knots(&self) -> &[Knot] {
        &self.knots
    }

    /// A drive with these limits and knots (from a snapshot); `None` when the knots are not in time order.
    pub(crate) fn from_knots(limits: CommandLimits, knots: Vec<Knot>) -> Option<CommandDrive> {
        let ordered = !knots.is_empty() && knots.windows(2).all(|w| w[0].t < w[1].t);
        let finite = knots
            .iter()
            .all(|k| k.t.is_finite() && k.x.is_finite() && k.u.is_finite());
        (ordered && finite).then_some(CommandDrive { limits, knots })
    }

    pub fn limits(&self) -> CommandLimits {
        self.limits
    }
}

impl PaddleDrive for CommandDrive {
    fn at(&self, t_s: f64) -> PaddleState {
        let i = self.knots.partition_point(|k| k.t <= t_s);
        let (x, u) = if i >= self.knots.len() {
            let (a, b) = self.brake();
            if self.limits.brake_s > 0.0 && t_s < b.t {
                hermite(&a, &b, t_s)
            } else {
                (b.x, 0.0)
            }
        } else if i == 0 {
            (0.0, 0.0)
        } else {
            hermite(&self.knots[i - 1], &self.knots[i], t_s)
        };
        PaddleState { x_m: x, u_m_s: u }
    }
}

#[cfg(test)]
mod tests;
