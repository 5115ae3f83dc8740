//! Method variants, each named after its method or paper. Shared by the core and the scene layer.

use serde::{Deserialize, Serialize};

/// Density diffusion added to the continuity equation (δ-SPH), applied between fluid particles only.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "method", rename_all = "snake_case", deny_unknown_fields)]
pub enum DensityDiffusion {
    /// No diffusion: the seed paper's plain continuity equation.
    None,
    /// Molteni & Colagrossi (2009), `δ h c0 ∇²ρ`. Damps density noise; near a free surface under gravity it
    /// slowly diffuses the hydrostatic gradient.
    MolteniColagrossi2009 {
        /// Diffusion coefficient δ (dimensionless). Default 0.1.
        #[serde(default = "default_delta")]
        delta: f64,
    },
    /// Fourtakas et al. (2019): Molteni & Colagrossi applied to the dynamic density only (the hydrostatic part,
    /// `ρ0 g·r_ab / c0²` to first order, is subtracted), so a still column stays still.
    Fourtakas2019 {
        /// Diffusion coefficient δ (dimensionless). Default 0.1.
        #[serde(default = "default_delta")]
        delta: f64,
    },
    /// Antuono et al. (2010), the δ-SPH of Marrone et al. (2011): Molteni & Colagrossi less the renormalised
    /// density gradient, `ψ_ab = 2(ρ_b − ρ_a) r_ba/r² − (⟨∇ρ⟩_a + ⟨∇ρ⟩_b)`, so that the term vanishes on any
    /// linear density field (hydrostatics included) and, with the renormalisation `L_a`, also where the kernel
    /// is truncated at the free surface. One more pass over the neighbours per force evaluation: 1.8× the cost
    /// per step. Measured against Fourtakas (δ = 0.1, BENCHMARKS.md): the regular wave's worst height −7.4 %
    /// against −8.9 %, the solitary crest 4.20 % lost over 2 m against 3.75 % (c0 = 10.8 m/s).
    Antuono2010 {
        /// Diffusion coefficient δ (dimensionless). Default 0.1.
        #[serde(default = "default_delta")]
        delta: f64,
    },
}

fn default_delta() -> f64 {
    0.1
}

impl Default for DensityDiffusion {
    fn default() -> Self {
        DensityDiffusion::Fourtakas2019 { delta: 0.1 }
    }
}

/// How a pair of particles exchanges momentum and mass: the pressure term of the momentum equation and the
/// continuity equation (the dissipation that comes with them).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema, Default)]
#[serde(tag = "method", rename_all = "snake_case", deny_unknown_fields)]
pub enum PairFormulation {
    /// Standard WCSPH (Monaghan 1992, Annu. Rev. Astron. Astrophys. 30:543; 1994, J. Comput. Phys. 110:399):
    /// `dv_a/dt = −Σ_b m_b (p_a/ρ_a² + p_b/ρ_b²) ∇_a W_ab`, `dρ_a/dt = Σ_b m_b v_ab·∇_a W_ab`; its dissipation is
    /// the artificial viscosity and the density diffusion.
    #[default]
    Monaghan1992,
    /// Riemann-solver WCSPH with a low-dissipation limiter (Zhang, Hu & Adams 2017, J. Comput. Phys.
    /// 335:605–620): each pair is a one-dimensional Riemann problem along its line, left state a, right state b
    /// (`U = v·e_ab`, e_ab from a to b), solved by the linearised (acoustic) solver with ρ̄ = (ρ_a + ρ_b)/2 and
    /// c̄ = c0: `P* = (p_a + p_b)/2 + ½ β ρ̄ (U_a − U_b)`, β = min(η max(U_a − U_b, 0), c̄), and
    /// `U* = (U_a + U_b)/2 + (p_a − p_b)/(2 ρ̄ c̄)`. Then `dv_a/dt = −2 Σ_b m_b P*/(ρ_a ρ_b) ∇_a W_ab` and
    /// `dρ_a/dt = 2 ρ_a Σ_b (m_b/ρ_b) (v_a − v*)·∇_a W_ab`, v* having U* along the line. The limiter leaves
    /// expanding pairs undissipated and caps the dissipation of compressing ones at the acoustic impedance, so the
    /// impact of a front on a wall is damped in proportion to the approach speed, not to c0. A wall particle is
    /// the right state with the wall's mirrored velocity (2 u_w − v_a) and its own pressure and density (Adami
    /// et al.'s extrapolation under `wall_pressure = "adami2012"`); as in the authors' code (SPHinXsys), its
    /// velocity jump and dissipation are along the wall's normal, so water sliding along a wall is not braked.
    /// Cost: about that of the standard pairs (the steps are set by c0 either way). The artificial viscosity and
    /// the density diffusion, when the scene keeps them, still add: the Buchner scene turns δ-SPH off with it.
    ZhangHuAdams2017 {
        /// Limiter coefficient η (dimensionless, ≥ 0; 0: no dissipation). Default 3, the paper's.
        #[serde(default = "default_riemann_eta")]
        eta: f64,
    },
}

