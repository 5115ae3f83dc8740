//! The model behind both FMI versions: parameters, inputs and outputs of [`crate::vars`] over one
//! [`sphflume::cosim::Component`]. It knows nothing of call order or C; [`crate::layer`] does.
//!
//! # Inputs → paddle commands
//! The inputs set before `doStep(t, H)` are the paddle's target at the END of that step: one command
//! `(t + H, x + ẋ·H, u + u̇·H)` through [`Component::command`], where `x`, `u` are `paddle_position`,
//! `paddle_velocity` and `ẋ`, `u̇` their first derivatives from `fmi2SetRealInputDerivatives` (order 1; zero when
//! none were set, i.e. the held input is reached at the end of the step). Derivatives are cleared after each
//! step. Between commands the paddle follows the facade's C¹ cubic Hermite; after the last command it brakes to
//! rest. An importer that samples a signal at the start of each step (fmpy does) therefore gets the paddle one
//! step late without derivatives, and to second order on time with them (fmpy's `set_input_derivatives=True`).
//!
//! A command the facade rejects (too fast, past the travel limit, further ahead than the scene's
//! `paddle.motion.horizon_s`, as a communication step longer than it is, ...) is a warning: the step is done with the
//! paddle on its last accepted path, the `status` output reads 1, `rejected_commands` counts it and the reason is
//! logged. A non-finite input is refused when it is set (an error status; the input keeps its value).

use crate::vars::{self, status_code, Role, Type, Var};
use sphflume::cosim::Component;
use sphflume::scene::Scene;
use sphflume::sph::paddle::PaddleCommand;
use sphflume::sph::Short;
use sphflume::vtk::{OptionNames, ParticleSeries};
use std::path::{Path, PathBuf};

mod state;

/// File name of the packaged scene inside `resources/`.
pub const RESOURCE_SCENE: &str = "scene.toml";

/// Why a call failed, with the FMI status it maps to.
#[derive(Clone, Debug, PartialEq)]
pub enum Fault {
    /// The call was refused or failed; the instance goes to the error state.
    Error(String),
    /// `doStep` could not reach its end (the flume blew up): FMI 2 `fmi2Discard`, FMI 3 early return.
    Discard(String),
}

pub type R<T> = Result<T, Fault>;

fn err<T>(msg: impl Into<String>) -> R<T> {
    Err(Fault::Error(msg.into()))
}

/// Parameter values; the defaults (empty, zero) mean "as the packaged scene".
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Params {
    pub scene: String,
    pub scene_overrides: String,
    pub dx_m: f64,
    pub output_interval_s: f64,
    pub snapshots_dir: String,
    pub snapshots_interval_s: f64,
    /// Threads of the pool; 0: all cores.
    pub threads: i32,
}

/// The snapshot parameters, as messages name them.
const SNAPSHOT_OPTIONS: OptionNames = OptionNames {
    interval: "snapshots_interval_s",
    dir: "snapshots_dir",
};

/// Inputs and what the last step left.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dynamic {
    pub x_m: f64,
    pub u_m_s: f64,
    pub dx_dt: f64,
    pub du_dt: f64,
    pub status: i32,
}

pub struct Model {
    pub vars: Vec<Var>,
    pub token: String,
    resources: PathBuf,
    packaged: Scene,
    pub params: Params,
    pub dynamic: Dynamic,
    component: Option<Component>,
    /// The instance's own rayon pool (`threads`), built with the component: the flume's parallel loops run in
    /// it, so instances neither share nor resize the process's global pool.
    pool: Option<rayon::ThreadPool>,
    /// The ParaView snapshots of the built component, if `snapshots_dir` names a folder.
    series: Option<ParticleSeries>,
    /// Output grid (s) of the built component.
    grid_s: f64,
    warned_ignored_inputs: bool,
    /// Warnings of the current call, drained by the layer.
    pub warnings: Vec<String>,
}

/// A saved FMU state: everything that changes while stepping.
#[derive(Clone)]
pub struct Snapshot {
    pub dynamic: Dynamic,
    pub component: Component,
    /// The layer's phase code, restored with the state.
    pub phase: u8,
}

