//! Particle shifting ([`ParticleShifting::Lind2012`]): a stage of its own, after the positions are updated;
//! under the leapfrog its gather is folded into the force pass ([`Flume::shift_folded`]).

use super::integrate::{for_each_fluid, free_surface};
use super::Flume;
use crate::sph::methods::{Integrator, ParticleShifting};
use crate::sph::pair::{pack, renormalised};
use rayon::prelude::*;

/// Below this smaller eigenvalue of the renormalisation matrix a particle is on the free surface (Marrone et al.
/// 2010 test the range 0.2–0.75 further with a scan region; all of it counts as surface here, the safe side).
const SURFACE_LAMBDA: f64 = 0.75;
/// Below this, spray: not shifted at all.
const SPRAY_LAMBDA: f64 = 0.2;

/// Where a fluid particle is, for shifting. One byte: the vicinity scan reads it for every neighbour.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(u8)]
pub(super) enum Place {
    #[default]
    Inside,
    Surface,
    Spray,
}

/// One fluid particle's unconstrained shift, its unit outward normal (used at the surface) and the gradients
/// of vx, vy and ρ (for the Taylor correction).
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Shift {
    dr: [f64; 2],
    normal: [f64; 2],
    grad: [[f64; 2]; 3],
}

impl Flume {
    /// The most a particle is shifted in one step (m); zero without shifting.
    pub(super) fn shift_cap(&self) -> f64 {
        match self.params.shifting {
            ParticleShifting::Off => 0.0,
            ParticleShifting::Lind2012 { .. } => {
                ParticleShifting::MAX_SHIFT_OVER_DX * self.params.dx_m
            }
        }
    }

    /// Whether the shift's sums come from the force pass ([`Integrator::Leapfrog`] without the Taylor correction,
    /// whose field gradients that pass does not gather): ∇C and M of the step's start, as DualSPHysics takes
    /// them from its interaction (Domínguez et al. 2022, Comput. Part. Mech. 9:867), instead of a gather of their
    /// own after the drift. One gather over the rows a step less.
    pub(super) fn shift_folded(&self) -> bool {
        matches!(
            (self.params.integrator, self.params.shifting),
            (
                Integrator::Leapfrog,
                ParticleShifting::Lind2012 {
                    taylor_correction: false,
                    ..
                }
            )
        )
    }

    /// `A h dt`: the shift is this times |v| times its direction.
    fn shift_scale(&self, dt: f64) -> f64 {
        match self.params.shifting {
            ParticleShifting::Off => 0.0,
            ParticleShifting::Lind2012 { coefficient, .. } => coefficient * self.params.h_m * dt,
        }
    }

    /// Shift the fluid (see [`ParticleShifting::Lind2012`]) after a step of `dt`. Two gather passes over the
    /// neighbour rows, so the result does not depend on the thread count: (1) ∇C, the renormalisation matrix,
    /// where the particle is and its normal; (2) the shift, kept tangent at the surface and within 2h of it,
    /// and capped. Particles held ahead of the wave front are not moved.
    pub(super) fn shift(&mut self, dt: f64) {
        let ParticleShifting::Lind2012 {
            taylor_correction, ..
        } = self.params.shifting
        else {
            return;
        };
        pack(&self.ps, &mut self.packed);
        let (nb, n) = (self.ps.n_boundary, self.ps.len());
        let scale = self.shift_scale(dt);
        let x_held = self.x_held();
        let (st, nl, model) = (&self.packed, &self.nl, &self.model);
        self.shifts.resize(n, Shift::default());
        self.shift_places.resize(n, Place::Inside);
        self.shifts[nb..]
            .par_iter_mut()
            .zip(&mut self.shift_places[nb..])
            .enumerate()
            .with_min_len(256)
            .for_each(|(k, (out, out_place))| {
                let a = nb + k;
                let s = &st[a];
                let sums = model.shift_row(s, nl.row(a), st, nb, taylor_correction);
                let d = if s.x > x_held {
                    0.0
                } else {
                    scale * s.vx.hypot(s.vy)
                };
                (*out, *out_place) = placed(sums.m_all, sums.grad_c, d);
                out.grad = sums.grad_fluid.map(|g| renormalised(sums.m_fluid, g));
            });
        let mut dr = std::mem::take(&mut self.shift_dr);
        dr.resize(n, [0.0; 2]);
        self.project_shifts(&mut dr, Some(self.shift_cap()));
        let fs = free_surface(self.params.free_surface, self.params.rho0_kg_m3);
        let shifts = &self.shifts;
        for_each_fluid(&mut self.ps, |i, x, y, vx, vy, rho| {
            let [sx, sy] = dr[i];
            *x += sx;
            *y += sy;
            if taylor_correction {
                // φ at the new position, to first order (Lind et al. 2012, eq. 10).
                let g = &shifts[i].grad;
                *vx += sx * g[0][0] + sy * g[0][1];
                *vy += sx * g[1][0] + sy * g[1][1];
                *rho = fs(*rho + sx * g[2][0] + sy * g[2][1]);
            }
        });
        self.shift_dr = dr;
    }

