//! The Verlet neighbour list: when it must be rebuilt (the skin used up, or about to be), and the rebuild,
//! which re-sorts the fluid by cell for locality.

use super::Flume;
use crate::sph::nnps::Points;
use crate::sph::particles::permute;
use rayon::prelude::*;

impl Flume {
    /// Leapfrog: twice the largest distance from its reference position that a particle will have at the end
    /// of a step of `dt` (to `t_new_s`), the most two particles can have closed in since the list was built. The
    /// fluid lands at x + dt v + dt²/2 a (leapfrog stage L3), the paddle where its drive says; NaN poisons it.
    pub(super) fn end_reach(&self, dt: f64, t_new_s: f64) -> f64 {
        let (ps, r) = (&self.ps, &self.rates);
        let paddle_x = self.drive_at(t_new_s).x_m;
        let d2 = self.largest_shift_sq(
            |i| {
                (
                    ps.x[i] + dt * (ps.vx[i] + 0.5 * dt * r.ax[i]),
                    ps.y[i] + dt * (ps.vy[i] + 0.5 * dt * r.ay[i]),
                )
            },
            |k, _| self.paddle_rest_x[k] + self.paddle_scale[k] * paddle_x,
        );
        2.0 * d2.sqrt()
    }

    /// The largest squared distance of a fluid particle at `fluid(i)` or a paddle particle (k-th, index i) at
    /// abscissa `paddle_x(k, i)` from its reference position; a NaN position counts as infinitely far.
    fn largest_shift_sq(
        &self,
        fluid: impl Fn(usize) -> (f64, f64) + Sync,
        paddle_x: impl Fn(usize, usize) -> f64,
    ) -> f64 {
        let (rx, ry) = (&self.ref_x, &self.ref_y);
        let d2 = (self.ps.n_boundary..self.ps.len())
            .into_par_iter()
            .with_min_len(4096)
            .map(|i| {
                let (x, y) = fluid(i);
                let d2 = (x - rx[i]).powi(2) + (y - ry[i]).powi(2);
                if d2.is_nan() {
                    f64::INFINITY
                } else {
                    d2
                }
            })
            .reduce(|| 0.0, f64::max);
        self.paddle_idx.iter().enumerate().fold(d2, |m, (k, &i)| {
            let i = i as usize;
            let d2 = (paddle_x(k, i) - rx[i]).powi(2) + (self.ps.y[i] - ry[i]).powi(2);
            m.max(if d2.is_nan() { f64::INFINITY } else { d2 })
        })
    }

    /// Room between the list radius and the support 2h (m).
    pub(super) fn skin(&self) -> f64 {
        self.list_radius - 2.0 * self.params.h_m
    }

    pub(super) fn rebuild_if(&mut self, needed: bool) {
        if needed {
            self.rebuild_neighbours();
        }
    }

    pub(super) fn needs_rebuild(&self) -> bool {
        let n = self.ps.len();
        if self.nl.len() != n || self.ref_x.len() != n {
            return true;
        }
        let ps = &self.ps;
        let d2 = self.largest_shift_sq(|i| (ps.x[i], ps.y[i]), |_, i| ps.x[i]);
        // Two particles approach by at most twice the largest displacement; keep room for the coming step and
        // its shift.
        let ahead =
            2.0 * self.max_speed.max(self.paddle_speed) * self.stats.last_dt_s + self.shift_cap();
        let reach = 2.0 * (d2.sqrt() + ahead);
        reach.is_nan() || reach >= self.skin()
    }

    pub(super) fn rebuild_neighbours(&mut self) {
        let nb = self.ps.n_boundary;
        // Re-sort fluid by cell so that neighbours sit close in memory.
        self.sorter.build(
            Points::new(&self.ps.x[nb..], &self.ps.y[nb..]),
            self.list_radius,
        );
        self.perm.clear();
        self.perm.extend_from_slice(self.sorter.order());
        self.ps
            .permute_fluid(&self.perm, &mut self.scratch_f, &mut self.scratch_u);
        // Leapfrog's carried rates follow their particles, and so do the indices of their extremes.
        if let Some(st) = &mut self.carried {
            let r = &mut self.rates;
            for arr in [&mut r.ax, &mut r.ay, &mut r.drho] {
                permute(&mut arr[nb..], &self.perm, &mut self.scratch_f);
            }
            if !r.shift.is_empty() {
                permute(&mut r.shift[nb..], &self.perm, &mut self.shift_dr);
            }
            for i in [&mut st.max_accel_sq.1, &mut st.max_visc.1] {
                if let Some(k) = i
                    .checked_sub(nb)
                    .and_then(|old| self.perm.iter().position(|&j| j as usize == old))
                {
                    *i = nb + k;
                }
            }
        }
        let ps = &self.ps;
        let pts = Points::new(&ps.x, &ps.y);
        self.cells.build(pts, self.list_radius);
        self.cells.fill(pts, self.list_radius, &mut self.nl);
        self.ref_x.clear();
        self.ref_x.extend_from_slice(&ps.x);
        self.ref_y.clear();
        self.ref_y.extend_from_slice(&ps.y);
        self.stats.neighbour_rebuilds += 1;
    }
}