impl Model {
    /// The model of an FMU whose `resources/` directory is `resources` (it holds [`RESOURCE_SCENE`]).
    pub fn new(resources: &Path) -> Result<Model, String> {
        let path = resources.join(RESOURCE_SCENE);
        let packaged = Scene::load(&path, &[]).map_err(|e| e.to_string())?;
        let vars = vars::variables(&packaged)?;
        let token = vars::token(&vars);
        Ok(Model::instantiated(
            resources.to_path_buf(),
            packaged,
            vars,
            token,
        ))
    }

    /// The state after instantiation, from what instantiation read: the one place that lists the start values,
    /// shared by [`Model::new`] and [`Model::reset`].
    fn instantiated(resources: PathBuf, packaged: Scene, vars: Vec<Var>, token: String) -> Model {
        Model {
            vars,
            token,
            resources,
            params: Params::default(),
            dynamic: Dynamic {
                x_m: 0.0,
                u_m_s: 0.0,
                dx_dt: 0.0,
                du_dt: 0.0,
                status: status_code::OK,
            },
            packaged,
            component: None,
            pool: None,
            series: None,
            grid_s: 0.0,
            warned_ignored_inputs: false,
            warnings: Vec::new(),
        }
    }

    pub fn var(&self, vr: u32, version: u8) -> Option<&Var> {
        vars::find(&self.vars, vr, version)
    }

    pub fn is_built(&self) -> bool {
        self.component.is_some()
    }

    /// Back to the state after instantiation: parameters and inputs at their start values, no flume. The
    /// packaged scene, variables and token are kept (they cannot change while instantiated), so a reset neither
    /// reads the resources again nor can fail because they were removed.
    pub fn reset(&mut self) {
        let resources = std::mem::take(&mut self.resources);
        let vars = std::mem::take(&mut self.vars);
        let token = std::mem::take(&mut self.token);
        let packaged = self.packaged.clone();
        *self = Model::instantiated(resources, packaged, vars, token);
    }

    /// The scene the parameters name, with the overrides applied.
    fn scene(&self) -> R<Scene> {
        let mut overrides: Vec<String> = self
            .params
            .scene_overrides
            .split([';', '\n'])
            .map(str::trim)
            .filter(|s| !s.is_empty())
            .map(String::from)
            .collect();
        if self.params.dx_m > 0.0 {
            overrides.push(format!("sph.dx_m={:?}", self.params.dx_m));
        }
        let path = if self.params.scene.is_empty() {
            if overrides.is_empty() {
                // The packaged scene as loaded at instantiation: no second read or parse.
                return Ok(self.packaged.clone());
            }
            self.resources.join(RESOURCE_SCENE)
        } else {
            let p = self.params.scene.as_str();
            PathBuf::from(p.strip_prefix("file://").unwrap_or(p))
        };
        let scene = Scene::load(&path, &overrides).map_err(|e| Fault::Error(e.to_string()))?;
        let kinds =
            |s: &Scene| -> Vec<&'static str> { s.probes.iter().map(|p| p.kind_name()).collect() };
        if kinds(&scene) != kinds(&self.packaged) {
            return err(format!(
                "{}: the scene's probes are {:?}, but this FMU's outputs are {:?} (package an FMU for this scene \
                 with `package-fmu --scene FILE`)",
                path.display(),
                kinds(&scene),
                kinds(&self.packaged)
            ));
        }
        Ok(scene)
    }

    /// Build the flume from the parameters if not built yet.
    pub fn ensure_built(&mut self) -> R<&mut Component> {
        if self.component.is_none() {
            let scene = self.scene()?;
            self.grid_s = if self.params.output_interval_s > 0.0 {
                self.params.output_interval_s
            } else {
                scene.output_interval_s
            };
            let p = &self.params;
            self.series = match p.snapshots_dir.as_str() {
                "" => None,
                dir => {
                    let every = if p.snapshots_interval_s > 0.0 {
                        p.snapshots_interval_s
                    } else {
                        self.grid_s
                    };
                    let s = ParticleSeries::create(Path::new(dir), every, SNAPSHOT_OPTIONS);
                    Some(s.map_err(Fault::Error)?)
                }
            };
            let threads = (p.threads > 0).then_some(p.threads as usize);
            let pool = sphflume::run::thread_pool(threads)
                .map_err(|e| Fault::Error(format!("threads = {}: {e}", p.threads)))?;
            self.component = Some(pool.install(|| Component::new(scene)));
            self.pool = Some(pool);
        }
        Ok(self.component.as_mut().expect("built above"))
    }