    /// The folded shift's direction of every fluid particle, from the sums the force pass just gathered (into
    /// `shift_sums`, on the rows and packed state of that pass): −∇C kept tangent at the surface and within 2h of
    /// it, not yet scaled nor capped. Into `rates.shift`, which travels with the carried rates.
    pub(super) fn fold_shift_directions(&mut self) {
        let (nb, n) = (self.ps.n_boundary, self.ps.len());
        self.shifts.resize(n, Shift::default());
        self.shift_places.resize(n, Place::Inside);
        let sums = &self.shift_sums;
        self.shifts[nb..]
            .par_iter_mut()
            .zip(&mut self.shift_places[nb..])
            .zip(&sums[nb..])
            .with_min_len(256)
            .for_each(|((out, out_place), s)| {
                (*out, *out_place) = placed(s.m_all, s.grad_c, 1.0);
            });
        let mut dir = std::mem::take(&mut self.rates.shift);
        dir.resize(n, [0.0; 2]);
        self.project_shifts(&mut dir, None);
        self.rates.shift = dir;
    }

    /// The folded shift after a step of `dt`: each fluid particle moves A h dt |v| along its direction from the
    /// step's start (`rates.shift`), capped; particles held ahead of the wave front are not moved.
    pub(super) fn shift_by_folded(&mut self, dt: f64) {
        let (scale, cap, x_held) = (self.shift_scale(dt), self.shift_cap(), self.x_held());
        let dir = &self.rates.shift;
        for_each_fluid(&mut self.ps, |i, x, y, vx, vy, _| {
            if *x > x_held {
                return;
            }
            // √(x² + y²), not `hypot`: these are well scaled (m/s, m), and glibc's hypot was 4 % of the step.
            let d = scale * (*vx * *vx + *vy * *vy).sqrt();
            let [mut sx, mut sy] = [d * dir[i][0], d * dir[i][1]];
            let len_sq = sx * sx + sy * sy;
            if len_sq > cap * cap {
                let len = len_sq.sqrt();
                (sx, sy) = (sx * cap / len, sy * cap / len);
            }
            *x += sx;
            *y += sy;
        });
    }

    /// Pass (2) of the shift, on the rows and packed state that `shifts` and `shift_places` were made from: each
    /// fluid particle's `shifts[a].dr`, kept tangent at the surface (its own normal) and within 2h of it (the
    /// nearest surface particle's), zero for spray, capped at `cap` when given, into `out`.
    fn project_shifts(&self, out: &mut [[f64; 2]], cap: Option<f64>) {
        let nb = self.ps.n_boundary;
        let support_sq = (2.0 * self.params.h_m).powi(2);
        let (st, nl) = (&self.packed, &self.nl);
        let (shifts, places) = (&self.shifts, &self.shift_places);
        out[nb..]
            .par_iter_mut()
            .enumerate()
            .with_min_len(256)
            .for_each(|(k, out)| {
                let a = nb + k;
                let sh = &shifts[a];
                let normal = match places[a] {
                    Place::Spray => {
                        *out = [0.0; 2];
                        return;
                    }
                    Place::Surface => Some(sh.normal),
                    // Within 2h of the surface: along the nearest surface particle's surface (first in row
                    // order on a tie).
                    Place::Inside => {
                        let (sa, mut best) = (&st[a], (support_sq, None));
                        for &b in nl.row(a) {
                            let b = b as usize;
                            if b < nb || places[b] == Place::Inside {
                                continue;
                            }
                            let r2 = (sa.x - st[b].x).powi(2) + (sa.y - st[b].y).powi(2);
                            if r2 < best.0 {
                                best = (r2, Some(shifts[b].normal));
                            }
                        }
                        best.1
                    }
                };
                let [mut x, mut y] = sh.dr;
                if let Some([nx, ny]) = normal {
                    let along = x * nx + y * ny;
                    x -= along * nx;
                    y -= along * ny;
                }
                if let Some(cap) = cap {
                    let len = x.hypot(y);
                    if len > cap {
                        (x, y) = (x * cap / len, y * cap / len);
                    }
                }
                *out = [x, y];
            });
    }
}

