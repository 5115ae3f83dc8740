//! FMI 3.0 C exports: every function of the standard's headers (fmpy resolves them all on load). Co-Simulation
//! without event mode is provided; Model Exchange, Scheduled Execution, clocks, event mode, configuration mode
//! and derivatives answer `fmi3Error` (or NULL for the other instantiate functions) with the reason logged.
#![allow(non_snake_case, clippy::missing_safety_doc, clippy::too_many_arguments)]

pub use super::callbacks::Fmi3LogMessage;
use super::callbacks::{fmi3_log_error, Fmi3Callback};
use super::{free_instance, hand_out_strings, slice, slice_mut, state, string, with};
use crate::layer::{masks, Instance, Logger, Status};
use std::ffi::{c_char, c_int, c_void};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;

pub type Fmi3Instance = *mut c_void;
pub type Fmi3Status = c_int;
pub type Fmi3ValueReference = u32;
/// `fmi3Boolean` is C's `bool`: read as a byte, never trusted to be 0 or 1.
pub type Fmi3Boolean = u8;

#[no_mangle]
pub extern "C" fn fmi3GetVersion() -> *const c_char {
    c"3.0".as_ptr()
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetDebugLogging(
    c: Fmi3Instance,
    logging_on: Fmi3Boolean,
    _n_categories: usize,
    _categories: *const *const c_char,
) -> Fmi3Status {
    with(c, "fmi3SetDebugLogging", |i| {
        i.set_debug_logging(logging_on != 0)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
    instance_name: *const c_char,
    instantiation_token: *const c_char,
    resource_path: *const c_char,
    _visible: Fmi3Boolean,
    logging_on: Fmi3Boolean,
    event_mode_used: Fmi3Boolean,
    early_return_allowed: Fmi3Boolean,
    _required_intermediate_variables: *const Fmi3ValueReference,
    _n_required_intermediate_variables: usize,
    instance_environment: *mut c_void,
    log_message: Option<Fmi3LogMessage>,
    _intermediate_update: Option<unsafe extern "C" fn()>,
) -> Fmi3Instance {
    let r = catch_unwind(AssertUnwindSafe(|| {
        let fail = |why: &str| {
            fmi3_log_error(
                log_message,
                instance_environment,
                &format!("fmi3InstantiateCoSimulation: {why}"),
            );
            std::ptr::null_mut()
        };
        let Some(name) = string(instance_name) else {
            return fail("instance name is NULL");
        };
        let Some(log_message) = log_message else {
            return fail("logMessage is NULL");
        };
        if event_mode_used != 0 {
            return fail("event mode is not provided (hasEventMode = false)");
        }
        let Some(token) = string(instantiation_token) else {
            return fail("instantiation token is NULL");
        };
        let Some(resources) = string(resource_path) else {
            return fail("resource path is NULL");
        };
        let logger = Logger::Callback(Box::new(Fmi3Callback {
            f: log_message,
            env: instance_environment,
        }));
        match Instance::new(3, &name, &PathBuf::from(resources), &token, logger) {
            Ok(mut inst) => {
                inst.logging_on = logging_on != 0;
                inst.early_return_allowed = early_return_allowed != 0;
                Box::into_raw(Box::new(inst)) as Fmi3Instance
            }
            Err(why) => fail(&why),
        }
    }));
    r.unwrap_or(std::ptr::null_mut())
}

#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateModelExchange(
    _instance_name: *const c_char,
    _instantiation_token: *const c_char,
    _resource_path: *const c_char,
    _visible: Fmi3Boolean,
    _logging_on: Fmi3Boolean,
    instance_environment: *mut c_void,
    log_message: Option<Fmi3LogMessage>,
) -> Fmi3Instance {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        fmi3_log_error(
            log_message,
            instance_environment,
            "fmi3InstantiateModelExchange: this FMU is Co-Simulation only",
        )
    }));
    std::ptr::null_mut()
}

#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
    _instance_name: *const c_char,
    _instantiation_token: *const c_char,
    _resource_path: *const c_char,
    _visible: Fmi3Boolean,
    _logging_on: Fmi3Boolean,
    instance_environment: *mut c_void,
    log_message: Option<Fmi3LogMessage>,
    _clock_update: *mut c_void,
    _lock_preemption: *mut c_void,
    _unlock_preemption: *mut c_void,
) -> Fmi3Instance {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        fmi3_log_error(
            log_message,
            instance_environment,
            "fmi3InstantiateScheduledExecution: this FMU is Co-Simulation only",
        )
    }));
    std::ptr::null_mut()
}