    fn parameter_changed(&mut self) -> R<()> {
        // Parameters are only settable before the first step (the layer checks); a change rebuilds the flume.
        self.component = None;
        self.pool = None;
        self.series = None;
        Ok(())
    }

    pub fn set_integer(&mut self, vr: u32, value: i32) -> R<()> {
        match self.role(vr, Type::Integer)? {
            Role::Threads if (0..=vars::MAX_THREADS).contains(&value) => {
                self.params.threads = value;
                self.parameter_changed()
            }
            Role::Threads => err(format!(
                "threads = {value}: must be 0 (all cores) to {}",
                vars::MAX_THREADS
            )),
            _ => err(format!(
                "{} (value reference {vr}) cannot be set",
                self.name(vr)
            )),
        }
    }

    pub fn set_real(&mut self, vr: u32, value: f64) -> R<()> {
        let role = self.role(vr, Type::Real)?;
        if !value.is_finite() {
            return err(format!(
                "{} = {value}: not a finite number; the value is not applied",
                self.name(vr)
            ));
        }
        match role {
            Role::Dx | Role::OutputInterval | Role::SnapshotsInterval => {
                if value < 0.0 {
                    return err(format!(
                        "{} = {}: must be ≥ 0 (0: {})",
                        self.name(vr),
                        Short(value),
                        match role {
                            Role::SnapshotsInterval => "every point of the output grid",
                            _ => "the scene's",
                        }
                    ));
                }
                *match role {
                    Role::Dx => &mut self.params.dx_m,
                    Role::OutputInterval => &mut self.params.output_interval_s,
                    _ => &mut self.params.snapshots_interval_s,
                } = value;
                self.parameter_changed()
            }
            Role::PaddlePosition => {
                self.dynamic.x_m = value;
                Ok(())
            }
            Role::PaddleVelocity => {
                self.dynamic.u_m_s = value;
                Ok(())
            }
            _ => err(format!(
                "{} (value reference {vr}) cannot be set",
                self.name(vr)
            )),
        }
    }

    /// FMI 2 input derivatives: order 1 is used, higher orders are ignored with a warning.
    pub fn set_input_derivative(&mut self, vr: u32, order: i32, value: f64) -> R<()> {
        let role = self.role(vr, Type::Real)?;
        if !matches!(role, Role::PaddlePosition | Role::PaddleVelocity) {
            return err(format!("{} is not an input", self.name(vr)));
        }
        if !value.is_finite() {
            return err(format!(
                "derivative of {} = {value}: not a finite number; not applied",
                self.name(vr)
            ));
        }
        match order {
            1 => {
                if role == Role::PaddlePosition {
                    self.dynamic.dx_dt = value;
                } else {
                    self.dynamic.du_dt = value;
                }
                Ok(())
            }
            o if o >= 2 => {
                self.warnings.push(format!(
                    "derivative of order {o} of {} ignored (only order 1 is used)",
                    self.name(vr)
                ));
                Ok(())
            }
            o => err(format!(
                "derivative order {o} of {}: must be ≥ 1",
                self.name(vr)
            )),
        }
    }

    pub fn set_string(&mut self, vr: u32, value: &str) -> R<()> {
        match self.role(vr, Type::String)? {
            Role::Scene => self.params.scene = value.to_string(),
            Role::SceneOverrides => self.params.scene_overrides = value.to_string(),
            Role::SnapshotsDir => self.params.snapshots_dir = value.to_string(),
            _ => return err(format!("{} cannot be set", self.name(vr))),
        }
        self.parameter_changed()
    }