fn default_riemann_eta() -> f64 {
    3.0
}

/// Free-surface treatment.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "method", rename_all = "snake_case", deny_unknown_fields)]
pub enum FreeSurfaceRule {
    /// No special treatment.
    Off,
    /// The seed's rule after Koshizuka et al. (1996): a fluid particle with `ρ < β ρ0` is a free-surface particle
    /// and gets `ρ = ρ0` (zero pressure).
    Koshizuka1996 {
        /// Threshold β (dimensionless, 0 < β < 1). The seed uses 0.8–0.98. Default 0.98.
        #[serde(default = "default_beta")]
        beta: f64,
    },
}

fn default_beta() -> f64 {
    0.98
}

impl Default for FreeSurfaceRule {
    fn default() -> Self {
        FreeSurfaceRule::Koshizuka1996 { beta: 0.98 }
    }
}

/// Solid-wall treatment. Either way the boundary is `layers` lines of particles on the lattice outside the
/// fluid, the first at dx/2 behind the wall surface (so the fluid fills the scene's geometry exactly).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "method", rename_all = "snake_case", deny_unknown_fields)]
pub enum BoundaryMethod {
    /// The seed's walls (Zheng et al. 2012, after Liu et al.): the first line are wall particles whose density
    /// follows the continuity equation and which push fluid away with Monaghan's (1994) Lennard-Jones repulsion;
    /// the lines behind are mirror particles carrying the pressure of their nearest wall particle (Neumann).
    MirrorParticles {
        /// Lines of boundary particles, wall line included (≥ 2; enough to cover the 2h support). Default 3.
        #[serde(default = "default_layers")]
        layers: u32,
        /// Repulsion strength D (m²/s²) in `D[(r0/r)^12 − (r0/r)^4] r/r²`, r0 = dx. Default: the largest
        /// expected speed squared, c0²/100. 0 turns it off (only the mirror pressure keeps fluid out).
        #[serde(default)]
        repulsion_m2_s2: Option<f64>,
        /// How the wall particles get their pressure (the seed does not say). Default continuity.
        #[serde(default)]
        wall_pressure: WallPressure,
    },
    /// Dynamic boundary particles (Crespo et al. 2007, as in DualSPHysics): every line follows the continuity
    /// equation and the equation of state; no extra force.
    DynamicBoundary {
        /// Lines of boundary particles (≥ 2). Default 3.
        #[serde(default = "default_layers")]
        layers: u32,
    },
}

/// How the seed's wall particles get their pressure; the seed only says that mirrors carry it.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema, Default,
)]
#[serde(rename_all = "snake_case")]
pub enum WallPressure {
    /// From their own continuity equation and the equation of state, as fluid; density floored at ρ0.
    /// Mirrors copy the wall particle's pressure. Such walls are stiff where water moves along them: at dx =
    /// 0.02 m the first sloshing mode of `sloshing_mode1.toml` runs 4.9 % fast, as if the tank were 1.9 h
    /// narrower, and the regular wave 0.8 % fast (measured 2026-12-18).
    #[default]
    Continuity,
    /// Extrapolated from the neighbouring fluid with the hydrostatic and inertial term (Adami, Hu & Adams 2012,
    /// eq. 27: `g − a_w`, a_w the paddle's acceleration on its particles, 0 on fixed walls), floored at 0;
    /// mirrors carry it on the same way, `p_w + ρ0 (g − a_w)·(r_m − r_w)`. The regular-wave and sloshing scenes'
    /// choice; not the wall run-up's, where the thin sheet of water climbs the wall too high with it (R/d +5.2 %
    /// and +9.5 % of Su & Mirie at H/d = 0.4 and 0.5, against +4.7 % and +2.2 % with continuity walls).
    Adami2012,
}

