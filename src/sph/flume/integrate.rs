//! The integrators' updates: the rates they read, the symplectic predictor and corrector, the leapfrog's kicks,
//! and the free-surface rule they all apply to the fluid's density.

use super::Flume;
use crate::sph::methods::FreeSurfaceRule;
use crate::sph::pair::{pack, RateStats};
use crate::sph::particles::Particles;
use rayon::prelude::*;

impl Flume {
    /// Pack the current state and compute the rates from it.
    pub(super) fn rates(&mut self) -> RateStats {
        pack(&self.ps, &mut self.packed);
        self.pack_wall_normals();
        self.pack_wall_shear();
        if self.model.needs_density_gradients() {
            self.model.density_gradients(
                &self.ps,
                &mut self.packed,
                &self.nl,
                &mut self.density_gradients,
            );
        }
        let x_held = self.x_held();
        let folded = self.shift_folded();
        let stats = self.model.rates(
            &self.ps,
            &self.packed,
            &self.nl,
            x_held,
            &mut self.rates,
            folded.then_some(&mut self.shift_sums),
        );
        if folded {
            self.fold_shift_directions();
        }
        self.wall_shear_continuity(x_held);
        stats
    }

    /// Beyond this abscissa (m) particles are held at rest this step: the wave front of
    /// [`crate::sph::Activity::HeldAheadOfWaveFront`] at the step's start (it moves c dt ≪ its margin in a step).
    pub(super) fn x_held(&self) -> f64 {
        match self.params.held_ahead {
            None => f64::INFINITY,
            Some(a) => a.x0_m + a.celerity_m_s * self.time_s,
        }
    }

    pub(super) fn predict(&mut self, dt: f64) {
        let half = 0.5 * dt;
        let ps = &mut self.ps;
        let (nb, ne) = (ps.n_boundary, ps.n_evolving);
        // Only what the corrector reads: fluid state, and the density of evolving boundary particles.
        self.x0[nb..].copy_from_slice(&ps.x[nb..]);
        self.y0[nb..].copy_from_slice(&ps.y[nb..]);
        self.vx0[nb..].copy_from_slice(&ps.vx[nb..]);
        self.vy0[nb..].copy_from_slice(&ps.vy[nb..]);
        self.rho0[nb..].copy_from_slice(&ps.rho[nb..]);
        self.rho0[..ne].copy_from_slice(&ps.rho[..ne]);
        let r = &self.rates;
        let fs = free_surface(self.params.free_surface, self.params.rho0_kg_m3);
        for_each_fluid(ps, |i, x, y, vx, vy, rho| {
            *x += half * *vx;
            *y += half * *vy;
            *vx += half * r.ax[i];
            *vy += half * r.ay[i];
            *rho = fs(*rho + half * r.drho[i]);
        });
        let floor = self.params.rho0_kg_m3;
        for i in 0..ne {
            ps.rho[i] = (ps.rho[i] + half * r.drho[i]).max(floor);
        }
    }

    pub(super) fn correct(&mut self, dt: f64) {
        let ps = &mut self.ps;
        let ne = ps.n_evolving;
        let r = &self.rates;
        let (x0, y0, vx0, vy0, rho0) = (&self.x0, &self.y0, &self.vx0, &self.vy0, &self.rho0);
        let fs = free_surface(self.params.free_surface, self.params.rho0_kg_m3);
        // ρ^{n+1} = ρ^n (2 − ε)/(2 + ε), ε = −(dρ/dt)^{n+½} dt / ρ^{n+½} (DualSPHysics' symplectic density).
        let density = |i: usize, rho_half: f64| {
            let eps = -r.drho[i] / rho_half * dt;
            rho0[i] * (2.0 - eps) / (2.0 + eps)
        };
        for_each_fluid(ps, |i, x, y, vx, vy, rho| {
            let (ux, uy) = (vx0[i] + dt * r.ax[i], vy0[i] + dt * r.ay[i]);
            *x = x0[i] + 0.5 * dt * (vx0[i] + ux);
            *y = y0[i] + 0.5 * dt * (vy0[i] + uy);
            *vx = ux;
            *vy = uy;
            *rho = fs(density(i, *rho));
        });
        let floor = self.params.rho0_kg_m3;
        for i in 0..ne {
            ps.rho[i] = density(i, ps.rho[i]).max(floor);
        }
    }

