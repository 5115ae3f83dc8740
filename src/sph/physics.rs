//! Pair interactions: continuity (with δ-SPH), momentum (pressure, artificial and laminar viscosity, wall
//! repulsion). Gather form: each particle sums over its own neighbour row, in row order, so results do not
//! depend on the thread count.

use super::kernel::Kernel;
use super::methods::{BoundaryMethod, DensityDiffusion};
use super::nnps::NeighbourList;
use super::params::Params;
use super::particles::Particles;
use rayon::prelude::*;

/// Time derivatives: acceleration (m/s²) and density rate (kg/m³/s), one slot per particle.
#[derive(Clone, Debug, Default)]
pub struct Rates {
    pub ax: Vec<f64>,
    pub ay: Vec<f64>,
    pub drho: Vec<f64>,
}

impl Rates {
    pub fn resize(&mut self, n: usize) {
        self.ax.resize(n, 0.0);
        self.ay.resize(n, 0.0);
        self.drho.resize(n, 0.0);
    }
}

/// Extremes gathered with the rates, for the time step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RateStats {
    /// Largest |a|² of a fluid particle (m²/s⁴) and that particle's index.
    pub max_accel_sq: (f64, usize),
    /// Largest |h v_ab·r_ab / (r² + η²)| over fluid pairs (m/s) and the fluid particle's index.
    pub max_visc: (f64, usize),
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

/// Constants of the pair loop, resolved once from [`Params`].
#[derive(Clone, Copy, Debug)]
pub struct PairModel {
    kernel: Kernel,
    support_sq: f64,
    h: f64,
    mass: f64,
    c0: f64,
    alpha: f64,
    nu4: f64,
    eta_sq: f64,
    gravity: [f64; 2],
    /// `2 δ h c0`, or 0 without diffusion.
    diffusion: f64,
    /// Subtract the hydrostatic density difference (Fourtakas et al. 2019).
    hydrostatic_diffusion: bool,
    /// `ρ0 / c0²`.
    rho0_over_c0_sq: f64,
    /// Boundary particles with index below this repel fluid (the seed's wall line); 0 for DBC.
    n_repulsive: usize,
    repulsion: f64,
    r0: f64,
}

/// One pair's contribution to particle a.
#[derive(Clone, Copy, Debug, Default)]
pub struct PairTerms {
    pub drho: f64,
    pub ax: f64,
    pub ay: f64,
    pub visc: f64,
}

impl PairModel {
    pub fn new(params: &Params, n_repulsive: usize) -> Self {
        let h = params.h_m;
        let (diffusion, hydro) = match params.density_diffusion {
            DensityDiffusion::None => (0.0, false),
            DensityDiffusion::MolteniColagrossi2009 { delta } => {
                (2.0 * delta * h * params.c0_m_s, false)
            }
            DensityDiffusion::Fourtakas2019 { delta } => (2.0 * delta * h * params.c0_m_s, true),
        };
        let n_repulsive = match params.boundary {
            BoundaryMethod::MirrorParticles { .. } => n_repulsive,
            BoundaryMethod::DynamicBoundary { .. } => 0,
        };
        PairModel {
            kernel: Kernel::new(params.kernel, h),
            support_sq: 4.0 * h * h,
            h,
            mass: params.particle_mass(),
            c0: params.c0_m_s,
            alpha: params.artificial_viscosity_alpha,
            nu4: 4.0 * params.kinematic_viscosity_m2_s,
            eta_sq: 0.01 * h * h,
            gravity: params.gravity_m_s2,
            diffusion,
            hydrostatic_diffusion: hydro,
            rho0_over_c0_sq: params.rho0_kg_m3 / (params.c0_m_s * params.c0_m_s),
            n_repulsive,
            repulsion: params.repulsion_m2_s2,
            r0: params.dx_m,
        }
    }

    pub fn kernel(&self) -> &Kernel {
        &self.kernel
    }