/// What a wall does to water sliding along it: the velocity its boundary particles carry into the pair terms
/// (Monaghan's artificial viscosity α and the laminar viscosity ν; continuity keeps the wall's own). Set for the
/// beach.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema, Default,
)]
#[serde(rename_all = "snake_case")]
pub enum WallShear {
    /// The wall's particles carry the wall's own velocity (at rest), as every wall here does and as
    /// DualSPHysics's boundary particles do (Crespo et al. 2007): the viscous terms see the fluid's whole velocity
    /// against the particles within 2h, so the wall brakes water sliding along it by α h c0 (approaching pairs
    /// only) and ν, a partial slip set by the viscosity, not by a stated law. The scenes' choice until
    /// 2026-12-24, kept as the default.
    #[default]
    AtRest,
    /// No-slip after Adami, Hu & Adams (2012, J. Comput. Phys. 231:7057, eq. 22–23): each wall particle carries
    /// `2 u_w − v̂_w`, v̂_w the Shepard-interpolated fluid velocity at it, so the velocity interpolates to the
    /// wall's at the surface. Here only the tangential part is mirrored (the normal part stays the wall's, 0),
    /// and only the viscous terms see it: the fluid's continuity and the wall particles' own density rate keep
    /// the wall's velocity, as in Adami et al. On the breaking beach at dx = 0.01 m it runs water up less than
    /// free slip (R/d 0.530 against 0.565) but more than at rest (0.476; docs/runup.md), which is not explained.
    NoSlipAdami2012,
    /// Free slip: each wall particle carries the interpolated fluid's tangential velocity (normal part 0), so the
    /// pairs see no tangential jump and the wall does not brake water sliding along it (as Adami et al. 2012 get
    /// by leaving the wall out of the viscous term).
    FreeSlip,
}

fn default_layers() -> u32 {
    3
}

impl Default for BoundaryMethod {
    fn default() -> Self {
        BoundaryMethod::MirrorParticles {
            layers: 3,
            repulsion_m2_s2: None,
            wall_pressure: WallPressure::Continuity,
        }
    }
}

impl BoundaryMethod {
    pub fn layers(&self) -> u32 {
        match *self {
            BoundaryMethod::MirrorParticles { layers, .. }
            | BoundaryMethod::DynamicBoundary { layers } => layers,
        }
    }
    /// Whether boundary particles integrate their own density (else it follows from the fluid each stage).
    pub fn boundary_continuity(&self) -> bool {
        !matches!(
            self,
            BoundaryMethod::MirrorParticles {
                wall_pressure: WallPressure::Adami2012,
                ..
            }
        )
    }
}

/// Time-step control.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "method", rename_all = "snake_case", deny_unknown_fields)]
pub enum TimeStepControl {
    /// Variable step (Monaghan & Kos 1999, as in DualSPHysics): `CFL · min(√(h/|a|), h/(c0 + max|h v·r/r²|))`,
    /// and no more than `0.125 h²/ν` when ν > 0.
    Adaptive {
        /// Courant number (dimensionless). Default 0.2.
        #[serde(default = "default_cfl")]
        cfl: f64,
    },
    /// The seed's constant step. `advance_to` still shortens the last step to land on the requested time.
    Fixed {
        /// Time step (s).
        dt_s: f64,
    },
}

fn default_cfl() -> f64 {
    0.2
}

impl Default for TimeStepControl {
    fn default() -> Self {
        TimeStepControl::Adaptive { cfl: 0.2 }
    }
}

/// Time integrator.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema, Default,
)]
#[serde(rename_all = "snake_case")]
pub enum Integrator {
    /// Symplectic position-Verlet predictor–corrector (Leimkuhler et al. 1996; Monaghan 2005), with the
    /// density update of DualSPHysics. Two force evaluations per step.
    #[default]
    Symplectic,
    /// Kick–drift–kick leapfrog with a predicted velocity (Price et al. 2018, Phantom, PASA 35 e031, §2.3): second order, one
    /// force evaluation per step, so about half the symplectic scheme's cost at the same step. The rates at
    /// the end of a step, evaluated at the new positions with the predicted velocity and density, start the
    /// next; they are part of the flume's state (snapshots carry them).
    Leapfrog,
}

