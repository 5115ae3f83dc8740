//! The regular-wave drive: a sinusoid through the first-order transfer function, with Madsen's (1971)
//! second-order stroke for a piston, see `PaddleMotion::RegularBiesel`.

use super::theory::{dispersion_k, transfer_height_over_stroke, PaddleType};
use super::{smoothstep, PaddleDrive, PaddleState};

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
