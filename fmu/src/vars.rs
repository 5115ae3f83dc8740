//! The one table of variables. Both `modelDescription.xml` files ([`crate::description`]) and the runtime
//! ([`crate::model`]) are generated from [`variables`]: a value reference, name, type, unit or start is written
//! here and nowhere else.
//!
//! The outputs follow the scene's probes, in scene order: the scene packaged into the FMU's `resources/` fixes
//! the variable list (see `package-fmu --scene FILE`). A scene given at run time through the `scene` parameter
//! must have the same probe kinds in the same order (it may move them, rename them, change the tank, the
//! resolution or anything else); it is refused otherwise.

use sphflume::cosim::Status;
use sphflume::scene::Scene;
use sphflume::sph::{fnv1a, ProbeKind, Unit};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    Input,
    Output,
    /// FMI 3's `time`.
    Independent,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    Fixed,
    Discrete,
    Continuous,
}

/// The value type: FMI 2 Real / Integer / String, FMI 3 Float64 / Int32 / String.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Type {
    Real,
    Integer,
    String,
}

/// Which FMI versions declare a variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Versions {
    Both,
    Fmi3Only,
}

/// What a variable is bound to in the model.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    Time,
    /// Scene file path; empty: the scene in `resources/`.
    Scene,
    /// `--set` overrides applied to the scene, `key.path=value`, separated by `;` or new lines.
    SceneOverrides,
    /// Particle spacing override (m); 0: the scene's.
    Dx,
    /// Output grid (s); 0: the scene's `run.output_interval_s`.
    OutputInterval,
    /// Folder of the ParaView snapshots (`particles.pvd`, `particles/`); empty: none.
    SnapshotsDir,
    /// Simulated time between snapshots (s); 0: the output grid.
    SnapshotsInterval,
    /// Threads of the instance's own rayon pool; 0: all cores.
    Threads,
    PaddlePosition,
    PaddleVelocity,
    /// The scene's probe with this index.
    Probe(usize),
    PaddlePositionActual,
    PaddleVelocityActual,
    Status,
    /// The component status's counter with this index ([`sphflume::cosim::Status::counters`]).
    Counter(usize),
    /// FMI 3: every `surface_elevation` probe as one array, in scene order.
    Gauges,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Var {
    pub name: String,
    pub vr: u32,
    pub causality: Causality,
    pub variability: Variability,
    pub ty: Type,
    /// The unit: the core's, so that a probe's unit and its definition come from its kind.
    pub unit: Option<Unit>,
    /// Start value as written in the XML (parameters and inputs only).
    pub start: Option<String>,
    pub description: String,
    pub role: Role,
    pub versions: Versions,
    /// FMI 3 array length (the gauges), `None` for scalars.
    pub dimension: Option<usize>,
    /// The declared `min` and `max` (inputs: the packaged scene's command limits; `threads`).
    pub min: Option<f64>,
    pub max: Option<f64>,
}

/// Value of the `status` output.
pub mod status_code {
    /// The last step ran with every paddle command accepted.
    pub const OK: i32 = 0;
    /// The last step's paddle command was rejected (the paddle kept its last accepted path); see the log.
    pub const COMMAND_REJECTED: i32 = 1;
    /// The flume blew up; outputs hold their last good values.
    pub const FAILED: i32 = 2;
}

pub const VR_TIME: u32 = 0;
pub const VR_SCENE: u32 = 1;
pub const VR_SCENE_OVERRIDES: u32 = 2;
pub const VR_DX: u32 = 3;
pub const VR_OUTPUT_INTERVAL: u32 = 4;
pub const VR_SNAPSHOTS_DIR: u32 = 5;
pub const VR_SNAPSHOTS_INTERVAL: u32 = 6;
pub const VR_THREADS: u32 = 7;
/// The most threads the `threads` parameter accepts (its declared `max`).
pub const MAX_THREADS: i32 = 1024;
pub const VR_PADDLE_POSITION: u32 = 10;
pub const VR_PADDLE_VELOCITY: u32 = 11;
pub const VR_PADDLE_POSITION_ACTUAL: u32 = 12;
pub const VR_PADDLE_VELOCITY_ACTUAL: u32 = 13;
pub const VR_STATUS: u32 = 20;
/// Counter i of [`sphflume::cosim::Status::counters`] has value reference `VR_COUNTER0 + i` (below
/// [`VR_PROBE0`]); the first is `rejected_commands`.
pub const VR_COUNTER0: u32 = 21;
pub const VR_REJECTED_COMMANDS: u32 = VR_COUNTER0;
/// Probe i has value reference `VR_PROBE0 + i`.
pub const VR_PROBE0: u32 = 100;
pub const VR_GAUGES: u32 = 1000;

