//! The sponge layer, a wave-absorbing zone: its damping law and its application to the fluid (stage 2 of the
//! flume's step), in one place.

use super::particles::Particles;
use rayon::prelude::*;

/// A sponge layer: after each step, fluid velocities with `x > x_start_m` are multiplied by
/// `exp(−σ_max ξ² dt)`, `ξ = min(1, (x − x_start_m)/(x_end_m − x_start_m))`: a quadratic ramp in damping rate,
/// so the wave meets no sudden change (after Israeli & Orszag 1981's absorbing layers).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sponge {
    pub x_start_m: f64,
    pub x_end_m: f64,
    /// σ_max (1/s).
    pub strength_per_s: f64,
}

impl Sponge {
    /// The velocity factor over a step `dt_s` at abscissa `x_m`.
    #[inline]
    pub fn factor(&self, x_m: f64, dt_s: f64) -> f64 {
        let xi = ((x_m - self.x_start_m) / (self.x_end_m - self.x_start_m)).clamp(0.0, 1.0);
        (-self.strength_per_s * xi * xi * dt_s).exp()
    }

    /// Damp the fluid's velocities over a step of `dt_s` by [`Sponge::factor`] (boundary particles untouched).
    pub(crate) fn damp(&self, ps: &mut Particles, dt_s: f64) {
        let nb = ps.n_boundary;
        ps.vx[nb..]
            .par_iter_mut()
            .zip(&mut ps.vy[nb..])
            .zip(&ps.x[nb..])
            .with_min_len(4096)
            .for_each(|((vx, vy), &x)| {
                if x > self.x_start_m {
                    let f = self.factor(x, dt_s);
                    *vx *= f;
                    *vy *= f;
                }
            });
    }
}
