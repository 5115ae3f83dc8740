//! The FMI layer: one instance type for FMI 2.0 and FMI 3.0 Co-Simulation that checks every call against the
//! standard's state machine before it reaches the [`Model`], and turns every refusal or failure into a status and
//! a logged message. The C exports in [`crate::c_api::fmi2`] and [`crate::c_api::fmi3`] only convert arguments
//! and catch panics; the methods here are what they call (and what the Rust tests call).
//!
//! Each function has a mask of the phases it may be called in ([`masks`]), after the Reference FMUs. A call in
//! any other phase is an error: logged, answered with an error status, and the instance keeps its phase (a call
//! out of order changes nothing). So is a refused argument: an unknown value reference, a wrong type, a NaN, a
//! fixed parameter after initialisation, a `doStep` at another communication point. A call that fails inside
//! (a scene that does not load when the flume is built) moves the instance to [`Phase::Error`], from which only
//! getters, `SetFMUState`, `Reset` and `FreeInstance` lead on, as the standard says. A blow-up in `doStep` is
//! `Discard`: FMI 2 goes to [`Phase::StepFailed`], FMI 3 stays in step mode and refuses further steps.

use crate::model::{Fault, Model, Snapshot, R};
use crate::vars::{Causality, Type};
use std::path::Path;

/// Status codes; FMI 2 and FMI 3 number them alike (OK 0, Warning 1, Discard 2, Error 3, Fatal 4).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
#[repr(i32)]
pub enum Status {
    Ok = 0,
    Warning = 1,
    Discard = 2,
    Error = 3,
    Fatal = 4,
}

/// Where an instance is in the standard's state machine (Co-Simulation, no event mode).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum Phase {
    Instantiated = 1,
    Initialization = 2,
    /// FMI 2 "stepComplete" / FMI 3 "Step Mode".
    Stepping = 4,
    /// FMI 2 "stepFailed": `doStep` returned `fmi2Discard`.
    StepFailed = 8,
    Terminated = 16,
    Error = 32,
}

impl Phase {
    fn from_code(c: u8) -> Option<Phase> {
        [
            Phase::Instantiated,
            Phase::Initialization,
            Phase::Stepping,
            Phase::StepFailed,
            Phase::Terminated,
            Phase::Error,
        ]
        .into_iter()
        .find(|p| *p as u8 == c)
    }
}

/// The phases each function may be called in. One constant per function; the exports name the function.
pub mod masks {
    use super::Phase::*;
    const fn m(phases: &[super::Phase]) -> u8 {
        let mut bits = 0;
        let mut i = 0;
        while i < phases.len() {
            bits |= phases[i] as u8;
            i += 1;
        }
        bits
    }
    pub const ANY: u8 = m(&[
        Instantiated,
        Initialization,
        Stepping,
        StepFailed,
        Terminated,
        Error,
    ]);
    pub const SETUP_EXPERIMENT: u8 = m(&[Instantiated]);
    pub const ENTER_INITIALIZATION: u8 = m(&[Instantiated]);
    pub const EXIT_INITIALIZATION: u8 = m(&[Initialization]);
    pub const DO_STEP: u8 = m(&[Stepping]);
    pub const TERMINATE: u8 = m(&[Stepping, StepFailed]);
    pub const GET: u8 = m(&[Initialization, Stepping, StepFailed, Terminated, Error]);
    pub const SET: u8 = m(&[Instantiated, Initialization, Stepping]);
    pub const SET_INPUT_DERIVATIVES: u8 = m(&[Instantiated, Initialization, Stepping]);
    pub const GET_STATUS: u8 = m(&[Stepping, StepFailed, Terminated]);
    pub const GET_FMU_STATE: u8 = m(&[
        Instantiated,
        Initialization,
        Stepping,
        StepFailed,
        Terminated,
    ]);
    pub const SET_FMU_STATE: u8 = ANY;
    pub const STATE_OBJECTS: u8 = ANY;
    pub const RESET: u8 = ANY;
}

/// An importer's logging callback. The C exports wrap FMI 2's logger and FMI 3's `logMessage` in one
/// ([`crate::c_api::callbacks`]), so that this layer logs without knowing C.
pub trait LogCallback {
    /// Log `message` of instance `name` under `category`.
    fn log(&self, name: &str, status: Status, category: &str, message: &str);
}

/// Where log messages go.
pub enum Logger {
    /// The importer's callback.
    Callback(Box<dyn LogCallback>),
    /// Kept in memory (Rust tests).
    Capture(Vec<(Status, String)>),
    None,
}