/// A fluid particle's place (by the smaller eigenvalue of M), its unit outward normal and its unconstrained
/// shift `−d ∇C`, from its M and ∇C.
fn placed(m_all: [f64; 3], grad_c: [f64; 2], d: f64) -> (Shift, Place) {
    let [mxx, mxy, myy] = m_all;
    let [gx, gy] = grad_c;
    let lambda = 0.5 * (mxx + myy) - (0.25 * (mxx - myy).powi(2) + mxy * mxy).sqrt();
    let place = if lambda < SPRAY_LAMBDA {
        Place::Spray
    } else if lambda < SURFACE_LAMBDA {
        Place::Surface
    } else {
        Place::Inside
    };
    // The outward normal is along −L ∇C, L = M⁻¹ (Marrone et al. 2010), or −∇C where M is singular.
    let [nx, ny] = renormalised(m_all, grad_c);
    let (nx, ny) = (-nx, -ny);
    let len = nx.hypot(ny);
    let normal = if len > 0.0 {
        [nx / len, ny / len]
    } else {
        [0.0; 2]
    };
    let shift = Shift {
        dr: [-d * gx, -d * gy],
        normal,
        grad: [[0.0; 2]; 3],
    };
    (shift, place)
}

#[cfg(test)]
mod tests {
    use super::super::tests::{fluid_index_of_id, tank_scene};
    use super::*;
    use crate::sph::pair::Rates;
    use crate::sph::rng::SplitMix64;

    /// ∇C of every fluid particle, through the pass the shift uses.
    fn concentration_gradients(f: &mut Flume) -> Vec<[f64; 2]> {
        pack(&f.ps, &mut f.packed);
        (f.ps.n_boundary..f.ps.len())
            .map(|a| {
                f.model
                    .shift_row(&f.packed[a], f.nl.row(a), &f.packed, f.ps.n_boundary, false)
                    .grad_c
            })
            .collect()
    }

    /// Still water 0.1 m deep (dx = 0.01 m) with every fluid particle below the top three rows moved by up to
    /// ±0.15 dx, all flowing at 0.5 m/s.
    fn disordered_tank() -> (Flume, f64) {
        let s = tank_scene(0.0, 0.1, "[sph.particle_shifting]\nmethod = \"lind2012\"\n");
        let mut f = s.flume();
        let top = (f.ps.n_boundary..f.ps.len())
            .map(|i| f.ps.y[i])
            .fold(f64::MIN, f64::max);
        for i in f.ps.n_boundary..f.ps.len() {
            // Drawn by particle id, so the disorder does not depend on the order the particles are stored in.
            let mut rng = SplitMix64(7 + f.ps.id[i] as u64);
            if f.ps.y[i] < top - 2.5 * 0.01 {
                f.ps.x[i] += 0.0015 * (2.0 * rng.next_f64() - 1.0);
                f.ps.y[i] += 0.0015 * (2.0 * rng.next_f64() - 1.0);
            }
            f.ps.vx[i] = 0.5;
        }
        f.rebuild_neighbours();
        (f, top)
    }

    fn rms(g: &[[f64; 2]], keep: impl Fn(usize) -> bool) -> f64 {
        let v: Vec<f64> = (0..g.len())
            .filter(|&k| keep(k))
            .map(|k| g[k][0].powi(2) + g[k][1].powi(2))
            .collect();
        (v.iter().sum::<f64>() / v.len() as f64).sqrt()
    }