#[allow(clippy::too_many_arguments)]
fn var(
    name: &str,
    vr: u32,
    causality: Causality,
    variability: Variability,
    ty: Type,
    unit: Option<Unit>,
    start: Option<&str>,
    description: &str,
    role: Role,
) -> Var {
    Var {
        name: name.into(),
        vr,
        causality,
        variability,
        ty,
        unit,
        start: start.map(str::to_string),
        description: description.into(),
        role,
        versions: Versions::Both,
        dimension: None,
        min: None,
        max: None,
    }
}

/// `min = -limit`, `max = limit`, or neither without a limit.
fn symmetric(v: Var, limit: Option<f64>) -> Var {
    Var {
        min: limit.map(|l| -l),
        max: limit,
        ..v
    }
}

/// The variables of an FMU made from `scene` (the scene packaged in `resources/`). Errors when a probe name
/// collides with another variable's.
pub fn variables(scene: &Scene) -> Result<Vec<Var>, String> {
    use Causality::*;
    use Variability::*;
    // The inputs' ranges are the commands the packaged scene's external paddle accepts (its resolved
    // `paddle.motion` limits): an importer that honours min/max never sends a command refused for travel or speed.
    let limits = scene.paddle_motion.command_limits(0.0);
    let mut v = vec![
        Var {
            versions: Versions::Fmi3Only,
            ..var(
                "time",
                VR_TIME,
                Independent,
                Continuous,
                Type::Real,
                Some(Unit::Second),
                None,
                "Simulation time",
                Role::Time,
            )
        },
        var(
            "scene",
            VR_SCENE,
            Parameter,
            Fixed,
            Type::String,
            None,
            Some(""),
            "Scene file (TOML or JSON) to simulate; empty: the scene in the FMU's resources/. Its probes must \
             have the same kinds in the same order as the packaged scene's",
            Role::Scene,
        ),
        var(
            "scene_overrides",
            VR_SCENE_OVERRIDES,
            Parameter,
            Fixed,
            Type::String,
            None,
            Some(""),
            "Overrides of scene fields, as sphflume run --set: key.path=value with TOML values, separated by ';' \
             or new lines, e.g. sph.h_over_dx=1.5",
            Role::SceneOverrides,
        ),
        var(
            "dx_m",
            VR_DX,
            Parameter,
            Fixed,
            Type::Real,
            Some(Unit::Metre),
            Some("0"),
            "Initial particle spacing; 0: the scene's sph.dx_m",
            Role::Dx,
        ),
        var(
            "output_interval_s",
            VR_OUTPUT_INTERVAL,
            Parameter,
            Fixed,
            Type::Real,
            Some(Unit::Second),
            Some("0"),
            "Output grid: inside a communication step the flume also lands on every multiple of this interval, \
             as sphflume run does, and a blow-up reports the last grid time reached as lastSuccessfulTime; \
             0: the scene's run.output_interval_s",
            Role::OutputInterval,
        ),
        var(
            "snapshots_dir",
            VR_SNAPSHOTS_DIR,
            Parameter,
            Fixed,
            Type::String,
            None,
            Some(""),
            "Folder for particle snapshots that ParaView opens (particles.pvd and particles/NNNNNN.vtu, as \
             sphflume run --snapshots writes; created if missing); empty: none",
            Role::SnapshotsDir,
        ),
        var(
            "snapshots_interval_s",
            VR_SNAPSHOTS_INTERVAL,
            Parameter,
            Fixed,
            Type::Real,
            Some(Unit::Second),
            Some("0"),
            "With snapshots_dir: simulated time between particle snapshots, taken at the first grid point or \
             communication point at or after each multiple; 0: every point of the output grid",
            Role::SnapshotsInterval,
        ),
        Var {
            min: Some(0.0),
            max: Some(f64::from(MAX_THREADS)),
            ..var(
                "threads",
                VR_THREADS,
                Parameter,
                Fixed,
                Type::Integer,
                None,
                Some("0"),
                "Threads of this instance's own pool for the flume; 0: all cores. Outputs are bit-identical at \
                 any count (1 is as deterministic as 16)",
                Role::Threads,
            )
        },
        symmetric(var(
            "paddle_position",
            VR_PADDLE_POSITION,
            Input,
            Continuous,
            Type::Real,
            Some(Unit::Metre),
            Some("0"),
            "Paddle displacement from rest (positive into the flume) to reach at the end of the next \
             communication step",
            Role::PaddlePosition,
        ), limits.map(|l| l.max_travel_m)),
        symmetric(var(
            "paddle_velocity",
            VR_PADDLE_VELOCITY,
            Input,
            Continuous,
            Type::Real,
            Some(Unit::MetrePerSecond),
            Some("0"),
            "Paddle velocity to have at the end of the next communication step",
            Role::PaddleVelocity,
        ), limits.map(|l| l.max_speed_m_s)),
    ];
    let counters = Status::default().counters();
    let mut names: Vec<String> = v.iter().map(|x| x.name.clone()).collect();
    names.extend(
        [
            "paddle_position_actual",
            "paddle_velocity_actual",
            "status",
            "gauges",
        ]
        .into_iter()
        .chain(counters.iter().map(|c| c.name))
        .map(String::from),
    );
    for (i, p) in scene.probes.iter().enumerate() {
        if names.contains(&p.name) {
            return Err(format!(
                "probe name `{}` is taken by another variable (or probe) of the FMU; rename the probe",
                p.name
            ));
        }
        names.push(p.name.clone());
        v.push(var(
            &p.name,
            VR_PROBE0 + i as u32,
            Output,
            Continuous,
            Type::Real,
            Some(p.unit()),
            None,
            &p.description(),
            Role::Probe(i),
        ));
    }
    v.extend([
        var(
            "paddle_position_actual",
            VR_PADDLE_POSITION_ACTUAL,
            Output,
            Continuous,
            Type::Real,
            Some(Unit::Metre),
            None,
            "The paddle's displacement from rest now",
            Role::PaddlePositionActual,
        ),
        var(
            "paddle_velocity_actual",
            VR_PADDLE_VELOCITY_ACTUAL,
            Output,
            Continuous,
            Type::Real,
            Some(Unit::MetrePerSecond),
            None,
            "The paddle's velocity now",
            Role::PaddleVelocityActual,
        ),
        var(
            "status",
            VR_STATUS,
            Output,
            Discrete,
            Type::Integer,
            None,
            None,
            "0: last step fine; 1: its paddle command was rejected (see the log; the paddle kept its last \
             accepted path); 2: the flume blew up (outputs hold their last good values)",
            Role::Status,
        ),
    ]);
    v.extend(counters.iter().enumerate().map(|(i, c)| {
        var(
            c.name,
            VR_COUNTER0 + i as u32,
            Output,
            Discrete,
            Type::Integer,
            None,
            None,
            c.description,
            Role::Counter(i),
        )
    }));
    let gauges = gauge_indices(scene);
    if !gauges.is_empty() {
        v.push(Var {
            versions: Versions::Fmi3Only,
            dimension: Some(gauges.len()),
            ..var(
                "gauges",
                VR_GAUGES,
                Output,
                Continuous,
                Type::Real,
                Some(Unit::Metre),
                None,
                "Every free-surface gauge (surface_elevation probe), in scene order",
                Role::Gauges,
            )
        });
    }
    Ok(v)
}