    fn name(&self, vr: u32) -> String {
        self.vars
            .iter()
            .find(|v| v.vr == vr)
            .map_or_else(|| format!("value reference {vr}"), |v| v.name.clone())
    }

    /// The role of `vr`, checking that it exists with type `ty` (any FMI version: the layer checks the version).
    fn role(&self, vr: u32, ty: Type) -> R<Role> {
        match self.vars.iter().find(|v| v.vr == vr) {
            None => err(format!("unknown value reference {vr}")),
            Some(v) if v.ty != ty => err(format!(
                "value reference {vr} ({}) is of type {:?}, not {ty:?}",
                v.name, v.ty
            )),
            Some(v) => Ok(v.role),
        }
    }

    /// Values of `vr` (one, or the gauges array's elements).
    pub fn get_real(&mut self, vr: u32, out: &mut Vec<f64>) -> R<()> {
        let role = self.role(vr, Type::Real)?;
        match role {
            Role::Dx => out.push(self.params.dx_m),
            Role::OutputInterval => out.push(self.params.output_interval_s),
            Role::SnapshotsInterval => out.push(self.params.snapshots_interval_s),
            Role::PaddlePosition => out.push(self.dynamic.x_m),
            Role::PaddleVelocity => out.push(self.dynamic.u_m_s),
            _ => {
                let gauges = vars::gauge_indices(&self.packaged);
                let c = self.ensure_built()?;
                let o = c.outputs();
                match role {
                    Role::Time => out.push(o.t_s),
                    Role::Probe(i) => out.push(o.probes[i].value),
                    Role::PaddlePositionActual => out.push(o.paddle_x_m),
                    Role::PaddleVelocityActual => out.push(o.paddle_u_m_s),
                    Role::Gauges => out.extend(gauges.iter().map(|&i| o.probes[i].value)),
                    _ => unreachable!("every real role is handled"),
                }
            }
        }
        Ok(())
    }

    pub fn get_integer(&mut self, vr: u32) -> R<i32> {
        match self.role(vr, Type::Integer)? {
            Role::Threads => Ok(self.params.threads),
            Role::Status => {
                let failed = self
                    .component
                    .as_ref()
                    .is_some_and(|c| c.status().failure.is_some());
                Ok(if failed {
                    status_code::FAILED
                } else {
                    self.dynamic.status
                })
            }
            Role::Counter(i) => Ok(self.component.as_ref().map_or(0, |c| {
                c.status().counters()[i].value.min(i32::MAX as u64) as i32
            })),
            _ => unreachable!("every integer role is handled"),
        }
    }

    pub fn get_string(&self, vr: u32) -> R<String> {
        match self.role(vr, Type::String)? {
            Role::Scene => Ok(self.params.scene.clone()),
            Role::SceneOverrides => Ok(self.params.scene_overrides.clone()),
            Role::SnapshotsDir => Ok(self.params.snapshots_dir.clone()),
            _ => unreachable!("every string role is handled"),
        }
    }

    /// Simulated time now (s); 0 before the flume is built.
    pub fn time(&self) -> f64 {
        self.component.as_ref().map_or(0.0, Component::time)
    }

    /// The time of the last good outputs (s).
    pub fn last_successful_time(&self) -> f64 {
        self.component.as_ref().map_or(0.0, |c| c.outputs().t_s)
    }

    pub fn failed(&self) -> bool {
        self.component
            .as_ref()
            .is_some_and(|c| c.status().failure.is_some())
    }