pub struct Instance {
    /// 2 or 3.
    pub version: u8,
    pub name: String,
    pub logger: Logger,
    pub logging_on: bool,
    pub phase: Phase,
    pub model: Model,
    /// FMI 3: the importer allows early return from doStep.
    pub early_return_allowed: bool,
    /// Keeps the strings handed out by GetString alive until the next call.
    pub strings: Vec<std::ffi::CString>,
    /// The last message logged at Warning or worse, for tests and diagnostics.
    pub last_message: Option<String>,
}

/// The outcome of `doStep` beyond its status.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepInfo {
    pub terminate: bool,
    pub early_return: bool,
    pub last_successful_time: f64,
}

impl Instance {
    /// A new instance, or the reason there is none.
    pub fn new(
        version: u8,
        name: &str,
        resources: &Path,
        token: &str,
        logger: Logger,
    ) -> Result<Instance, String> {
        let model = Model::new(resources).map_err(|e| {
            format!(
                "cannot read the FMU's scene in {}: {e}",
                resources.display()
            )
        })?;
        if token != model.token {
            return Err(format!(
                "{} {token} does not match this FMU's {} (modelDescription.xml, binary and resources/ must come \
                 from one package-fmu run)",
                if version == 2 { "GUID" } else { "instantiation token" },
                model.token
            ));
        }
        Ok(Instance {
            version,
            name: name.to_string(),
            logger,
            logging_on: false,
            phase: Phase::Instantiated,
            model,
            early_return_allowed: false,
            strings: Vec::new(),
            last_message: None,
        })
    }

    /// Log `message` (always for Warning and worse; only with logging on for OK).
    pub fn log(&mut self, status: Status, message: &str) {
        if status >= Status::Warning {
            self.last_message = Some(message.to_string());
        }
        if status == Status::Ok && !self.logging_on {
            return;
        }
        let category = match status {
            Status::Ok => "logAll",
            Status::Warning => "logStatusWarning",
            Status::Discard => "logStatusDiscard",
            Status::Error => "logStatusError",
            Status::Fatal => "logStatusFatal",
        };
        match &mut self.logger {
            Logger::Callback(c) => c.log(&self.name, status, category, message),
            Logger::Capture(v) => v.push((status, message.to_string())),
            Logger::None => {}
        }
    }

    /// Check that `function` may be called now; log and refuse otherwise.
    pub fn allow(&mut self, function: &str, mask: u8) -> Result<(), Status> {
        if self.phase as u8 & mask != 0 {
            return Ok(());
        }
        let phase = self.phase;
        self.log(
            Status::Error,
            &format!("{function}: not allowed in phase {phase:?}; the call is ignored"),
        );
        Err(Status::Error)
    }

    /// The status of a model result: log its warnings and faults; a fault moves to the error phase.
    fn finish(&mut self, function: &str, r: R<()>) -> Status {
        let warnings = std::mem::take(&mut self.model.warnings);
        let mut status = Status::Ok;
        for w in warnings {
            // An empty warning sets the status without a log line (rate-limited messages).
            if !w.is_empty() {
                self.log(Status::Warning, &format!("{function}: {w}"));
            }
            status = Status::Warning;
        }
        match r {
            Ok(()) => status,
            Err(Fault::Error(m)) => {
                self.log(Status::Error, &format!("{function}: {m}"));
                self.phase = Phase::Error;
                Status::Error
            }
            Err(Fault::Discard(m)) => {
                self.log(Status::Discard, &format!("{function}: {m}"));
                Status::Discard
            }
        }
    }

    /// Refuse a call that cannot be served (an unsupported function, a bad argument) without changing phase.
    pub fn refuse(&mut self, function: &str, why: &str) -> Status {
        self.log(Status::Error, &format!("{function}: {why}"));
        Status::Error
    }

    pub fn set_debug_logging(&mut self, on: bool) -> Status {
        self.logging_on = on;
        Status::Ok
    }

    /// FMI 2 `SetupExperiment`: start time must be 0 (the flume starts at rest at t = 0); the stop time is
    /// not needed.
    pub fn setup_experiment(&mut self, function: &str, start_time: f64) -> Status {
        if let Err(s) = self.allow(function, masks::SETUP_EXPERIMENT) {
            return s;
        }
        if start_time != 0.0 {
            return self.finish(
                function,
                Err(Fault::Error(format!(
                    "start time {start_time} s: the flume starts at rest at t = 0"
                ))),
            );
        }
        Status::Ok
    }

    pub fn enter_initialization(&mut self, function: &str, start_time: Option<f64>) -> Status {
        if let Err(s) = self.allow(function, masks::ENTER_INITIALIZATION) {
            return s;
        }
        if let Some(t) = start_time {
            if t != 0.0 {
                return self.finish(
                    function,
                    Err(Fault::Error(format!(
                        "start time {t} s: the flume starts at rest at t = 0"
                    ))),
                );
            }
        }
        self.phase = Phase::Initialization;
        Status::Ok
    }

