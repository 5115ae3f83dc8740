//! The scene file as written: the serde types a TOML or JSON scene deserialises into, with the doc comments
//! and defaults that `schemas/scene.schema.json` is generated from (see [`schema_json`]). Nothing here checks a
//! value; `validate` does that once, into the core's types.

use crate::sph::{
    Activity, BoundaryMethod, DensityDiffusion, FreeSurfaceRule, Integrator, KernelKind,
    PaddleMotion, PairFormulation, ParticleShifting, TimeStepControl, WallId, WallShear,
};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// A scene file as written.
#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SceneFile {
    /// The JSON Schema this file follows (for editors; ignored). TOML scenes say it in a `#:schema` comment.
    #[serde(default, rename = "$schema")]
    pub schema: Option<String>,
    /// Free text describing the case.
    #[serde(default)]
    pub description: String,
    /// How long to run and how often to record.
    pub run: RunSpec,
    /// Numerical method. Every field has a default.
    #[serde(default)]
    pub sph: SphSpec,
    /// The tank.
    pub tank: TankSpec,
    /// Rectangles of water at rest at t = 0 (at least one).
    pub fluid: Vec<FluidSpec>,
    /// A piston wavemaker. None by default.
    #[serde(default)]
    pub paddle: Option<PaddleSpec>,
    /// A plane beach from `x_toe_m` to the tank's far end. None by default.
    #[serde(default)]
    pub beach: Option<BeachSpec>,
    /// A wave-absorbing sponge layer at the far end. None by default.
    #[serde(default)]
    pub sponge: Option<SpongeSpec>,
    /// What to record. Each probe becomes a column of `series.csv`, headed by its name.
    #[serde(default)]
    pub probes: Vec<ProbeSpec>,
    /// Published curves to draw beside probes (`sphflume run` writes them to `DIR/reference/`, `sphflume plot`
    /// draws them). None by default.
    #[serde(default)]
    pub references: Vec<ReferenceSpec>,
}

/// A laboratory curve or theory from `data/reference/` (built into sphflume), scaled to the scene and drawn
/// beside one probe.
#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ReferenceSpec {
    /// The probe's `name`.
    pub probe: String,
    /// The file under `data/reference/`: `wall_pressure/buchner2002_P1.csv` or `_P2.csv` (a `pressure` probe;
    /// scaled by the first fluid block's height H), `dam_break/martin_moyce_1952_n1_front.csv` or `_n2_front.csv`
    /// (a `surge_front` probe; scaled by the first block's width, on the simulated clock after the laboratory
    /// gate's delay).
    pub file: String,
}

/// Run length and output.
#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RunSpec {
    /// Simulated time to reach (s).
    pub end_time_s: f64,
    /// Interval between recorded rows (s). Default: end_time_s / 200.
    #[serde(default)]
    pub output_interval_s: Option<f64>,
}

