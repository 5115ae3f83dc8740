//! The boundary: the paddle's particles moved by their drive, and the pressure stage: the equation of state for
//! the fluid and the evolving boundary particles, then the walls' own rule (under continuity, mirror particles
//! copy their parents; Adami et al.'s walls extrapolate from the fluid).

use super::Flume;
use crate::sph::eos::tait_pressure;
use crate::sph::kernel::Kernel;
use crate::sph::nnps::NeighbourList;
use crate::sph::paddle::{PaddleDrive, PaddleState};
use crate::sph::pair::{packed, PairState};
use crate::sph::params::WallId;
use crate::sph::particles::ParticleKind;
use rayon::prelude::*;
use std::f64::consts::FRAC_1_SQRT_2;

/// Wall particle `w`'s fluid neighbours f (the row's entries from `nb` on) with r_w − r_f and the weight W_wf:
/// the terms of the Shepard sums by which Adami et al. (2012) give a wall particle the fluid's pressure (eq. 27)
/// and velocity (eq. 22).
pub(super) fn fluid_weights<'a>(
    nl: &'a NeighbourList,
    nb: usize,
    x: &'a [f64],
    y: &'a [f64],
    kernel: &'a Kernel,
    w: usize,
) -> impl Iterator<Item = (usize, f64, f64, f64)> + 'a {
    nl.row(w)
        .iter()
        .map(|&f| f as usize)
        .filter(move |&f| f >= nb)
        .map(move |f| {
            let (dx, dy) = (x[w] - x[f], y[w] - y[f]);
            (f, dx, dy, kernel.w((dx * dx + dy * dy).sqrt()))
        })
}

impl Flume {
    /// Note the paddle's particles, their rest abscissae and how far each moves per metre of X.
    pub(super) fn index_paddle(&mut self) {
        for i in 0..self.ps.n_boundary {
            if self.ps.boundary_kind[i] == ParticleKind::Paddle {
                self.paddle_idx.push(i as u32);
                self.paddle_rest_x.push(self.ps.x[i]);
                let flap = self.geometry.tank.paddle.as_ref().is_some_and(|p| p.flap);
                let d = self.geometry.still_level_m();
                self.paddle_scale.push(if flap && d > 0.0 {
                    self.ps.y[i].max(0.0) / d
                } else {
                    1.0
                });
            }
        }
    }

    /// The paddle's state at `t_s`: the commands' path when commands drive it, else the prescribed drive's.
    pub(super) fn drive_at(&self, t_s: f64) -> PaddleState {
        match &self.commands {
            Some(c) => c.at(t_s),
            None => self.drive.at(t_s),
        }
    }

    /// Put the paddle particles where the drive says at `t_s`.
    pub(super) fn move_paddle(&mut self, t_s: f64) {
        if self.paddle_idx.is_empty() {
            return;
        }
        let PaddleState { x_m, u_m_s } = self.drive_at(t_s);
        // The drive gives position and velocity only (it is C¹, not C²): the acceleration by a backward
        // difference, which reads no later than `t_s`, where an external command's path is already fixed.
        const EPS_S: f64 = 1e-6;
        let t0 = (t_s - EPS_S).max(0.0);
        let a_m_s2 = if t_s > t0 {
            (u_m_s - self.drive_at(t0).u_m_s) / (t_s - t0)
        } else {
            0.0
        };
        let mut fastest = 0.0f64;
        for (k, &i) in self.paddle_idx.iter().enumerate() {
            let c = self.paddle_scale[k];
            self.ps.x[i as usize] = self.paddle_rest_x[k] + c * x_m;
            self.ps.vx[i as usize] = c * u_m_s;
            self.ps.vy[i as usize] = 0.0;
            self.wall_ax[i as usize] = c * a_m_s2;
            fastest = fastest.max(c);
        }
        self.paddle_speed = self.paddle_speed.max(fastest * u_m_s.abs());
    }

    /// Pressure of every particle: the equation of state for the fluid and the evolving boundary particles,
    /// then the boundary's own rule (continuity walls' mirrors copy their parents, or Adami et al.'s walls).
    pub(super) fn update_pressure(&mut self) {
        let (rho0, b, gamma) = (
            self.params.rho0_kg_m3,
            self.params.tait_b(),
            self.params.gamma,
        );
        let ps = &mut self.ps;
        let (ne, nb) = (ps.n_evolving, ps.n_boundary);
        ps.p[..ne]
            .par_iter_mut()
            .zip(&ps.rho[..ne])
            .with_min_len(1024)
            .for_each(|(p, &r)| *p = tait_pressure(r, rho0, b, gamma));
        ps.p[nb..]
            .par_iter_mut()
            .zip(&ps.rho[nb..])
            .with_min_len(1024)
            .for_each(|(p, &r)| *p = tait_pressure(r, rho0, b, gamma));
        if self.params.boundary.boundary_continuity() {
            self.mirrors_copy_parents();
        } else {
            self.adami_wall_pressure();
        }
        self.beach_wall_velocity();
    }