    pub fn exit_initialization(&mut self, function: &str) -> Status {
        if let Err(s) = self.allow(function, masks::EXIT_INITIALIZATION) {
            return s;
        }
        let r = self.model.ensure_built().map(|c| {
            format!(
                "flume built: {} particles, dx = {} m",
                c.flume().particles().len(),
                c.scene().params.dx_m
            )
        });
        match r {
            Ok(msg) => {
                self.phase = Phase::Stepping;
                self.log(Status::Ok, &msg);
                self.finish(function, Ok(()))
            }
            Err(e) => self.finish(function, Err(e)),
        }
    }

    pub fn do_step(&mut self, function: &str, t: f64, h: f64) -> (Status, StepInfo) {
        let mut info = StepInfo {
            last_successful_time: self.model.last_successful_time(),
            ..StepInfo::default()
        };
        if let Err(s) = self.allow(function, masks::DO_STEP) {
            return (s, info);
        }
        let r = self.model.do_step(t, h);
        let discarded = matches!(r, Err(Fault::Discard(_)));
        // A refused step (a wrong communication point, a step ≤ 0, a flume that already failed) changes nothing.
        let s = if discarded {
            self.finish(function, r)
        } else {
            self.refuse_result(function, r)
        };
        info.last_successful_time = self.model.last_successful_time();
        if discarded {
            info.terminate = true;
            info.early_return = self.early_return_allowed;
            if self.version == 2 {
                self.phase = Phase::StepFailed;
            }
        }
        (s, info)
    }

    pub fn terminate(&mut self, function: &str) -> Status {
        if let Err(s) = self.allow(function, masks::TERMINATE) {
            return s;
        }
        self.phase = Phase::Terminated;
        Status::Ok
    }

    pub fn reset(&mut self, function: &str) -> Status {
        if let Err(s) = self.allow(function, masks::RESET) {
            return s;
        }
        self.model.reset();
        self.phase = Phase::Instantiated;
        Status::Ok
    }

    /// Whether `vr` may be set now (its causality and the phase), as the standard's tables say.
    fn settable(&self, vr: u32, ty: Type) -> Result<(), String> {
        let Some(v) = self.model.var(vr, self.version) else {
            return Err(format!("unknown value reference {vr}"));
        };
        if v.ty != ty {
            return Err(format!(
                "value reference {vr} ({}) is not of this type",
                v.name
            ));
        }
        match v.causality {
            Causality::Parameter
                if matches!(self.phase, Phase::Instantiated | Phase::Initialization) =>
            {
                Ok(())
            }
            Causality::Parameter => Err(format!(
                "{} is a fixed parameter: it can only be set before initialization ends",
                v.name
            )),
            Causality::Input => Ok(()),
            Causality::Output | Causality::Independent => Err(format!("{} cannot be set", v.name)),
        }
    }

    pub fn set_reals(&mut self, function: &str, vrs: &[u32], values: &[f64]) -> Status {
        self.set_each(function, vrs, values, Type::Real, |m, vr, &v| {
            m.set_real(vr, v)
        })
    }

    /// Set `values` to `vrs` one by one with `set`, after checking that each is settable with type `ty`; the
    /// first refusal stops (earlier values stay set, as FMI allows).
    fn set_each<T>(
        &mut self,
        function: &str,
        vrs: &[u32],
        values: &[T],
        ty: Type,
        set: impl Fn(&mut Model, u32, &T) -> R<()>,
    ) -> Status {
        if let Err(s) = self.allow(function, masks::SET) {
            return s;
        }
        if vrs.len() != values.len() {
            return self.finish(
                function,
                Err(Fault::Error(format!(
                    "{} value references but {} values (arrays are not settable)",
                    vrs.len(),
                    values.len()
                ))),
            );
        }
        let mut r = Ok(());
        for (&vr, v) in vrs.iter().zip(values) {
            r = self
                .settable(vr, ty)
                .map_err(Fault::Error)
                .and_then(|()| set(&mut self.model, vr, v));
            if r.is_err() {
                break;
            }
        }
        self.refuse_result(function, r)
    }

    pub fn set_input_derivatives(
        &mut self,
        function: &str,
        vrs: &[u32],
        orders: &[i32],
        values: &[f64],
    ) -> Status {
        if let Err(s) = self.allow(function, masks::SET_INPUT_DERIVATIVES) {
            return s;
        }
        let mut r = Ok(());
        for ((&vr, &o), &v) in vrs.iter().zip(orders).zip(values) {
            r = self.model.set_input_derivative(vr, o, v);
            if r.is_err() {
                break;
            }
        }
        self.refuse_result(function, r)
    }

    pub fn set_integers(&mut self, function: &str, vrs: &[u32], values: &[i32]) -> Status {
        self.set_each(function, vrs, values, Type::Integer, |m, vr, &v| {
            m.set_integer(vr, v)
        })
    }