/// Numerical method and fluid properties.
#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct SphSpec {
    /// Initial particle spacing dx (m). Default 0.005 (the seed's dam break).
    pub dx_m: f64,
    /// Smoothing length as a multiple of dx; the kernel support is 2h. Default 1.3. (The seed's "1.2×2 times
    /// the spacing" is read as h = 1.2 dx with support 2h; its scene sets 1.2.)
    pub h_over_dx: f64,
    /// Smoothing kernel. Default cubic_spline.
    pub kernel: KernelKind,
    /// Reference density ρ0 (kg/m³). Default 1000.
    pub rho0_kg_m3: f64,
    /// Largest speed expected in the flow (m/s). Default √(2 g H), H the highest fluid top above the bed.
    pub expected_speed_m_s: Option<f64>,
    /// Numerical speed of sound c0 (m/s). Default 10 × expected_speed_m_s (density varies < 1 %).
    pub c0_m_s: Option<f64>,
    /// Tait exponent γ (dimensionless). Default 7.
    pub gamma: f64,
    /// Gravity (m/s²). Default [0, -9.81].
    pub gravity_m_s2: [f64; 2],
    /// Monaghan (1992) artificial viscosity α (dimensionless, 0 = off). Default 0.01.
    pub artificial_viscosity_alpha: f64,
    /// Laminar kinematic viscosity ν (m²/s; the seed writes 1e-6 "kg m⁻¹ s⁻¹", a kinematic viscosity is m²/s).
    /// Default 1e-6 (water).
    pub kinematic_viscosity_m2_s: f64,
    /// The pair terms of momentum and continuity: standard WCSPH or a Riemann solver. Default monaghan1992.
    pub formulation: PairFormulation,
    /// Density diffusion. Default fourtakas2019 with δ = 0.1.
    pub density_diffusion: DensityDiffusion,
    /// Free-surface rule. Default koshizuka1996 with β = 0.98.
    pub free_surface: FreeSurfaceRule,
    /// Wall treatment. Default mirror_particles, 3 lines.
    pub boundary: BoundaryMethod,
    /// Time integrator. Default symplectic.
    pub integrator: Integrator,
    /// Particle shifting. Default off.
    pub particle_shifting: ParticleShifting,
    /// Time step. Default adaptive with CFL 0.2.
    pub time_step: TimeStepControl,
    /// Smallest adaptive step before the run is declared failed (s). Default 1e-4 × h / c0.
    pub dt_min_s: Option<f64>,
    /// Allowed density range as multiples of ρ0. Default [0.8, 1.2].
    pub density_bounds: [f64; 2],
    /// Fraction of the initial fluid particles (dimensionless, 0 ≤ f < 1) that may leave through the open top or
    /// past an open end before the run fails. Each such particle is a splash: removed, counted (`summary.json`,
    /// `status`, the FMU's `lost_particles`) and the run goes on; crossing a wall or the bed is a blow-up.
    /// Default 0.01.
    pub max_lost_fraction: f64,
    /// Verlet-list skin beyond 2h, as a multiple of h (dimensionless). Default 0.3.
    pub search_skin_over_h: f64,
    /// Where the flume integrates: everywhere, or not in the still water ahead of the waves (needs a paddle).
    /// Default everywhere.
    pub activity: Activity,
}

impl Default for SphSpec {
    fn default() -> Self {
        SphSpec {
            dx_m: 0.005,
            h_over_dx: 1.3,
            kernel: KernelKind::default(),
            rho0_kg_m3: 1000.0,
            expected_speed_m_s: None,
            c0_m_s: None,
            gamma: 7.0,
            gravity_m_s2: [0.0, -9.81],
            artificial_viscosity_alpha: 0.01,
            kinematic_viscosity_m2_s: 1e-6,
            formulation: PairFormulation::default(),
            density_diffusion: DensityDiffusion::default(),
            free_surface: FreeSurfaceRule::default(),
            boundary: BoundaryMethod::default(),
            integrator: Integrator::default(),
            particle_shifting: ParticleShifting::default(),
            time_step: TimeStepControl::default(),
            dt_min_s: None,
            density_bounds: [0.8, 1.2],
            max_lost_fraction: crate::sph::DEFAULT_MAX_LOST_FRACTION,
            search_skin_over_h: 0.3,
            activity: Activity::default(),
        }
    }
}

/// A rectangular tank: back wall at x = 0, bed at y = 0, open top.
#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TankSpec {
    /// Inner length (m).
    pub length_m: f64,
    /// Wall height (m). The top is open: fluid that rises above it has splashed out and is removed (see
    /// `sph.max_lost_fraction`).
    pub height_m: f64,
    /// Whether there is a wall at x = length_m. Default true. Without it the end is open: fluid that passes it
    /// is removed as fluid over the top is.
    #[serde(default = "yes")]
    pub right_wall: bool,
}

fn yes() -> bool {
    true
}