/// Where the flume integrates. Still water ahead of the waves needs no work: the flow there is at rest until
/// the first wave arrives (the paddle's evanescent near field decays within about one depth of it), and only
/// the weak compressibility of WCSPH lets a disturbance run ahead at c0, which is numerical, not water.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema, Default)]
#[serde(tag = "method", rename_all = "snake_case", deny_unknown_fields)]
pub enum Activity {
    /// Every particle gets its rates every step.
    #[default]
    Everywhere,
    /// Particles (fluid and wall) further from the paddle face at rest than `margin_m + celerity_m_s · t` get no
    /// rates and keep their initial state exactly: they are still neighbours, so the water behind them is
    /// bounded as before. Once the front passes, the run is the full one. The front must outrun every wave:
    /// the fastest long wave is √(g (d + H)) (Boussinesq), and √(2 g d) bounds it for any H < d.
    HeldAheadOfWaveFront {
        /// Front speed (m/s). Default √(2 g d), d the still water depth.
        #[serde(default)]
        celerity_m_s: Option<f64>,
        /// Head start of the front at t = 0, from the paddle face at rest (m). Default d + 4h (the near field
        /// of the paddle and the kernel support).
        #[serde(default)]
        margin_m: Option<f64>,
    },
}

/// [`Activity::HeldAheadOfWaveFront`] resolved: particles with `x > x0_m + celerity_m_s · t` are held.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HeldAhead {
    pub x0_m: f64,
    pub celerity_m_s: f64,
}

/// Particle shifting: after the positions are updated, fluid particles step a little down the gradient of the
/// particle concentration, so that the lattice stays even where the flow shears it. Particles at rest are not
/// moved, so still water and the water held ahead of the wave front stay exactly as they are.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema, Default)]
#[serde(tag = "method", rename_all = "snake_case", deny_unknown_fields)]
pub enum ParticleShifting {
    /// No shifting.
    #[default]
    Off,
    /// Fickian shifting (Lind et al. 2012, J. Comput. Phys. 231:1499) with the diffusion coefficient of Skillen
    /// et al. (2013, CMAME 265:163): `δr_a = −A h |v_a| dt ∇C_a`, `∇C_a = Σ_b V_b ∇_a W_ab` over every neighbour
    /// (wall particles fill space). At the free surface the shift would pull the surface open, so it is kept
    /// tangent there, after Sun et al. (2017, CMAME 315:25): a particle whose renormalisation matrix
    /// `Σ_b V_b (r_b − r_a) ⊗ ∇_a W_ab` has its smaller eigenvalue λ below 0.75 (Marrone et al. 2010) is a
    /// surface particle, shifted only along the surface (normal: its renormalised `−∇C`); a particle within 2h
    /// of one is shifted along that surface particle's surface; below λ = 0.2 (spray) none. At most 0.05 dx a
    /// step. Under the leapfrog (`integrator = "leapfrog"`) without the Taylor correction, ∇C and the matrix
    /// come from the force pass at the step's start and the shift is applied after the drift, as DualSPHysics
    /// does (Domínguez et al. 2022): one gather over the rows a step less; the symplectic scheme gathers them
    /// after its corrector.
    Lind2012 {
        /// A in `A h |v| dt` (dimensionless; Skillen et al. use 1–6). Default 2. The regular-wave scene sets 4
        /// (measured: BENCHMARKS.md).
        #[serde(default = "default_shift_coefficient")]
        coefficient: f64,
        /// Carry velocity and density to the new position by a first-order Taylor expansion (Lind et al.
        /// 2012), from their gradients over fluid neighbours, renormalised. Default false: positions only
        /// (measured on the regular wave it changes little and costs more).
        #[serde(default)]
        taylor_correction: bool,
    },
}

fn default_shift_coefficient() -> f64 {
    2.0
}

impl ParticleShifting {
    /// Largest shift of one step, as a multiple of dx: the neighbour list's margin counts it.
    pub const MAX_SHIFT_OVER_DX: f64 = 0.05;
}
