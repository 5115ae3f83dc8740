//! The beach's wall-shear model ([`WallShear`]): the velocity its boundary particles carry into the pair terms,
//! set with the pressure before every force pass, and the fluid's continuity given back the wall's own velocity.

use super::boundary::fluid_weights;
use super::Flume;
use crate::sph::methods::WallShear;
use crate::sph::pair::PairState;
use crate::sph::params::WallId;
use rayon::prelude::*;

impl Flume {
    /// Under [`WallShear::NoSlipAdami2012`] or [`WallShear::FreeSlip`], each beach particle's velocity from the
    /// fluid's: v̂_w = Σ_f v_f W_wf / Σ_f W_wf over its fluid neighbours (Adami et al. 2012, eq. 22), of which
    /// the tangential part t (t·v̂_w) is mirrored (no-slip: −t (t·v̂_w), so the tangential velocity interpolates
    /// to 0 at the surface halfway between) or copied (free-slip: the pairs see no tangential jump). The normal
    /// part stays the wall's, 0, so the wall's normal velocity (and the fluid kept out by it) is unchanged. A
    /// mirror particle takes its parent's. The fluid's pair terms read it ([`Flume::pack_wall_shear`]), and
    /// the fluid's continuity is then given back the wall's own velocity ([`Flume::wall_shear_continuity`]); the
    /// wall particles' own density rate keeps the wall's velocity, as Adami et al.'s continuity does (with the
    /// mirrored one there, the wall line at the shoreline, whose fluid is on one side, compressed past 1.2 ρ0
    /// in a small run-up test). Nothing under [`WallShear::AtRest`].
    pub(super) fn beach_wall_velocity(&mut self) {
        let Some(beach) = self.geometry.tank.beach else {
            return;
        };
        let sign = match beach.wall_shear {
            WallShear::AtRest => return,
            WallShear::NoSlipAdami2012 => -1.0,
            WallShear::FreeSlip => 1.0,
        };
        let c = 1.0 / (1.0 + beach.tan_beta * beach.tan_beta).sqrt();
        let t = [c, beach.tan_beta * c];
        let ps = &self.ps;
        let (ne, nb) = (ps.n_evolving, ps.n_boundary);
        let kernel = *self.model.kernel();
        let nl = &self.nl;
        let (x, y, vx, vy, wall) = (&ps.x, &ps.y, &ps.vx, &ps.vy, &ps.boundary_wall);
        let mut wall_v = std::mem::take(&mut self.wall_v);
        wall_v.resize(nb, [0.0; 2]);
        wall_v[..ne]
            .par_iter_mut()
            .enumerate()
            .with_min_len(256)
            .for_each(|(w, out)| {
                *out = [0.0; 2];
                if wall[w] != WallId::Beach {
                    return;
                }
                let (mut num, mut den) = ([0.0; 2], 0.0);
                for (f, _, _, wgt) in fluid_weights(nl, nb, x, y, &kernel, w) {
                    num[0] += wgt * vx[f];
                    num[1] += wgt * vy[f];
                    den += wgt;
                }
                if den > 0.0 {
                    let along = sign * (num[0] * t[0] + num[1] * t[1]) / den;
                    *out = [along * t[0], along * t[1]];
                }
            });
        for i in ne..nb {
            wall_v[i] = if wall[i] == WallId::Beach {
                wall_v[ps.mirror_parent[i] as usize]
            } else {
                [0.0; 2]
            };
        }
        self.wall_v = wall_v;
    }

    /// The velocity boundary particle `i` carries into the fluid's pair terms, where the beach's model gives it
    /// one; the particle's own velocity (at rest) stays in the particles, for its own density rate and snapshots.
    pub(super) fn wall_shear_velocity(&self, i: usize) -> Option<[f64; 2]> {
        (i < self.wall_v.len() && self.ps.boundary_wall[i] == WallId::Beach).then(|| self.wall_v[i])
    }

    /// The fluid's density rates with each beach particle's own velocity in place of the one it shows the
    /// pair terms: Adami et al. (2012) give the wall's extrapolated velocity to the viscous terms only, and
    /// the wall's own to continuity. With the shown one there, the kinematic term (v_f − v_w)·∇W does not
    /// cancel at the shoreline, where the beach particles under the water show it a velocity and those ahead
    /// of it none, and it fed the tongue: a no-slip beach ran water higher than a free-slip one at dx = 0.01 m
    /// (docs/runup.md). Each fluid particle adds, over its beach neighbours in row order, the density rate of
    /// the pair at rest less that of the pair as the force pass saw it ([`PairModel::fluid_pair`], so the
    /// correction is the pair formulation's own); per particle, so the result does not depend on threads.
    /// Particles beyond `x_held` keep their zero rates. Nothing under [`WallShear::AtRest`].
    ///
    /// [`PairModel::fluid_pair`]: crate::sph::pair::PairModel::fluid_pair
    pub(super) fn wall_shear_continuity(&mut self, x_held: f64) {
        let Some(beach) = self.geometry.tank.beach else {
            return;
        };
        if beach.wall_shear == WallShear::AtRest || self.wall_v.is_empty() {
            return;
        }
        let (ps, st, nl, model, wall_v) =
            (&self.ps, &self.packed, &self.nl, &self.model, &self.wall_v);
        let nb = ps.n_boundary;
        self.rates.drho[nb..]
            .par_iter_mut()
            .enumerate()
            .with_min_len(256)
            .for_each(|(k, drho)| {
                let f = nb + k;
                let a = &st[f];
                if a.x > x_held {
                    return;
                }
                for &w in nl.row(f) {
                    let w = w as usize;
                    if w >= nb || ps.boundary_wall[w] != WallId::Beach || wall_v[w] == [0.0; 2] {
                        continue;
                    }
                    let at_rest = PairState {
                        vx: ps.vx[w],
                        vy: ps.vy[w],
                        ..st[w]
                    };
                    *drho += model.fluid_pair(a, &at_rest, w, nb).drho
                        - model.fluid_pair(a, &st[w], w, nb).drho;
                }
            });
    }

    /// Put the beach particles' [`Flume::wall_shear_velocity`] into the packed state the fluid's rows read.
    pub(super) fn pack_wall_shear(&mut self) {
        for i in 0..self.wall_v.len() {
            if self.ps.boundary_wall[i] == WallId::Beach {
                [self.packed[i].vx, self.packed[i].vy] = self.wall_v[i];
            }
        }
    }
}