/// A piston wavemaker: a vertical line of paddle particles (plus mirror lines behind it) whose face rests at
/// `x_rest_m`, moved as a whole by `motion`. Fluid must lie to its right.
#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PaddleSpec {
    /// Face position at rest (m from the back wall); room behind it for the boundary lines and the backward
    /// stroke is checked.
    pub x_rest_m: f64,
    /// Height above the bed (m). Default: the tank's height.
    #[serde(default)]
    pub height_m: Option<f64>,
    /// How it moves. Default still.
    #[serde(default = "still_motion")]
    pub motion: PaddleMotion,
    /// Piston (the default) or flap hinged at the bed.
    #[serde(default)]
    pub kind: PaddleKindSpec,
    /// Let a motion whose velocity jumps through (only `irregular_cycles` with `blending = "none"`): for
    /// stability studies. Default false.
    #[serde(default)]
    pub allow_discontinuous: bool,
}

/// The wavemaker's kind.
#[derive(Clone, Copy, Debug, Default, PartialEq, Deserialize, Serialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum PaddleKindSpec {
    /// A vertical piston: every particle moves by X.
    #[default]
    Piston,
    /// A flap hinged at the bed: a particle at height y moves by X·y/d, X being the motion at the still level d.
    Flap,
}

fn still_motion() -> PaddleMotion {
    PaddleMotion::Still
}

/// A plane beach rising from the bed at `x_toe_m` to the tank's far end. Give its slope as `one_in` (1:s) or as
/// `angle_deg`, not both. Fluid within dx/2 of the beach or under it is left out.
#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct BeachSpec {
    /// Toe of the beach (m from the back wall).
    pub x_toe_m: f64,
    /// Slope as 1:s (s horizontal for 1 vertical), e.g. 19.85.
    #[serde(default)]
    pub one_in: Option<f64>,
    /// Slope angle (degrees above horizontal).
    #[serde(default)]
    pub angle_deg: Option<f64>,
    /// What the beach does to water sliding along it (see `sphflume::sph::WallShear`): `at_rest` (default), its
    /// particles at rest in every pair term; `no_slip_adami2012`; `free_slip`.
    #[serde(default)]
    pub wall_shear: WallShear,
}

/// A sponge layer: fluid velocities beyond `x_start_m` are damped by `exp(−σ_max ξ² dt)` each step, with
/// `ξ = min(1, (x − x_start_m)/(x_end_m − x_start_m))` (quadratic ramp of the damping rate).
#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SpongeSpec {
    /// Where damping starts (m).
    pub x_start_m: f64,
    /// Where it reaches full strength (m). Default: the tank's length.
    #[serde(default)]
    pub x_end_m: Option<f64>,
    /// σ_max (1/s). Default 10.
    #[serde(default = "default_sponge_strength")]
    pub strength_per_s: f64,
}

fn default_sponge_strength() -> f64 {
    10.0
}

/// A rectangle of water at rest (hydrostatic), by its lower-left corner.
#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct FluidSpec {
    /// Left edge (m). Default 0.
    #[serde(default)]
    pub x_m: f64,
    /// Bottom edge (m). Default 0.
    #[serde(default)]
    pub y_m: f64,
    /// Width (m), rounded to whole particles.
    pub width_m: f64,
    /// Height (m), rounded to whole particles.
    pub height_m: f64,
}

