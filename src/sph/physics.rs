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

/// One particle's state as the pair loop reads it, packed into one 64-byte cache line so that a neighbour costs
/// one memory access instead of six (struct-of-arrays stays the storage; this is rebuilt each force pass).
#[derive(Clone, Copy, Debug, Default)]
#[repr(C, align(64))]
pub struct PairState {
    pub x: f64,
    pub y: f64,
    pub vx: f64,
    pub vy: f64,
    pub rho: f64,
    /// p / ρ² (m²/s² per kg/m³... i.e. Pa·m⁶/kg²)
    pub p_over_rho2: f64,
    /// 1 / ρ (m³/kg)
    pub inv_rho: f64,
}

/// Pack the particles' state for a force pass (after the pressure update).
pub fn pack(ps: &Particles, out: &mut Vec<PairState>) {
    out.resize(ps.len(), PairState::default());
    out.par_iter_mut()
        .enumerate()
        .with_min_len(4096)
        .for_each(|(i, s)| {
            let rho = ps.rho[i];
            let inv_rho = 1.0 / rho;
            *s = PairState {
                x: ps.x[i],
                y: ps.y[i],
                vx: ps.vx[i],
                vy: ps.vy[i],
                rho,
                p_over_rho2: ps.p[i] * inv_rho * inv_rho,
                inv_rho,
            };
        });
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
    /// Whether evolving boundary particles need a density rate (not when their pressure is extrapolated).
    boundary_continuity: bool,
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
            boundary_continuity: params.boundary.boundary_continuity(),
        }
    }

    pub fn kernel(&self) -> &Kernel {
        &self.kernel
    }

    /// Everything fluid particle `a` receives from neighbour `b` (fluid or boundary), gravity excluded.
    /// `b_index` decides what `b` is: fluid (δ-SPH applies) or one of the seed's repulsive wall particles.
    #[inline(always)]
    pub fn fluid_pair(
        &self,
        a: &PairState,
        b: &PairState,
        b_index: usize,
        n_boundary: usize,
    ) -> PairTerms {
        // Branch-free on purpose (mispredictions cost more than the arithmetic): a pair beyond the support gets
        // F = 0 from the kernel, and a coincident pair has dx = dy = 0, which zeroes every term.
        let dx = a.x - b.x;
        let dy = a.y - b.y;
        let r2 = dx * dx + dy * dy;
        let r = r2.max(1e-300).sqrt();
        let inv_r = 1.0 / r;
        let f = self.kernel.f_branchless(r, inv_r);
        let dvx = a.vx - b.vx;
        let dvy = a.vy - b.vy;
        let vdotr = dvx * dx + dvy * dy;
        let inv = 1.0 / (r2 + self.eta_sq);
        let mf = self.mass * f;

        let mut drho = mf * vdotr;
        let fluid_b = if b_index >= n_boundary { 1.0 } else { 0.0 };
        let mut d = a.rho - b.rho;
        if self.hydrostatic_diffusion {
            d -= self.rho0_over_c0_sq * (self.gravity[0] * dx + self.gravity[1] * dy);
        }
        drho += fluid_b * self.diffusion * d * r2 * inv * mf * b.inv_rho;

        let mu = self.h * vdotr * inv;
        let inv_rho_sum = 1.0 / (a.rho + b.rho);
        // Monaghan's Π acts on approaching pairs only: min(μ, 0).
        let pij =
            a.p_over_rho2 + b.p_over_rho2 - self.alpha * self.c0 * mu.min(0.0) * 2.0 * inv_rho_sum;
        let lam = mf * self.nu4 * r2 * inv * inv_rho_sum;
        let mut ax = -mf * pij * dx + lam * dvx;
        let mut ay = -mf * pij * dy + lam * dvy;
        if b_index < self.n_repulsive && r < self.r0 {
            let q2 = self.r0 * self.r0 * inv_r * inv_r;
            let q4 = q2 * q2;
            let fr = self.repulsion * (q4 * q4 * q4 - q4) * inv_r * inv_r;
            ax += fr * dx;
            ay += fr * dy;
        }
        // Only pairs within the support count towards the viscous time-step limit.
        let visc = if r2 < self.support_sq { mu.abs() } else { 0.0 };
        PairTerms { drho, ax, ay, visc }
    }

    /// Density rate of an evolving boundary particle from one neighbour (fluid only).
    #[inline(always)]
    fn boundary_pair(
        &self,
        a: &PairState,
        b: &PairState,
        b_index: usize,
        n_boundary: usize,
    ) -> f64 {
        if b_index < n_boundary {
            return 0.0;
        }
        let dx = a.x - b.x;
        let dy = a.y - b.y;
        let r2 = dx * dx + dy * dy;
        if r2 >= self.support_sq || r2 == 0.0 {
            return 0.0;
        }
        let f = self.kernel.f(r2.sqrt());
        self.mass * f * ((a.vx - b.vx) * dx + (a.vy - b.vy) * dy)
    }

    /// Rates of every fluid and evolving boundary particle. Mirror slots are left at zero.
    pub fn rates(
        &self,
        ps: &Particles,
        st: &[PairState],
        nl: &NeighbourList,
        out: &mut Rates,
    ) -> RateStats {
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
                let sa = &st[a];
                let mut s = PairTerms::default();
                for &b in nl.row(a) {
                    let b = b as usize;
                    let t = self.fluid_pair(sa, &st[b], b, nb);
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
        let ne = if self.boundary_continuity { ne } else { 0 };
        out.drho[..ne]
            .par_iter_mut()
            .enumerate()
            .with_min_len(256)
            .for_each(|(a, d)| {
                let sa = &st[a];
                *d = nl
                    .row(a)
                    .iter()
                    .map(|&b| self.boundary_pair(sa, &st[b as usize], b as usize, nb))
                    .sum();
            });
        RateStats {
            max_accel_sq: acc,
            max_visc: visc,
        }
    }
}