    /// Leapfrog stage L3: x += dt v + dt²/2 a, and the predicted v* = v + dt a, ρ* = ρ + dt dρ/dt that the end
    /// evaluation reads (Price et al. 2018: v* is the half-step kick's velocity kicked on by the same rate).
    pub(super) fn leapfrog_predict(&mut self, dt: f64) {
        let ps = &mut self.ps;
        let ne = ps.n_evolving;
        let r = &self.rates;
        let fs = free_surface(self.params.free_surface, self.params.rho0_kg_m3);
        for_each_fluid(ps, |i, x, y, vx, vy, rho| {
            *x += dt * (*vx + 0.5 * dt * r.ax[i]);
            *y += dt * (*vy + 0.5 * dt * r.ay[i]);
            *vx += dt * r.ax[i];
            *vy += dt * r.ay[i];
            *rho = fs(*rho + dt * r.drho[i]);
        });
        if self.params.boundary.boundary_continuity() {
            let floor = self.params.rho0_kg_m3;
            for i in 0..ne {
                ps.rho[i] = (ps.rho[i] + dt * r.drho[i]).max(floor);
            }
        }
    }

    /// Leapfrog stage L6: v = v* + dt/2 (a_end − a_start), ρ likewise: the trapezoidal rule over the step.
    pub(super) fn leapfrog_correct(&mut self, dt: f64) {
        let ps = &mut self.ps;
        let ne = ps.n_evolving;
        let (r, r0) = (&self.rates, &self.rates_prev);
        let half = 0.5 * dt;
        let fs = free_surface(self.params.free_surface, self.params.rho0_kg_m3);
        for_each_fluid(ps, |i, _, _, vx, vy, rho| {
            *vx += half * (r.ax[i] - r0.ax[i]);
            *vy += half * (r.ay[i] - r0.ay[i]);
            *rho = fs(*rho + half * (r.drho[i] - r0.drho[i]));
        });
        if self.params.boundary.boundary_continuity() {
            let floor = self.params.rho0_kg_m3;
            for i in 0..ne {
                ps.rho[i] = (ps.rho[i] + half * (r.drho[i] - r0.drho[i])).max(floor);
            }
        }
    }
}

/// The free-surface rule as a density map.
pub(super) fn free_surface(rule: FreeSurfaceRule, rho0: f64) -> impl Fn(f64) -> f64 + Sync {
    let beta_rho0 = match rule {
        FreeSurfaceRule::Off => f64::NEG_INFINITY,
        FreeSurfaceRule::Koshizuka1996 { beta } => beta * rho0,
    };
    move |rho| if rho < beta_rho0 { rho0 } else { rho }
}

/// `f(i, x, y, vx, vy, ρ)` on every fluid particle i, in parallel: the integrators' per-particle updates.
pub(super) fn for_each_fluid(
    ps: &mut Particles,
    f: impl Fn(usize, &mut f64, &mut f64, &mut f64, &mut f64, &mut f64) + Sync + Send,
) {
    let nb = ps.n_boundary;
    ps.x[nb..]
        .par_iter_mut()
        .zip(&mut ps.y[nb..])
        .zip(&mut ps.vx[nb..])
        .zip(&mut ps.vy[nb..])
        .zip(&mut ps.rho[nb..])
        .enumerate()
        .with_min_len(1024)
        .for_each(|(k, ((((x, y), vx), vy), rho))| f(nb + k, x, y, vx, vy, rho));
}