// A new kind is a variant here, its `ProbeKind` (src/sph/probes.rs: what it measures, and one arm in each of the
// matches beside it) and its check in validate/probes.rs; the adapters take everything else from the kind.
/// A probe: `name` heads its column in `series.csv`.
#[derive(Clone, Debug, Deserialize, Serialize, JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ProbeSpec {
    /// Surge front (m) from the back wall: leading fluid on the bed, plus dx/2.
    SurgeFront { name: String },
    /// Height (m) of the fluid at the back wall, plus dx/2.
    ColumnHeight { name: String },
    /// Pressure (Pa) at a point, e.g. on a wall: by default the mean over each sampling interval.
    Pressure {
        name: String,
        /// (m)
        x_m: f64,
        /// (m)
        y_m: f64,
        /// Diameter of the sensor's face (m), along the wall the point is on; the reading is the mean over the
        /// face. Default 0: a point.
        #[serde(default)]
        diameter_m: Option<f64>,
        /// `shepard` (default): the fluid's pressure interpolated to the point; `wall_force`: the normal force on
        /// the wall's particles within the face (at least dx wide) over its width (the probe must be on a wall).
        #[serde(default)]
        estimator: Option<PressureEstimatorKind>,
        /// `mean` (default), `impulse` or `instant`: see [`SamplingKind`].
        #[serde(default)]
        sampling: Option<SamplingKind>,
        /// The sampling interval of `mean` (s). Default: `run.output_interval_s`, so each row of `series.csv` is
        /// the mean over the interval it closes.
        #[serde(default)]
        sample_interval_s: Option<f64>,
    },
    /// Normal force on a wall (N per metre of width), positive into the wall: by default the mean over each
    /// sampling interval.
    WallForce {
        name: String,
        wall: WallId,
        /// `mean` (default), `impulse` or `instant`: see [`SamplingKind`].
        #[serde(default)]
        sampling: Option<SamplingKind>,
        /// The sampling interval of `mean` (s). Default: `run.output_interval_s`, so each row of `series.csv` is
        /// the mean over the interval it closes.
        #[serde(default)]
        sample_interval_s: Option<f64>,
    },
    /// Free-surface elevation (m) above the still level at x.
    SurfaceElevation {
        name: String,
        /// (m)
        x_m: f64,
    },
    /// Force of the fluid on the paddle (N per metre of width), positive pushing it back: by default the mean
    /// over each sampling interval.
    PaddleForce {
        name: String,
        /// `mean` (default), `impulse` or `instant`: see [`SamplingKind`].
        #[serde(default)]
        sampling: Option<SamplingKind>,
        /// The sampling interval of `mean` (s). Default: `run.output_interval_s`, so each row of `series.csv` is
        /// the mean over the interval it closes.
        #[serde(default)]
        sample_interval_s: Option<f64>,
    },
    /// Run-up (m): height above the still level of the shoreline on the beach, or on the right wall when there
    /// is no beach.
    Runup {
        name: String,
        /// `min_depth` (default): where the water, measured normal to the beach, is `min_depth_m` deep, as a
        /// run-up wire gauge reads it; `highest_particle`: the highest fluid particle within 2h, plus dx/2.
        #[serde(default)]
        shoreline: Option<ShorelineKind>,
        /// The depth (m, ≥ 0) that makes a shoreline under `min_depth`. Default 0.01: a run-up wire about a
        /// centimetre above the slope, and two particle spacings at the breaking beach's dx = 0.005 m.
        #[serde(default)]
        min_depth_m: Option<f64>,
    },
}

/// See `shoreline` of a `runup` probe, and `sphflume::sph::Shoreline`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum ShorelineKind {
    MinDepth,
    HighestParticle,
}

/// See `estimator` of a `pressure` probe.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum PressureEstimatorKind {
    Shepard,
    WallForce,
}

/// How a load probe (pressure, wall or paddle force) samples: a laboratory sensor reports what it integrated
/// over its sampling interval, not the flow at an instant.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize, Serialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum SamplingKind {
    /// The time mean over the sampling interval before each reported time.
    Mean,
    /// The time integral from t = 0 (Pa·s, or N·s per metre of width).
    Impulse,
    /// The value at the reported time.
    Instant,
}

impl ProbeSpec {
    /// The probe's column name, as written.
    pub(super) fn name(&self) -> &str {
        match self {
            ProbeSpec::SurgeFront { name }
            | ProbeSpec::ColumnHeight { name }
            | ProbeSpec::Pressure { name, .. }
            | ProbeSpec::WallForce { name, .. }
            | ProbeSpec::SurfaceElevation { name, .. }
            | ProbeSpec::PaddleForce { name, .. }
            | ProbeSpec::Runup { name, .. } => name,
        }
    }
}

/// The JSON Schema of scene files, as committed in `schemas/scene.schema.json`.
pub fn schema_json() -> String {
    let schema = schemars::schema_for!(SceneFile);
    serde_json::to_string_pretty(&schema).expect("a schema serialises") + "\n"
}