    /// Everything fluid particle `a` receives from neighbour `b` (fluid or boundary), gravity excluded.
    #[inline(always)]
    pub fn fluid_pair(&self, ps: &Particles, a: usize, b: usize, pa_over_rho2: f64) -> PairTerms {
        let dx = ps.x[a] - ps.x[b];
        let dy = ps.y[a] - ps.y[b];
        let r2 = dx * dx + dy * dy;
        if r2 >= self.support_sq || r2 == 0.0 {
            return PairTerms::default();
        }
        let r = r2.sqrt();
        let f = self.kernel.f(r);
        let dvx = ps.vx[a] - ps.vx[b];
        let dvy = ps.vy[a] - ps.vy[b];
        let vdotr = dvx * dx + dvy * dy;
        let (rhoa, rhob) = (ps.rho[a], ps.rho[b]);
        let inv = 1.0 / (r2 + self.eta_sq);

        let mut drho = self.mass * f * vdotr;
        if self.diffusion != 0.0 && b >= ps.n_boundary {
            let mut d = rhoa - rhob;
            if self.hydrostatic_diffusion {
                d -= self.rho0_over_c0_sq * (self.gravity[0] * dx + self.gravity[1] * dy);
            }
            drho += self.diffusion * d * r2 * f * inv * self.mass / rhob;
        }

        let mu = self.h * vdotr * inv;
        let mut pij = pa_over_rho2 + ps.p[b] / (rhob * rhob);
        if vdotr < 0.0 {
            pij -= self.alpha * self.c0 * mu * 2.0 / (rhoa + rhob);
        }
        let mut ax = -self.mass * pij * f * dx;
        let mut ay = -self.mass * pij * f * dy;
        if self.nu4 != 0.0 {
            let lam = self.mass * self.nu4 * r2 * f * inv / (rhoa + rhob);
            ax += lam * dvx;
            ay += lam * dvy;
        }
        if b < self.n_repulsive && r < self.r0 {
            let q2 = self.r0 * self.r0 / r2;
            let q4 = q2 * q2;
            let fr = self.repulsion * (q4 * q4 * q4 - q4) / r2;
            ax += fr * dx;
            ay += fr * dy;
        }
        PairTerms {
            drho,
            ax,
            ay,
            visc: mu.abs(),
        }
    }

    /// Density rate of an evolving boundary particle from one neighbour (fluid only).
    #[inline(always)]
    fn boundary_pair(&self, ps: &Particles, a: usize, b: usize) -> f64 {
        if b < ps.n_boundary {
            return 0.0;
        }
        let dx = ps.x[a] - ps.x[b];
        let dy = ps.y[a] - ps.y[b];
        let r2 = dx * dx + dy * dy;
        if r2 >= self.support_sq || r2 == 0.0 {
            return 0.0;
        }
        let f = self.kernel.f(r2.sqrt());
        self.mass * f * ((ps.vx[a] - ps.vx[b]) * dx + (ps.vy[a] - ps.vy[b]) * dy)
    }

    /// Rates of every fluid and evolving boundary particle. Mirror slots are left at zero.
    pub fn rates(&self, ps: &Particles, nl: &NeighbourList, out: &mut Rates) -> RateStats {
        let nb = ps.n_boundary;
        let ne = ps.n_evolving;
        let (g0, g1) = (self.gravity[0], self.gravity[1]);
        let init = || ((f64::MIN, usize::MAX), (f64::MIN, usize::MAX));
        let (acc, visc) = out.ax[nb..]
            .par_iter_mut()
            .zip(out.ay[nb..].par_iter_mut())
            .zip(out.drho[nb..].par_iter_mut())
            .enumerate()
            .with_min_len(256)
            .fold(init, |(acc, visc), (k, ((ax, ay), drho))| {
                let a = nb + k;
                let pa = ps.p[a] / (ps.rho[a] * ps.rho[a]);
                let mut s = PairTerms::default();
                for &b in nl.row(a) {
                    let t = self.fluid_pair(ps, a, b as usize, pa);
                    s.drho += t.drho;
                    s.ax += t.ax;
                    s.ay += t.ay;
                    s.visc = s.visc.max(t.visc);
                }
                *ax = s.ax + g0;
                *ay = s.ay + g1;
                *drho = s.drho;
                (
                    max_by_value(acc, (*ax * *ax + *ay * *ay, a)),
                    max_by_value(visc, (s.visc, a)),
                )
            })
            .reduce(init, |x, y| {
                (max_by_value(x.0, y.0), max_by_value(x.1, y.1))
            });
        out.drho[..ne]
            .par_iter_mut()
            .enumerate()
            .with_min_len(256)
            .for_each(|(a, d)| {
                *d = nl
                    .row(a)
                    .iter()
                    .map(|&b| self.boundary_pair(ps, a, b as usize))
                    .sum();
            });
        RateStats {
            max_accel_sq: acc,
            max_visc: visc,
        }
    }
}