    /// Walls whose density evolves by continuity: each mirror particle takes its parent's pressure and density.
    fn mirrors_copy_parents(&mut self) {
        let ps = &mut self.ps;
        for i in ps.n_evolving..ps.n_boundary {
            let j = ps.mirror_parent[i] as usize;
            ps.p[i] = ps.p[j];
            ps.rho[i] = ps.rho[j];
        }
    }

    /// Adami et al. (2012), eq. 27: p_w = Σ_f (p_f + ρ_f (g − a_w)·(r_w − r_f)) W_wf / Σ_f W_wf, a_w the wall's
    /// acceleration (the paddle's; 0 elsewhere), from the fluid's pressure just updated. The mirrors behind
    /// extrapolate hydrostatically from their parents, and every boundary particle's density follows its pressure.
    fn adami_wall_pressure(&mut self) {
        let rho0 = self.params.rho0_kg_m3;
        let ps = &mut self.ps;
        let (ne, nb) = (ps.n_evolving, ps.n_boundary);
        let kernel = *self.model.kernel();
        let [gx, gy] = self.params.gravity_m_s2;
        let wall_ax = &self.wall_ax;
        let nl = &self.nl;
        let (x, y, rho_f, p_f) = (&ps.x, &ps.y, &ps.rho, &ps.p);
        let mut wall_p = std::mem::take(&mut self.scratch_f);
        wall_p.resize(ne, 0.0);
        wall_p
            .par_iter_mut()
            .enumerate()
            .with_min_len(256)
            .for_each(|(w, pw)| {
                let (mut num, mut den) = (0.0, 0.0);
                for (f, dx, dy, wgt) in fluid_weights(nl, nb, x, y, &kernel, w) {
                    num += wgt * (p_f[f] + rho_f[f] * ((gx - wall_ax[w]) * dx + gy * dy));
                    den += wgt;
                }
                *pw = if den > 0.0 { (num / den).max(0.0) } else { 0.0 };
            });
        ps.p[..ne].copy_from_slice(&wall_p);
        self.scratch_f = wall_p;
        for i in ne..nb {
            let j = ps.mirror_parent[i] as usize;
            let ax = gx - self.wall_ax[j];
            ps.p[i] =
                (ps.p[j] + rho0 * (ax * (ps.x[i] - ps.x[j]) + gy * (ps.y[i] - ps.y[j]))).max(0.0);
        }
        for i in 0..nb {
            ps.rho[i] = self.params.density_at(ps.p[i]);
        }
    }

    /// The unit normal of boundary particle `i`'s wall, out of the fluid into the wall: what the Riemann pairs
    /// ([`crate::sph::PairFormulation::ZhangHuAdams2017`]) take as the wall's direction. The bed's corner
    /// blocks (beyond either end wall) take the diagonal.
    pub(super) fn wall_normal(&self, i: usize) -> [f64; 2] {
        let tank = &self.geometry.tank;
        let (x, y) = (self.ps.x[i], self.ps.y[i]);
        match self.ps.boundary_wall[i] {
            WallId::Bed if y < 0.0 && x < 0.0 => [-FRAC_1_SQRT_2, -FRAC_1_SQRT_2],
            WallId::Bed if y < 0.0 && x > tank.length_m => [FRAC_1_SQRT_2, -FRAC_1_SQRT_2],
            WallId::Beach => {
                let t = tank.beach.map_or(0.0, |b| b.tan_beta);
                let norm = (1.0 + t * t).sqrt();
                [t / norm, -1.0 / norm]
            }
            w => w.outward_normal(),
        }
    }

    /// Particle i as the pair loop sees it: [`packed`], with its wall's normal in the density-gradient slot of a
    /// boundary particle when the pairs are Riemann pairs (which read it there), and a beach particle's velocity
    /// by the beach's wall-shear model.
    pub(crate) fn pair_state(&self, i: usize) -> PairState {
        let mut s = packed(&self.ps, i);
        if self.model.riemann() && i < self.ps.n_boundary {
            s.grad_rho = self.wall_normal(i).map(|c| c as f32);
        }
        if let Some([vx, vy]) = self.wall_shear_velocity(i) {
            (s.vx, s.vy) = (vx, vy);
        }
        s
    }

    /// [`Flume::pair_state`] for every boundary particle of the packed state (Riemann pairs only).
    pub(super) fn pack_wall_normals(&mut self) {
        if self.model.riemann() {
            for i in 0..self.ps.n_boundary {
                self.packed[i].grad_rho = self.wall_normal(i).map(|c| c as f32);
            }
        }
    }
}
