//! The solitary-wave drive: Goring's (1978) paddle motion, see `PaddleMotion::SolitaryGoring1978`.

use super::{smoothstep, PaddleDrive, PaddleState};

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