    /// Shifting evens a disordered lattice (the concentration gradient inside falls) and leaves the flat free
    /// surface where it is: the top row moves along it, not up, so the water does not swell.
    #[test]
    fn shifting_evens_a_disordered_lattice_and_keeps_the_free_surface() {
        let (mut f, top) = disordered_tank();
        let nb = f.ps.n_boundary;
        let deep = |f: &Flume, k: usize| f.ps.y[nb + k] < top - 4.5 * 0.01;
        let g0 = concentration_gradients(&mut f);
        let before = rms(&g0, |k| deep(&f, k));
        let top_row: Vec<usize> = (nb..f.ps.len()).filter(|&i| f.ps.y[i] == top).collect();
        let x_top: Vec<f64> = top_row.iter().map(|&i| f.ps.x[i]).collect();
        // By id: the rebuilds below re-sort the fluid, so an index names another particle afterwards.
        let id_top: Vec<u32> = top_row.iter().map(|&i| f.ps.id[i]).collect();
        for _ in 0..300 {
            f.shift(1e-3);
            f.rebuild_neighbours();
        }
        let g1 = concentration_gradients(&mut f);
        let after = rms(&g1, |k| deep(&f, k));
        assert!(
            after < 0.5 * before,
            "RMS |∇C| inside {before:.3} → {after:.3} 1/m"
        );
        // The top row: no net rise (its particles sit on the surface; a shift along −∇C would lift them).
        let now = |id: u32| fluid_index_of_id(&f, id);
        let rise =
            id_top.iter().map(|&id| f.ps.y[now(id)] - top).sum::<f64>() / id_top.len() as f64;
        let moved = id_top
            .iter()
            .zip(&x_top)
            .map(|(&id, &x)| (f.ps.x[now(id)] - x).abs())
            .fold(0.0, f64::max);
        assert!(
            rise.abs() < 0.01 * 0.01,
            "the surface rose {rise:.2e} m (particles moved along it up to {moved:.2e} m)"
        );
    }

    /// The force pass that folds the shift in ([`PairModel::rates`] with its sums) gives the rates bit for bit as the
    /// pass without it, and the shift pass's M and ∇C to rounding (the products are taken in another order).
    #[test]
    fn the_folded_force_pass_gathers_the_shift_pass_sums_and_the_same_rates() {
        let (mut f, _) = disordered_tank();
        f.update_pressure();
        pack(&f.ps, &mut f.packed);
        let (nb, n) = (f.ps.n_boundary, f.ps.len());
        let (mut plain, mut folded) = (Rates::default(), Rates::default());
        plain.resize(n);
        folded.resize(n);
        let mut sums = Vec::new();
        let s0 = f
            .model
            .rates(&f.ps, &f.packed, &f.nl, f64::INFINITY, &mut plain, None);
        let s1 = f.model.rates(
            &f.ps,
            &f.packed,
            &f.nl,
            f64::INFINITY,
            &mut folded,
            Some(&mut sums),
        );
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(s0, s1);
        for (p, q) in [
            (&plain.ax, &folded.ax),
            (&plain.ay, &folded.ay),
            (&plain.drho, &folded.drho),
        ] {
            assert!(bits(p) == bits(q), "the rates changed with the fold");
        }
        let mut worst = 0.0f64;
        for (a, folded) in sums.iter().enumerate().skip(nb) {
            let s = f
                .model
                .shift_row(&f.packed[a], f.nl.row(a), &f.packed, nb, false);
            let own = s.m_all.iter().chain(&s.grad_c);
            let got = folded.m_all.iter().chain(&folded.grad_c);
            for (x, y) in own.zip(got) {
                worst = worst.max((x - y).abs() / x.abs().max(1.0));
            }
        }
        assert!(worst < 1e-12, "largest difference {worst:.2e}");
    }

    /// Water at rest is not shifted, and the shift does not depend on the thread count.
    #[test]
    fn shifting_leaves_water_at_rest_and_is_the_same_on_any_thread_count() {
        let (f, _) = disordered_tank();
        let mut rest = f.clone();
        for i in rest.ps.n_boundary..rest.ps.len() {
            rest.ps.vx[i] = 0.0;
        }
        let (x, y) = (rest.ps.x.clone(), rest.ps.y.clone());
        rest.shift(1e-3);
        assert!(
            rest.ps.x == x && rest.ps.y == y,
            "water at rest was shifted"
        );
        let on = |threads: usize| {
            let mut g = f.clone();
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| g.shift(1e-3));
            (g.ps.x, g.ps.y)
        };
        let (one, two) = (on(1), on(2));
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert!(bits(&one.0) == bits(&two.0) && bits(&one.1) == bits(&two.1));
        assert!(one.0 != f.ps.x, "nothing was shifted");
    }
}