    /// One communication step from `t` (which must be the FMU's time) over `h`. See the module docs.
    pub fn do_step(&mut self, t: f64, h: f64) -> R<()> {
        let grid = self.grid_s;
        let takes = self.ensure_built()?.takes_commands();
        let now = self.time();
        if !(t.is_finite() && h.is_finite()) {
            return err(format!("doStep({}, {}): not finite", Short(t), Short(h)));
        }
        if h <= 0.0 {
            return err(format!(
                "doStep: communication step {} s must be > 0",
                Short(h)
            ));
        }
        if self.failed() {
            return err(format!(
                "the flume blew up in an earlier step (its last good time is {} s); restore a saved FMU state or \
                 reset",
                self.last_successful_time()
            ));
        }
        let tol = 1e-9 * now.abs().max(1.0);
        if (t - now).abs() > tol {
            return err(format!(
                "doStep at communication point {} s, but the FMU is at {} s",
                Short(t),
                Short(now)
            ));
        }
        let end = t + h;
        let d = self.dynamic;
        self.dynamic.dx_dt = 0.0;
        self.dynamic.du_dt = 0.0;
        self.dynamic.status = status_code::OK;
        let c = self.component.as_mut().expect("built above");
        if takes {
            let cmd = PaddleCommand {
                t_s: end,
                x_m: d.x_m + d.dx_dt * h,
                u_m_s: d.u_m_s + d.du_dt * h,
            };
            if let Err(e) = c.command(cmd) {
                self.dynamic.status = status_code::COMMAND_REJECTED;
                // Every rejection is a warning status; the first ten and then every hundredth are logged.
                let n: u64 = c.status().rejected_commands.values().sum();
                if n <= 10 || n % 100 == 0 {
                    self.warnings.push(format!(
                        "paddle command (t = {} s, x = {} m, u = {} m/s) rejected: {e}; the paddle keeps its \
                         last accepted path (rejection {n}; after 10, only every 100th is logged)",
                        Short(end),
                        Short(cmd.x_m),
                        Short(cmd.u_m_s)
                    ));
                } else {
                    self.warnings.push(String::new());
                }
            }
        } else if !self.warned_ignored_inputs {
            self.warned_ignored_inputs = true;
            self.warnings.push(
                "the scene's paddle motion is not `external` (or there is no paddle): paddle inputs are ignored"
                    .into(),
            );
        }
        let c = self.component.as_mut().expect("built above");
        let series = &mut self.series;
        let pool = self.pool.as_ref().expect("built with the component");
        // The flume's parallel loops run in this instance's pool.
        pool.install(|| {
            // A snapshot at each time the flume lands on, if one is due (the first step's start included).
            let mut snap = |c: &Component| match series.as_mut().map(|s| s.if_due(c.flume())) {
                Some(Err(e)) => err(format!("snapshots_dir: {e}")),
                _ => Ok(()),
            };
            snap(c)?;
            let mut result = Ok(());
            if grid > 0.0 {
                // Land on every grid point k·grid strictly inside the step (not within a sliver of its end).
                let mut k = (now / grid).floor() as u64 + 1;
                loop {
                    let tk = k as f64 * grid;
                    if tk >= end - 1e-9 * grid {
                        break;
                    }
                    if tk > now + 1e-9 * grid {
                        if let Err(e) = c.advance_to(tk) {
                            result = Err(e);
                            break;
                        }
                        snap(c)?;
                    }
                    k += 1;
                }
            }
            if result.is_ok() {
                result = c.advance_to(end).map(|_| ());
                if result.is_ok() {
                    snap(c)?;
                }
            }
            result.map_err(|e| {
                Fault::Discard(format!(
                    "the flume blew up: {e}; outputs hold their values at {} s",
                    c.outputs().t_s
                ))
            })
        })
    }

    pub fn snapshot(&mut self, phase: u8) -> R<Snapshot> {
        let dynamic = self.dynamic;
        let component = self.ensure_built()?.clone();
        Ok(Snapshot {
            dynamic,
            component,
            phase,
        })
    }

    pub fn restore(&mut self, s: &Snapshot) -> R<()> {
        self.ensure_built()?;
        let fp = self.component.as_ref().expect("built").scene_fingerprint();
        if s.component.scene_fingerprint() != fp {
            return err("the FMU state is of another scene or resolution");
        }
        self.component = Some(s.component.clone());
        self.dynamic = s.dynamic;
        // The snapshots after the restored time are dropped: the series follows the flume back.
        if let Some(series) = self.series.as_mut() {
            series.rewind(s.component.time());
        }
        Ok(())
    }
}
