//! Pair interactions: continuity (with δ-SPH), momentum (pressure, artificial and laminar viscosity, wall
//! repulsion). Gather form: each particle sums over its own neighbour row, in row order, so results do not
//! depend on the thread count.
//!
//! This file holds the passes over every particle (the rates, Antuono's density gradients). Below it: `row`, one
//! row's arithmetic (the hot loop); `gather`, which fills that loop's lanes from the packed states; `state`, the
//! packed state and the lanes' layout that both read; `model`, the constants resolved from the parameters.

// `std::arch` intrinsics for the AVX2 transpose; each block says why it is sound.
#[allow(unsafe_code)]
mod gather;
mod model;
mod row;
mod state;
#[cfg(test)]
mod tests;

pub use model::PairModel;
pub use row::{FoldedShiftSums, PairTerms, ShiftSums};
pub use state::{pack, packed, PairState, LANES};

use crate::sph::nnps::NeighbourList;
use crate::sph::particles::Particles;
use rayon::prelude::*;

/// Time derivatives: acceleration (m/s²) and density rate (kg/m³/s), one slot per particle.
#[derive(Clone, Debug, Default)]
pub struct Rates {
    pub ax: Vec<f64>,
    pub ay: Vec<f64>,
    pub drho: Vec<f64>,
    /// Particle shifting's direction of each fluid particle from the same pass, when the shift is folded into
    /// it (the flume's `shift_folded`; else empty): it travels with the rates it was gathered with.
    pub shift: Vec<[f64; 2]>,
}

impl Rates {
    pub fn resize(&mut self, n: usize) {
        self.ax.resize(n, 0.0);
        self.ay.resize(n, 0.0);
        self.drho.resize(n, 0.0);
    }
}

/// Extremes gathered with the rates, for the time step.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RateStats {
    /// Largest |a|² of a fluid particle (m²/s⁴) and that particle's index.
    pub max_accel_sq: (f64, usize),
    /// Largest |h v_ab·r_ab / (r² + η²)| over fluid pairs (m/s) and the fluid particle's index.
    pub max_visc: (f64, usize),
    /// Fluid particles held at rest ahead of the wave front (given no rates).
    pub held: usize,
}

fn max_by_value(a: (f64, usize), b: (f64, usize)) -> (f64, usize) {
    // Deterministic: larger value wins, ties go to the lower index; NaN wins so it is reported.
    if a.0.is_nan() || b.0.is_nan() {
        return if a.0.is_nan() && (!b.0.is_nan() || a.1 <= b.1) {
            a
        } else {
            b
        };
    }
    if a.0 > b.0 || (a.0 == b.0 && a.1 <= b.1) {
        a
    } else {
        b
    }
}

impl PairModel {
    /// The renormalised density gradient ⟨∇ρ⟩_a = L_a Σ_b V_b (ρ_b − ρ_a) ∇_a W_ab of every fluid particle, with
    /// L_a = [Σ_b V_b (r_b − r_a) ⊗ ∇_a W_ab]⁻¹ (Antuono et al. 2010), over fluid neighbours only, as the
    /// diffusion term is. Where L_a is near singular (a particle with too few neighbours, its condition
    /// 4 det/trace² below 1/10) the plain SPH gradient is kept. Boundary slots get zero.
    pub fn density_gradients(
        &self,
        ps: &Particles,
        st: &mut [PairState],
        nl: &NeighbourList,
        scratch: &mut Vec<[f32; 2]>,
    ) {
        let nb = ps.n_boundary;
        let n = ps.len();
        scratch.resize(n, [0.0; 2]);
        {
            let st: &[PairState] = st;
            scratch[nb..]
                .par_iter_mut()
                .enumerate()
                .with_min_len(256)
                .for_each(|(k, g)| {
                    let a = nb + k;
                    let [mxx, mxy, myy, gx, gy] = self.gradient_row(&st[a], nl.row(a), st, nb);
                    let [gx, gy] = renormalised([mxx, mxy, myy], [gx, gy]);
                    *g = [gx as f32, gy as f32];
                });
        }
        st[nb..n]
            .par_iter_mut()
            .zip(&scratch[nb..])
            .with_min_len(4096)
            .for_each(|(s, g)| s.grad_rho = *g);
    }