#[no_mangle]
pub unsafe extern "C" fn fmi3FreeInstance(c: Fmi3Instance) {
    free_instance(c)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3EnterInitializationMode(
    c: Fmi3Instance,
    _tolerance_defined: Fmi3Boolean,
    _tolerance: f64,
    start_time: f64,
    _stop_time_defined: Fmi3Boolean,
    _stop_time: f64,
) -> Fmi3Status {
    with(c, "fmi3EnterInitializationMode", |i| {
        i.enter_initialization("fmi3EnterInitializationMode", Some(start_time))
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3ExitInitializationMode(c: Fmi3Instance) -> Fmi3Status {
    with(c, "fmi3ExitInitializationMode", |i| {
        i.exit_initialization("fmi3ExitInitializationMode")
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3Terminate(c: Fmi3Instance) -> Fmi3Status {
    with(c, "fmi3Terminate", |i| i.terminate("fmi3Terminate"))
}

#[no_mangle]
pub unsafe extern "C" fn fmi3Reset(c: Fmi3Instance) -> Fmi3Status {
    with(c, "fmi3Reset", |i| i.reset("fmi3Reset"))
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetFloat64(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    nvr: usize,
    values: *mut f64,
    n_values: usize,
) -> Fmi3Status {
    with(c, "fmi3GetFloat64", |i| {
        let (Some(vrs), Some(out)) = (slice(vr, nvr), slice_mut(values, n_values)) else {
            return i.refuse("fmi3GetFloat64", "NULL array");
        };
        let (s, v) = i.get_reals("fmi3GetFloat64", vrs);
        if s > Status::Warning {
            return s;
        }
        if v.len() != n_values {
            return i.refuse(
                "fmi3GetFloat64",
                &format!(
                    "nValues = {n_values}, but these variables have {} values",
                    v.len()
                ),
            );
        }
        out.copy_from_slice(&v);
        s
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetInt32(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    nvr: usize,
    values: *mut i32,
    n_values: usize,
) -> Fmi3Status {
    with(c, "fmi3GetInt32", |i| {
        let (Some(vrs), Some(out)) = (slice(vr, nvr), slice_mut(values, n_values)) else {
            return i.refuse("fmi3GetInt32", "NULL array");
        };
        let (s, v) = i.get_integers("fmi3GetInt32", vrs);
        if s > Status::Warning {
            return s;
        }
        if v.len() != n_values {
            return i.refuse(
                "fmi3GetInt32",
                &format!("nValues = {n_values}, expected {}", v.len()),
            );
        }
        out.copy_from_slice(&v);
        s
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetString(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    nvr: usize,
    values: *mut *const c_char,
    n_values: usize,
) -> Fmi3Status {
    with(c, "fmi3GetString", |i| {
        let (Some(vrs), Some(out)) = (slice(vr, nvr), slice_mut(values, n_values)) else {
            return i.refuse("fmi3GetString", "NULL array");
        };
        let (s, v) = i.get_strings("fmi3GetString", vrs);
        if s > Status::Warning {
            return s;
        }
        if v.len() != n_values {
            return i.refuse(
                "fmi3GetString",
                &format!("nValues = {n_values}, expected {}", v.len()),
            );
        }
        hand_out_strings(i, &v, out);
        s
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetFloat64(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    nvr: usize,
    values: *const f64,
    n_values: usize,
) -> Fmi3Status {
    with(c, "fmi3SetFloat64", |i| {
        match (slice(vr, nvr), slice(values, n_values)) {
            (Some(vrs), Some(vals)) => i.set_reals("fmi3SetFloat64", vrs, vals),
            _ => i.refuse("fmi3SetFloat64", "NULL array"),
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetInt32(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    nvr: usize,
    values: *const i32,
    n_values: usize,
) -> Fmi3Status {
    with(c, "fmi3SetInt32", |i| {
        match (slice(vr, nvr), slice(values, n_values)) {
            (Some(vrs), Some(vals)) => i.set_integers("fmi3SetInt32", vrs, vals),
            _ => i.refuse("fmi3SetInt32", "NULL array"),
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetString(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    nvr: usize,
    values: *const *const c_char,
    n_values: usize,
) -> Fmi3Status {
    with(c, "fmi3SetString", |i| {
        let (Some(vrs), Some(ptrs)) = (slice(vr, nvr), slice(values, n_values)) else {
            return i.refuse("fmi3SetString", "NULL array");
        };
        let Some(vals) = ptrs
            .iter()
            .map(|&p| string(p))
            .collect::<Option<Vec<String>>>()
        else {
            return i.refuse("fmi3SetString", "a NULL string");
        };
        if vals.len() != vrs.len() {
            return i.refuse(
                "fmi3SetString",
                "nValues differs from nValueReferences (no string arrays)",
            );
        }
        i.set_strings("fmi3SetString", vrs, &vals)
    })
}

/// Getters and setters of types this FMU has no variables of: any value reference is unknown.
macro_rules! no_variables_of_type {
    ($($get:ident, $set:ident;)*) => {$(
        #[no_mangle]
        pub unsafe extern "C" fn $get(
            c: Fmi3Instance,
            vr: *const Fmi3ValueReference,
            nvr: usize,
            _values: *mut c_void,
            _n_values: usize,
        ) -> Fmi3Status {
            with(c, stringify!($get), |i| {
                if let Err(s) = i.allow(stringify!($get), masks::GET) {
                    return s;
                }
                match slice(vr, nvr) {
                    Some([]) => Status::Ok,
                    Some([v, ..]) => i.refuse(stringify!($get), &format!("unknown value reference {v}")),
                    None => i.refuse(stringify!($get), "NULL array"),
                }
            })
        }
        #[no_mangle]
        pub unsafe extern "C" fn $set(
            c: Fmi3Instance,
            vr: *const Fmi3ValueReference,
            nvr: usize,
            _values: *const c_void,
            _n_values: usize,
        ) -> Fmi3Status {
            with(c, stringify!($set), |i| {
                if let Err(s) = i.allow(stringify!($set), masks::SET) {
                    return s;
                }
                match slice(vr, nvr) {
                    Some([]) => Status::Ok,
                    Some([v, ..]) => i.refuse(stringify!($set), &format!("unknown value reference {v}")),
                    None => i.refuse(stringify!($set), "NULL array"),
                }
            })
        }
    )*};
}

no_variables_of_type! {
    fmi3GetFloat32, fmi3SetFloat32;
    fmi3GetInt8, fmi3SetInt8;
    fmi3GetUInt8, fmi3SetUInt8;
    fmi3GetInt16, fmi3SetInt16;
    fmi3GetUInt16, fmi3SetUInt16;
    fmi3GetUInt32, fmi3SetUInt32;
    fmi3GetInt64, fmi3SetInt64;
    fmi3GetUInt64, fmi3SetUInt64;
    fmi3GetBoolean, fmi3SetBoolean;
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetBinary(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    nvr: usize,
    _value_sizes: *mut usize,
    _values: *mut *const u8,
    _n_values: usize,
) -> Fmi3Status {
    with(c, "fmi3GetBinary", |i| {
        if let Err(s) = i.allow("fmi3GetBinary", masks::GET) {
            return s;
        }
        match slice(vr, nvr) {
            Some([]) => Status::Ok,
            _ => i.refuse(
                "fmi3GetBinary",
                "unknown value reference (no Binary variables)",
            ),
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetBinary(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    nvr: usize,
    _value_sizes: *const usize,
    _values: *const *const u8,
    _n_values: usize,
) -> Fmi3Status {
    with(c, "fmi3SetBinary", |i| {
        if let Err(s) = i.allow("fmi3SetBinary", masks::SET) {
            return s;
        }
        match slice(vr, nvr) {
            Some([]) => Status::Ok,
            _ => i.refuse(
                "fmi3SetBinary",
                "unknown value reference (no Binary variables)",
            ),
        }
    })
}

const STATE: state::Names = state::Names {
    get: "fmi3GetFMUState",
    set: "fmi3SetFMUState",
    free: "fmi3FreeFMUState",
    size: "fmi3SerializedFMUStateSize",
    serialize: "fmi3SerializeFMUState",
    deserialize: "fmi3DeserializeFMUState",
    state: "FMUState",
};

#[no_mangle]
pub unsafe extern "C" fn fmi3GetFMUState(c: Fmi3Instance, state: *mut *mut c_void) -> Fmi3Status {
    state::get(&STATE, c, state)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetFMUState(c: Fmi3Instance, state: *mut c_void) -> Fmi3Status {
    state::set(&STATE, c, state)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3FreeFMUState(c: Fmi3Instance, state: *mut *mut c_void) -> Fmi3Status {
    state::free(&STATE, c, state)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
    c: Fmi3Instance,
    state: *mut c_void,
    size: *mut usize,
) -> Fmi3Status {
    state::size(&STATE, c, state, size)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SerializeFMUState(
    c: Fmi3Instance,
    state: *mut c_void,
    bytes: *mut u8,
    size: usize,
) -> Fmi3Status {
    state::serialize(&STATE, c, state, bytes, size)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3DeserializeFMUState(
    c: Fmi3Instance,
    bytes: *const u8,
    size: usize,
    state: *mut *mut c_void,
) -> Fmi3Status {
    state::deserialize(&STATE, c, bytes, size, state)
}

/// One communication step. On a blow-up: `fmi3Discard`, `terminateSimulation` true, `earlyReturn` true when
/// the importer allowed early return, and `lastSuccessfulTime` the last time the flume reached (the outputs
/// hold their values there).
#[no_mangle]
pub unsafe extern "C" fn fmi3DoStep(
    c: Fmi3Instance,
    current_communication_point: f64,
    communication_step_size: f64,
    _no_set_fmu_state_prior: Fmi3Boolean,
    event_handling_needed: *mut Fmi3Boolean,
    terminate_simulation: *mut Fmi3Boolean,
    early_return: *mut Fmi3Boolean,
    last_successful_time: *mut f64,
) -> Fmi3Status {
    with(c, "fmi3DoStep", |i| {
        if event_handling_needed.is_null()
            || terminate_simulation.is_null()
            || early_return.is_null()
            || last_successful_time.is_null()
        {
            return i.refuse("fmi3DoStep", "NULL output argument");
        }
        let (s, info) = i.do_step(
            "fmi3DoStep",
            current_communication_point,
            communication_step_size,
        );
        // SAFETY: all four non-null (checked above) and writable (the importer's contract).
        *event_handling_needed = 0;
        *terminate_simulation = u8::from(info.terminate);
        *early_return = u8::from(info.early_return);
        *last_successful_time = info.last_successful_time;
        s
    })
}

/// Functions this FMU does not provide: they take the instance first (the other arguments, never read, are
/// left to the caller under the C calling convention) and answer `fmi3Error` with the reason logged.
macro_rules! unsupported {
    ($($name:ident => $why:expr;)*) => {$(
        #[no_mangle]
        pub unsafe extern "C" fn $name(c: Fmi3Instance) -> Fmi3Status {
            with(c, stringify!($name), |i| i.refuse(stringify!($name), $why))
        }
    )*};
}

const NOT_ME: &str = "this is a Co-Simulation FMU, not Model Exchange";
const NO_CLOCKS: &str = "this FMU has no clocks";
const NO_EVENTS: &str = "event mode is not provided (hasEventMode = false)";

unsupported! {
    fmi3EnterEventMode => NO_EVENTS;
    fmi3EnterStepMode => NO_EVENTS;
    fmi3UpdateDiscreteStates => NO_EVENTS;
    fmi3EvaluateDiscreteStates => NO_EVENTS;
    fmi3EnterConfigurationMode => "there are no structural parameters";
    fmi3ExitConfigurationMode => "there are no structural parameters";
    fmi3GetNumberOfVariableDependencies => "variable dependencies are not provided";
    fmi3GetVariableDependencies => "variable dependencies are not provided";
    fmi3GetDirectionalDerivative => "not provided (providesDirectionalDerivatives = false)";
    fmi3GetAdjointDerivative => "not provided (providesAdjointDerivatives = false)";
    fmi3GetOutputDerivatives => "not provided (maxOutputDerivativeOrder = 0)";
    fmi3GetClock => NO_CLOCKS;
    fmi3SetClock => NO_CLOCKS;
    fmi3GetIntervalDecimal => NO_CLOCKS;
    fmi3GetIntervalFraction => NO_CLOCKS;
    fmi3GetShiftDecimal => NO_CLOCKS;
    fmi3GetShiftFraction => NO_CLOCKS;
    fmi3SetIntervalDecimal => NO_CLOCKS;
    fmi3SetIntervalFraction => NO_CLOCKS;
    fmi3SetShiftDecimal => NO_CLOCKS;
    fmi3SetShiftFraction => NO_CLOCKS;
    fmi3ActivateModelPartition => "this is not a Scheduled Execution FMU";
    fmi3EnterContinuousTimeMode => NOT_ME;
    fmi3CompletedIntegratorStep => NOT_ME;
    fmi3SetTime => NOT_ME;
    fmi3SetContinuousStates => NOT_ME;
    fmi3GetContinuousStateDerivatives => NOT_ME;
    fmi3GetEventIndicators => NOT_ME;
    fmi3GetContinuousStates => NOT_ME;
    fmi3GetNominalsOfContinuousStates => NOT_ME;
    fmi3GetNumberOfEventIndicators => NOT_ME;
    fmi3GetNumberOfContinuousStates => NOT_ME;
}
