//! The core's validated inputs. The scene layer builds these once; the core trusts them.

use super::kernel::KernelKind;
use super::methods::*;
// Defined with the damping it applies in `sponge.rs`; named here too, beside the geometry that holds it.
pub use super::sponge::Sponge;

/// Numerical and physical parameters, SI units, already validated and with every default resolved. The equation
/// of state that `rho0_kg_m3`, `c0_m_s` and `gamma` define is in [`super::eos`].
#[derive(Clone, Debug, PartialEq)]
pub struct Params {
    /// Initial particle spacing dx (m).
    pub dx_m: f64,
    /// Smoothing length h (m); the kernel support is 2h.
    pub h_m: f64,
    pub kernel: KernelKind,
    /// Reference density ρ0 (kg/m³).
    pub rho0_kg_m3: f64,
    /// Numerical speed of sound c0 (m/s).
    pub c0_m_s: f64,
    /// Tait exponent γ.
    pub gamma: f64,
    /// Body force per unit mass (m/s²).
    pub gravity_m_s2: [f64; 2],
    /// Monaghan (1992) artificial viscosity α (dimensionless, 0 = off).
    pub artificial_viscosity_alpha: f64,
    /// Laminar kinematic viscosity ν (m²/s), Lo & Shao (2002) form.
    pub kinematic_viscosity_m2_s: f64,
    /// The pair terms of momentum and continuity.
    pub formulation: PairFormulation,
    pub density_diffusion: DensityDiffusion,
    pub free_surface: FreeSurfaceRule,
    pub boundary: BoundaryMethod,
    /// Repulsion strength D (m²/s²) for [`BoundaryMethod::MirrorParticles`], resolved.
    pub repulsion_m2_s2: f64,
    pub integrator: Integrator,
    pub shifting: ParticleShifting,
    pub time_step: TimeStepControl,
    /// A step below this ends the run with [`super::FailureKind::TimeStepCollapse`] (s).
    pub dt_min_s: f64,
    /// Allowed density range as multiples of ρ0, `[low, high]`.
    pub density_bounds: [f64; 2],
    /// Verlet skin added to the 2h search radius, as a multiple of h.
    pub search_skin_over_h: f64,
    /// Still water ahead of the waves left untouched ([`Activity::HeldAheadOfWaveFront`]), or `None`.
    pub held_ahead: Option<HeldAhead>,
}

impl Params {
    /// Mass of every particle, ρ0 dx² (kg per metre of width).
    pub fn particle_mass(&self) -> f64 {
        self.rho0_kg_m3 * self.dx_m * self.dx_m
    }
}

/// A rectangular tank: back (left) wall at x = 0, bed at y = 0, right wall at x = `length_m`; open top.
#[derive(Clone, Debug, PartialEq)]
pub struct Tank {
    /// Inner length (m).
    pub length_m: f64,
    /// Wall height (m); also the top of the domain.
    pub height_m: f64,
    /// Whether the right (far) wall exists.
    pub right_wall: bool,
    /// A piston wavemaker, if any.
    pub paddle: Option<PaddleGeom>,
    /// A plane beach, if any.
    pub beach: Option<Beach>,
}

/// A plane beach rising from the bed at `x_toe_m` to the tank's far end, at slope tan β = `tan_beta`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Beach {
    pub x_toe_m: f64,
    pub tan_beta: f64,
    /// What the beach does to water sliding along it.
    pub wall_shear: WallShear,
}

impl Beach {
    /// Signed distance (m) of a point above the beach's plane (positive on the water side).
    pub fn height_above(&self, x: f64, y: f64) -> f64 {
        let cos = 1.0 / (1.0 + self.tan_beta * self.tan_beta).sqrt();
        (y - (x - self.x_toe_m) * self.tan_beta) * cos
    }
}

/// A vertical piston of paddle particles whose face rests at `x_rest_m`; fluid lies to its right.
#[derive(Clone, Debug, PartialEq)]
pub struct PaddleGeom {
    /// Face position at rest (m).
    pub x_rest_m: f64,
    /// Height of the paddle above the bed (m).
    pub height_m: f64,
    /// Hinged at the bed (a flap) rather than a piston: a particle at height y moves by X·y/d.
    pub flap: bool,
}

/// A rectangle of fluid at rest, lower-left corner `(x_m, y_m)`, initialised hydrostatically.
#[derive(Clone, Debug, PartialEq)]
pub struct FluidBlock {
    pub x_m: f64,
    pub y_m: f64,
    pub width_m: f64,
    pub height_m: f64,
}

/// What the flume contains.
#[derive(Clone, Debug, PartialEq)]
pub struct Geometry {
    pub tank: Tank,
    pub fluid: Vec<FluidBlock>,
    /// A wave-absorbing zone, if any.
    pub sponge: Option<Sponge>,
}

impl Geometry {
    /// Still water level (m above the bed): the highest fluid top.
    pub fn still_level_m(&self) -> f64 {
        self.fluid
            .iter()
            .map(|b| b.y_m + b.height_m)
            .fold(0.0, f64::max)
    }
}

/// The named walls of a tank.
#[derive(
    Clone,
    Copy,
    Debug,
    PartialEq,
    Eq,
    Hash,
    serde::Serialize,
    serde::Deserialize,
    schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum WallId {
    Left,
    Bed,
    Right,
    /// The wavemaker's particles.
    Paddle,
    /// The plane beach.
    Beach,
}

impl WallId {
    /// Outward unit normal (out of the fluid, into the wall).
    pub fn outward_normal(self) -> [f64; 2] {
        match self {
            WallId::Left => [-1.0, 0.0],
            WallId::Bed => [0.0, -1.0],
            WallId::Right => [1.0, 0.0],
            WallId::Paddle => [-1.0, 0.0],
            // Normal force on the beach is reported along −y (its weight-bearing component).
            WallId::Beach => [0.0, -1.0],
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            WallId::Left => "left",
            WallId::Bed => "bed",
            WallId::Right => "right",
            WallId::Paddle => "paddle",
            WallId::Beach => "beach",
        }
    }
}