    /// Rates of every fluid and evolving boundary particle with `x ≤ x_held` (f64::INFINITY: all); those beyond
    /// get zero rates, gravity included, so that they stay exactly as they are. Mirror slots are left at zero.
    /// `st` carries the density gradients when [`PairModel::needs_density_gradients`]. With `shift`, particle
    /// shifting's sums of every fluid particle go there too, one slot per particle (the shift folded into this
    /// pass); boundary slots are left as they are.
    pub fn rates(
        &self,
        ps: &Particles,
        st: &[PairState],
        nl: &NeighbourList,
        x_held: f64,
        out: &mut Rates,
        shift: Option<&mut Vec<FoldedShiftSums>>,
    ) -> RateStats {
        match shift {
            // `()` slots take nothing (a Vec of a zero-sized type allocates none).
            None => self.rates_into(ps, st, nl, x_held, out, &mut vec![(); ps.len()]),
            Some(sums) => {
                sums.resize(ps.len(), FoldedShiftSums::default());
                self.rates_into(ps, st, nl, x_held, out, sums)
            }
        }
    }

    fn rates_into<T: ShiftSlot>(
        &self,
        ps: &Particles,
        st: &[PairState],
        nl: &NeighbourList,
        x_held: f64,
        out: &mut Rates,
        shift: &mut [T],
    ) -> RateStats {
        let nb = ps.n_boundary;
        let ne = ps.n_evolving;
        let (g0, g1) = (self.gravity[0], self.gravity[1]);
        let init = || ((f64::MIN, usize::MAX), (f64::MIN, usize::MAX), 0usize);
        let (acc, visc, held) = out.ax[nb..]
            .par_iter_mut()
            .zip(out.ay[nb..].par_iter_mut())
            .zip(out.drho[nb..].par_iter_mut())
            .zip(shift[nb..].par_iter_mut())
            .enumerate()
            .with_min_len(256)
            .fold(init, |(acc, visc, held), (k, (((ax, ay), drho), slot))| {
                let a = nb + k;
                let sa = &st[a];
                if sa.x > x_held {
                    (*ax, *ay, *drho) = (0.0, 0.0, 0.0);
                    if T::SUMS {
                        // Held particles are not shifted, but their neighbours read where they are.
                        let s = self.shift_row(sa, nl.row(a), st, nb, false);
                        slot.put(FoldedShiftSums {
                            m_all: s.m_all,
                            grad_c: s.grad_c,
                        });
                    }
                    return (acc, visc, held + 1);
                }
                let s = if T::SUMS {
                    let (s, sums) = self.fluid_row_and_shift(sa, nl.row(a), st, nb);
                    slot.put(sums);
                    s
                } else {
                    self.fluid_row(sa, nl.row(a), st, nb)
                };
                *ax = s.ax + g0;
                *ay = s.ay + g1;
                *drho = s.drho;
                (
                    max_by_value(acc, (*ax * *ax + *ay * *ay, a)),
                    max_by_value(visc, (s.visc, a)),
                    held,
                )
            })
            .reduce(init, |x, y| {
                (max_by_value(x.0, y.0), max_by_value(x.1, y.1), x.2 + y.2)
            });
        let ne = if self.boundary_continuity { ne } else { 0 };
        out.drho[..ne]
            .par_iter_mut()
            .enumerate()
            .with_min_len(256)
            .for_each(|(a, d)| {
                // The wall particle's own velocity, not the one it shows the fluid (a beach's wall shear).
                let sa = &PairState {
                    vx: ps.vx[a],
                    vy: ps.vy[a],
                    ..st[a]
                };
                if sa.x > x_held {
                    *d = 0.0;
                    return;
                }
                *d = nl
                    .row(a)
                    .iter()
                    .map(|&b| self.boundary_pair(sa, &st[b as usize], b as usize, nb))
                    .sum();
            });
        RateStats {
            max_accel_sq: acc,
            max_visc: visc,
            held,
        }
    }
}

/// Where the rates put particle shifting's sums: nowhere (`()`), or one [`FoldedShiftSums`] per particle.
trait ShiftSlot: Send {
    const SUMS: bool;
    fn put(&mut self, sums: FoldedShiftSums);
}

impl ShiftSlot for () {
    const SUMS: bool = false;
    #[inline(always)]
    fn put(&mut self, _: FoldedShiftSums) {}
}

impl ShiftSlot for FoldedShiftSums {
    const SUMS: bool = true;
    #[inline(always)]
    fn put(&mut self, sums: FoldedShiftSums) {
        *self = sums;
    }
}

/// L G with L = M⁻¹ for a symmetric 2 × 2 M = (xx, xy, yy), or G itself where M is near singular (its condition
/// 4 det/trace² below 1/10): the renormalised gradient of Antuono's δ-SPH and of particle shifting.
pub fn renormalised([mxx, mxy, myy]: [f64; 3], [gx, gy]: [f64; 2]) -> [f64; 2] {
    let (det, tr) = (mxx * myy - mxy * mxy, mxx + myy);
    if det > 0.025 * tr * tr {
        [(myy * gx - mxy * gy) / det, (mxx * gy - mxy * gx) / det]
    } else {
        [gx, gy]
    }
}