    pub fn set_strings(&mut self, function: &str, vrs: &[u32], values: &[String]) -> Status {
        self.set_each(function, vrs, values, Type::String, |m, vr, v| {
            m.set_string(vr, v)
        })
    }

    /// Values of `vrs` in order (an array contributes all its elements).
    pub fn get_reals(&mut self, function: &str, vrs: &[u32]) -> (Status, Vec<f64>) {
        if let Err(s) = self.allow(function, masks::GET) {
            return (s, Vec::new());
        }
        let mut out = Vec::with_capacity(vrs.len());
        let mut r = Ok(());
        for &vr in vrs {
            if self.model.var(vr, self.version).is_none() {
                r = Err(Fault::Error(format!("unknown value reference {vr}")));
                break;
            }
            r = self.model.get_real(vr, &mut out);
            if r.is_err() {
                break;
            }
        }
        (self.refuse_result(function, r), out)
    }

    /// A refused get or set (an unknown value reference, a NaN, a wrong type): an error status, but unlike a
    /// failure inside the model it changes nothing, the phase included, so the importer may go on.
    fn refuse_result(&mut self, function: &str, r: R<()>) -> Status {
        let warnings = std::mem::take(&mut self.model.warnings);
        let mut status = Status::Ok;
        for w in warnings {
            // An empty warning sets the status without a log line (rate-limited messages).
            if !w.is_empty() {
                self.log(Status::Warning, &format!("{function}: {w}"));
            }
            status = Status::Warning;
        }
        match r {
            Ok(()) => status,
            Err(Fault::Error(m) | Fault::Discard(m)) => self.refuse(function, &m),
        }
    }

    pub fn get_integers(&mut self, function: &str, vrs: &[u32]) -> (Status, Vec<i32>) {
        if let Err(s) = self.allow(function, masks::GET) {
            return (s, Vec::new());
        }
        let mut out = Vec::with_capacity(vrs.len());
        let mut r = Ok(());
        for &vr in vrs {
            if self.model.var(vr, self.version).is_none() {
                r = Err(Fault::Error(format!("unknown value reference {vr}")));
                break;
            }
            match self.model.get_integer(vr) {
                Ok(v) => out.push(v),
                Err(e) => {
                    r = Err(e);
                    break;
                }
            }
        }
        (self.refuse_result(function, r), out)
    }

    pub fn get_strings(&mut self, function: &str, vrs: &[u32]) -> (Status, Vec<String>) {
        if let Err(s) = self.allow(function, masks::GET) {
            return (s, Vec::new());
        }
        let mut out = Vec::with_capacity(vrs.len());
        let mut r = Ok(());
        for &vr in vrs {
            if self.model.var(vr, self.version).is_none() {
                r = Err(Fault::Error(format!("unknown value reference {vr}")));
                break;
            }
            match self.model.get_string(vr) {
                Ok(v) => out.push(v),
                Err(e) => {
                    r = Err(e);
                    break;
                }
            }
        }
        (self.refuse_result(function, r), out)
    }

    pub fn get_fmu_state(&mut self, function: &str) -> Result<Snapshot, Status> {
        self.allow(function, masks::GET_FMU_STATE)?;
        let phase = self.phase as u8;
        match self.model.snapshot(phase) {
            Ok(s) => Ok(s),
            Err(e) => Err(self.finish(function, Err(e))),
        }
    }

    pub fn set_fmu_state(&mut self, function: &str, s: &Snapshot) -> Status {
        if let Err(st) = self.allow(function, masks::SET_FMU_STATE) {
            return st;
        }
        let Some(phase) = Phase::from_code(s.phase) else {
            return self.refuse(function, "the FMU state is corrupt (unknown phase)");
        };
        if self.version == 3 && phase == Phase::StepFailed {
            return self.refuse(function, "the FMU state is corrupt (FMI 2 phase in FMI 3)");
        }
        let r = self.model.restore(s);
        let ok = r.is_ok();
        let st = self.finish(function, r);
        if ok {
            self.phase = phase;
        }
        st
    }

    pub fn deserialize_fmu_state(
        &mut self,
        function: &str,
        bytes: &[u8],
    ) -> Result<Snapshot, Status> {
        self.allow(function, masks::STATE_OBJECTS)?;
        match self.model.deserialize(bytes) {
            Ok(s) if Phase::from_code(s.phase).is_some() => Ok(s),
            Ok(_) => Err(self.refuse(function, "the FMU state is corrupt (unknown phase)")),
            // A bad byte string is the caller's mistake; the instance itself is unharmed.
            Err(Fault::Error(m) | Fault::Discard(m)) => Err(self.refuse(function, &m)),
        }
    }
}
