//! The pair loop's constants ([`PairModel`]), resolved once from the validated [`Params`].

use crate::sph::kernel::Kernel;
use crate::sph::methods::{BoundaryMethod, DensityDiffusion, PairFormulation};
use crate::sph::params::Params;

/// Constants of the pair loop, resolved once from [`Params`].
#[derive(Clone, Copy, Debug)]
pub struct PairModel {
    pub(super) kernel: Kernel,
    pub(super) support_sq: f64,
    pub(super) h: f64,
    pub(super) mass: f64,
    pub(super) c0: f64,
    pub(super) alpha: f64,
    pub(super) nu4: f64,
    pub(super) eta_sq: f64,
    pub(super) gravity: [f64; 2],
    /// `2 δ h c0`, or 0 without diffusion.
    pub(super) diffusion: f64,
    /// Subtract the hydrostatic density difference (Fourtakas et al. 2019).
    pub(super) hydrostatic_diffusion: bool,
    /// Subtract the renormalised density gradients instead (Antuono et al. 2010).
    pub(super) renormalised_diffusion: bool,
    /// `ρ0 / c0²`.
    pub(super) rho0_over_c0_sq: f64,
    /// Boundary particles with index below this repel fluid (the seed's wall line); 0 for DBC.
    pub(super) n_repulsive: usize,
    pub(super) repulsion: f64,
    pub(super) r0: f64,
    /// Whether evolving boundary particles need a density rate (not when their pressure is extrapolated).
    pub(super) boundary_continuity: bool,
    /// Whether the pair loop has viscosity terms: a scene with α = 0 and ν = 0 gets one without them.
    pub(super) viscous: bool,
    /// The pair terms from a Riemann solver (Zhang, Hu & Adams 2017) instead of Monaghan's.
    pub(super) riemann: bool,
    /// Their limiter coefficient η (0 unless `riemann`).
    pub(super) riemann_eta: f64,
}

impl PairModel {
    /// The constants for `params`; the first `n_repulsive` boundary particles repel fluid under
    /// [`BoundaryMethod::MirrorParticles`] (the seed's wall line), none under DBC.
    pub fn new(params: &Params, n_repulsive: usize) -> Self {
        let h = params.h_m;
        let (diffusion, hydro, renormalised) = match params.density_diffusion {
            DensityDiffusion::None => (0.0, false, false),
            DensityDiffusion::MolteniColagrossi2009 { delta } => {
                (2.0 * delta * h * params.c0_m_s, false, false)
            }
            DensityDiffusion::Fourtakas2019 { delta } => {
                (2.0 * delta * h * params.c0_m_s, true, false)
            }
            DensityDiffusion::Antuono2010 { delta } => {
                (2.0 * delta * h * params.c0_m_s, false, true)
            }
        };
        let n_repulsive = match params.boundary {
            BoundaryMethod::MirrorParticles { .. } => n_repulsive,
            BoundaryMethod::DynamicBoundary { .. } => 0,
        };
        let (riemann, riemann_eta) = match params.formulation {
            PairFormulation::Monaghan1992 => (false, 0.0),
            PairFormulation::ZhangHuAdams2017 { eta } => (true, eta),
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
            renormalised_diffusion: renormalised,
            rho0_over_c0_sq: params.rho0_kg_m3 / (params.c0_m_s * params.c0_m_s),
            n_repulsive,
            repulsion: params.repulsion_m2_s2,
            r0: params.dx_m,
            boundary_continuity: params.boundary.boundary_continuity(),
            viscous: params.artificial_viscosity_alpha != 0.0
                || params.kinematic_viscosity_m2_s != 0.0,
            riemann,
            riemann_eta,
        }
    }

    #[inline]
    pub fn kernel(&self) -> &Kernel {
        &self.kernel
    }

    /// Whether the pairs are Riemann pairs, which read each boundary particle's wall normal from its packed state.
    #[inline]
    pub fn riemann(&self) -> bool {
        self.riemann
    }

    /// Whether the rates need [`PairModel::density_gradients`] first.
    #[inline]
    pub fn needs_density_gradients(&self) -> bool {
        self.renormalised_diffusion && self.diffusion != 0.0
    }
}
