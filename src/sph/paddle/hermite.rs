//! The cubic Hermite path through knots of time, displacement and velocity: C¹ whatever the knots, and the one
//! interpolation both the sampled drive and the command drive use.

use serde::{Deserialize, Serialize};

/// A knot of the paddle's path: time, displacement, velocity.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub(crate) struct Knot {
    pub(super) t: f64,
    pub(super) x: f64,
    pub(super) u: f64,
}

impl Knot {
    /// Where braking from this knot to rest over `brake_s` ends: at rest, `u·brake_s/2` further on, so that the
    /// Hermite between the two decelerates evenly. The one brake both the sampled and the command drive take
    /// after their last knot.
    #[inline]
    pub(super) fn brake_end(&self, brake_s: f64) -> Knot {
        Knot {
            t: self.t + brake_s,
            x: self.x + 0.5 * self.u * brake_s,
            u: 0.0,
        }
    }
}

/// Hermite position and velocity between knots `a` and `b` at time `t`.
#[inline]
pub(super) fn hermite(a: &Knot, b: &Knot, t: f64) -> (f64, f64) {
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
pub(super) fn hermite_extremes(a: &Knot, b: &Knot) -> (f64, f64) {
    (0..=64).fold((0.0f64, 0.0f64), |(mx, mu), i| {
        let t = a.t + (b.t - a.t) * i as f64 / 64.0;
        let (x, u) = hermite(a, b, t);
        (mx.max(x.abs()), mu.max(u.abs()))
    })
}