/// Indices of the scene's free-surface gauges.
pub fn gauge_indices(scene: &Scene) -> Vec<usize> {
    scene
        .probes
        .iter()
        .enumerate()
        .filter(|(_, p)| matches!(p.kind, ProbeKind::SurfaceElevation { .. }))
        .map(|(i, _)| i)
        .collect()
}

/// The GUID (FMI 2) and instantiation token (FMI 3): a hash of the table and the crate version, so an FMU
/// whose binary or resources do not match its modelDescription.xml refuses to instantiate.
pub fn token(vars: &[Var]) -> String {
    let mut text = format!("sphflume-fmu {}\n", env!("CARGO_PKG_VERSION"));
    for v in vars {
        text.push_str(&format!(
            "{}|{}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}|{:?}\n",
            v.name,
            v.vr,
            v.causality,
            v.variability,
            v.ty,
            v.unit.map(Unit::symbol),
            v.start,
            v.role,
            v.dimension,
            v.min,
            v.max
        ));
    }
    let a = fnv1a(text.as_bytes());
    let b = fnv1a(format!("{text}#").as_bytes());
    format!(
        "{{{:08x}-{:04x}-{:04x}-{:04x}-{:012x}}}",
        a >> 32,
        (a >> 16) & 0xffff,
        a & 0xffff,
        b >> 48,
        b & 0xffff_ffff_ffff
    )
}

/// The variable with value reference `vr` in FMI `version` (2 or 3).
pub fn find(vars: &[Var], vr: u32, version: u8) -> Option<&Var> {
    vars.iter()
        .find(|v| v.vr == vr && (version == 3 || v.versions == Versions::Both))
}
