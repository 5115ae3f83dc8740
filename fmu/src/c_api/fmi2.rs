//! FMI 2.0 C exports: every common and Co-Simulation function, and the Model Exchange ones fmpy resolves on load
//! (they answer `fmi2Error`: this is a Co-Simulation FMU). Each converts its arguments and calls [`Instance`];
//! [`crate::c_api::with`] catches every panic.
#![allow(non_snake_case, clippy::missing_safety_doc)]

use super::callbacks::{fmi2_log, Fmi2Callback};
pub use super::callbacks::{Fmi2CallbackFunctions, Fmi2Logger};
use super::{free_instance, hand_out_strings, resource_dir, slice, slice_mut, state, string, with};
use crate::layer::{masks, Instance, Logger, Status};
use std::ffi::{c_char, c_int, c_uint, c_void};
use std::panic::{catch_unwind, AssertUnwindSafe};

pub type Fmi2Component = *mut c_void;
pub type Fmi2Status = c_int;
pub type Fmi2ValueReference = c_uint;

const FMI2_COSIMULATION: c_int = 1;
const FMI2_LAST_SUCCESSFUL_TIME: c_int = 2;
const FMI2_TERMINATED: c_int = 3;

#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: Fmi2Component,
    logging_on: c_int,
    _n_categories: usize,
    _categories: *const *const c_char,
) -> Fmi2Status {
    with(c, "fmi2SetDebugLogging", |i| {
        i.set_debug_logging(logging_on != 0)
    })
}

/// A new instance, or NULL with the reason logged (when there is a logger to log to).
#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: *const c_char,
    fmu_type: c_int,
    guid: *const c_char,
    resource_location: *const c_char,
    functions: *const Fmi2CallbackFunctions,
    _visible: c_int,
    logging_on: c_int,
) -> Fmi2Component {
    let r = catch_unwind(AssertUnwindSafe(|| {
        if functions.is_null() {
            return std::ptr::null_mut();
        }
        // SAFETY: non-null, and a valid `fmi2CallbackFunctions` (the importer's contract).
        let f = &*functions;
        let name = string(instance_name);
        let fail = |why: &str| {
            if let Some(logger) = f.logger {
                fmi2_log(
                    logger,
                    f.component_environment,
                    name.as_deref().unwrap_or(""),
                    Status::Error,
                    "logStatusError",
                    &format!("fmi2Instantiate: {why}"),
                );
            }
            std::ptr::null_mut()
        };
        let Some(name) = name.clone() else {
            return fail("instance name is NULL");
        };
        let Some(logger) = f.logger else {
            return fail("the logger callback is NULL");
        };
        if fmu_type != FMI2_COSIMULATION {
            return fail(&format!(
                "fmuType {fmu_type}: this FMU is Co-Simulation only (fmi2CoSimulation = 1)"
            ));
        }
        let Some(guid) = string(guid) else {
            return fail("GUID is NULL");
        };
        let Some(location) = string(resource_location) else {
            return fail("fmuResourceLocation is NULL");
        };
        let logger = Logger::Callback(Box::new(Fmi2Callback {
            f: logger,
            env: f.component_environment,
        }));
        match Instance::new(2, &name, &resource_dir(&location), &guid, logger) {
            Ok(mut inst) => {
                inst.logging_on = logging_on != 0;
                Box::into_raw(Box::new(inst)) as Fmi2Component
            }
            Err(why) => fail(&why),
        }
    }));
    r.unwrap_or(std::ptr::null_mut())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: Fmi2Component) {
    free_instance(c)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: Fmi2Component,
    _tolerance_defined: c_int,
    _tolerance: f64,
    start_time: f64,
    _stop_time_defined: c_int,
    _stop_time: f64,
) -> Fmi2Status {
    with(c, "fmi2SetupExperiment", |i| {
        i.setup_experiment("fmi2SetupExperiment", start_time)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: Fmi2Component) -> Fmi2Status {
    with(c, "fmi2EnterInitializationMode", |i| {
        i.enter_initialization("fmi2EnterInitializationMode", None)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: Fmi2Component) -> Fmi2Status {
    with(c, "fmi2ExitInitializationMode", |i| {
        i.exit_initialization("fmi2ExitInitializationMode")
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: Fmi2Component) -> Fmi2Status {
    with(c, "fmi2Terminate", |i| i.terminate("fmi2Terminate"))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: Fmi2Component) -> Fmi2Status {
    with(c, "fmi2Reset", |i| i.reset("fmi2Reset"))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *mut f64,
) -> Fmi2Status {
    with(c, "fmi2GetReal", |i| {
        let (Some(vrs), Some(out)) = (slice(vr, nvr), slice_mut(value, nvr)) else {
            return i.refuse("fmi2GetReal", "NULL array");
        };
        let (s, v) = i.get_reals("fmi2GetReal", vrs);
        if s <= Status::Warning {
            out.copy_from_slice(&v);
        }
        s
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *mut c_int,
) -> Fmi2Status {
    with(c, "fmi2GetInteger", |i| {
        let (Some(vrs), Some(out)) = (slice(vr, nvr), slice_mut(value, nvr)) else {
            return i.refuse("fmi2GetInteger", "NULL array");
        };
        let (s, v) = i.get_integers("fmi2GetInteger", vrs);
        if s <= Status::Warning {
            out.copy_from_slice(&v);
        }
        s
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    _value: *mut c_int,
) -> Fmi2Status {
    with(c, "fmi2GetBoolean", |i| {
        if let Err(s) = i.allow("fmi2GetBoolean", masks::GET) {
            return s;
        }
        match slice(vr, nvr) {
            Some([]) => Status::Ok,
            Some([v, ..]) => i.refuse(
                "fmi2GetBoolean",
                &format!("unknown value reference {v} (no Boolean variables)"),
            ),
            None => i.refuse("fmi2GetBoolean", "NULL array"),
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *mut *const c_char,
) -> Fmi2Status {
    with(c, "fmi2GetString", |i| {
        let (Some(vrs), Some(out)) = (slice(vr, nvr), slice_mut(value, nvr)) else {
            return i.refuse("fmi2GetString", "NULL array");
        };
        let (s, v) = i.get_strings("fmi2GetString", vrs);
        if s <= Status::Warning {
            hand_out_strings(i, &v, out);
        }
        s
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *const f64,
) -> Fmi2Status {
    with(c, "fmi2SetReal", |i| {
        match (slice(vr, nvr), slice(value, nvr)) {
            (Some(vrs), Some(vals)) => i.set_reals("fmi2SetReal", vrs, vals),
            _ => i.refuse("fmi2SetReal", "NULL array"),
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *const c_int,
) -> Fmi2Status {
    with(c, "fmi2SetInteger", |i| {
        match (slice(vr, nvr), slice(value, nvr)) {
            (Some(vrs), Some(vals)) => i.set_integers("fmi2SetInteger", vrs, vals),
            _ => i.refuse("fmi2SetInteger", "NULL array"),
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    _value: *const c_int,
) -> Fmi2Status {
    with(c, "fmi2SetBoolean", |i| {
        if let Err(s) = i.allow("fmi2SetBoolean", masks::SET) {
            return s;
        }
        match slice(vr, nvr) {
            Some([]) => Status::Ok,
            Some([v, ..]) => i.refuse(
                "fmi2SetBoolean",
                &format!("unknown value reference {v} (no Boolean variables)"),
            ),
            None => i.refuse("fmi2SetBoolean", "NULL array"),
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *const *const c_char,
) -> Fmi2Status {
    with(c, "fmi2SetString", |i| {
        let (Some(vrs), Some(ptrs)) = (slice(vr, nvr), slice(value, nvr)) else {
            return i.refuse("fmi2SetString", "NULL array");
        };
        let Some(vals) = ptrs
            .iter()
            .map(|&p| string(p))
            .collect::<Option<Vec<String>>>()
        else {
            return i.refuse("fmi2SetString", "a NULL string");
        };
        i.set_strings("fmi2SetString", vrs, &vals)
    })
}

const STATE: state::Names = state::Names {
    get: "fmi2GetFMUstate",
    set: "fmi2SetFMUstate",
    free: "fmi2FreeFMUstate",
    size: "fmi2SerializedFMUstateSize",
    serialize: "fmi2SerializeFMUstate",
    deserialize: "fmi2DeSerializeFMUstate",
    state: "FMUstate",
};

#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(c: Fmi2Component, state: *mut *mut c_void) -> Fmi2Status {
    state::get(&STATE, c, state)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: Fmi2Component, state: *mut c_void) -> Fmi2Status {
    state::set(&STATE, c, state)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: Fmi2Component, state: *mut *mut c_void) -> Fmi2Status {
    state::free(&STATE, c, state)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: Fmi2Component,
    state: *mut c_void,
    size: *mut usize,
) -> Fmi2Status {
    state::size(&STATE, c, state, size)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: Fmi2Component,
    state: *mut c_void,
    bytes: *mut u8,
    size: usize,
) -> Fmi2Status {
    state::serialize(&STATE, c, state, bytes, size)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: Fmi2Component,
    bytes: *const u8,
    size: usize,
    state: *mut *mut c_void,
) -> Fmi2Status {
    state::deserialize(&STATE, c, bytes, size, state)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    order: *const c_int,
    value: *const f64,
) -> Fmi2Status {
    with(c, "fmi2SetRealInputDerivatives", |i| {
        match (slice(vr, nvr), slice(order, nvr), slice(value, nvr)) {
            (Some(v), Some(o), Some(x)) => {
                i.set_input_derivatives("fmi2SetRealInputDerivatives", v, o, x)
            }
            _ => i.refuse("fmi2SetRealInputDerivatives", "NULL array"),
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: Fmi2Component,
    _vr: *const Fmi2ValueReference,
    _nvr: usize,
    _order: *const c_int,
    _value: *mut f64,
) -> Fmi2Status {
    with(c, "fmi2GetRealOutputDerivatives", |i| {
        i.refuse(
            "fmi2GetRealOutputDerivatives",
            "not provided (maxOutputDerivativeOrder = 0)",
        )
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(
    c: Fmi2Component,
    current_communication_point: f64,
    communication_step_size: f64,
    _no_set_fmu_state_prior: c_int,
) -> Fmi2Status {
    with(c, "fmi2DoStep", |i| {
        i.do_step(
            "fmi2DoStep",
            current_communication_point,
            communication_step_size,
        )
        .0
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: Fmi2Component) -> Fmi2Status {
    with(c, "fmi2CancelStep", |i| {
        i.refuse(
            "fmi2CancelStep",
            "doStep never returns fmi2Pending: there is nothing to cancel",
        )
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetStatus(
    c: Fmi2Component,
    _kind: c_int,
    _value: *mut c_int,
) -> Fmi2Status {
    with(c, "fmi2GetStatus", |i| {
        if let Err(s) = i.allow("fmi2GetStatus", masks::GET_STATUS) {
            return s;
        }
        i.log(
            Status::Discard,
            "fmi2GetStatus: no asynchronous step, nothing is pending",
        );
        Status::Discard
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: Fmi2Component,
    kind: c_int,
    value: *mut f64,
) -> Fmi2Status {
    with(c, "fmi2GetRealStatus", |i| {
        if let Err(s) = i.allow("fmi2GetRealStatus", masks::GET_STATUS) {
            return s;
        }
        if kind != FMI2_LAST_SUCCESSFUL_TIME || value.is_null() {
            i.log(
                Status::Discard,
                &format!("fmi2GetRealStatus: status kind {kind} not provided"),
            );
            return Status::Discard;
        }
        // SAFETY: non-null (checked above) and writable (the importer's contract).
        *value = i.model.last_successful_time();
        Status::Ok
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: Fmi2Component,
    kind: c_int,
    _value: *mut c_int,
) -> Fmi2Status {
    with(c, "fmi2GetIntegerStatus", |i| {
        if let Err(s) = i.allow("fmi2GetIntegerStatus", masks::GET_STATUS) {
            return s;
        }
        i.log(
            Status::Discard,
            &format!("fmi2GetIntegerStatus: status kind {kind} not provided"),
        );
        Status::Discard
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: Fmi2Component,
    kind: c_int,
    value: *mut c_int,
) -> Fmi2Status {
    with(c, "fmi2GetBooleanStatus", |i| {
        if let Err(s) = i.allow("fmi2GetBooleanStatus", masks::GET_STATUS) {
            return s;
        }
        if kind != FMI2_TERMINATED || value.is_null() {
            i.log(
                Status::Discard,
                &format!("fmi2GetBooleanStatus: status kind {kind} not provided"),
            );
            return Status::Discard;
        }
        // SAFETY: non-null (checked above) and writable (the importer's contract).
        *value = c_int::from(i.model.failed());
        Status::Ok
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: Fmi2Component,
    kind: c_int,
    _value: *mut *const c_char,
) -> Fmi2Status {
    with(c, "fmi2GetStringStatus", |i| {
        if let Err(s) = i.allow("fmi2GetStringStatus", masks::GET_STATUS) {
            return s;
        }
        i.log(
            Status::Discard,
            &format!("fmi2GetStringStatus: status kind {kind} not provided"),
        );
        Status::Discard
    })
}

/// Functions this FMU does not provide: they take the instance first (the other arguments, never read, are
/// left to the caller under the C calling convention) and answer `fmi2Error` with the reason logged.
macro_rules! unsupported {
    ($($name:ident => $why:expr;)*) => {$(
        #[no_mangle]
        pub unsafe extern "C" fn $name(c: Fmi2Component) -> Fmi2Status {
            with(c, stringify!($name), |i| i.refuse(stringify!($name), $why))
        }
    )*};
}

const NOT_ME: &str = "this is a Co-Simulation FMU, not Model Exchange";

unsupported! {
    fmi2GetDirectionalDerivative => "not provided (providesDirectionalDerivative = false)";
    fmi2EnterEventMode => NOT_ME;
    fmi2NewDiscreteStates => NOT_ME;
    fmi2EnterContinuousTimeMode => NOT_ME;
    fmi2CompletedIntegratorStep => NOT_ME;
    fmi2SetTime => NOT_ME;
    fmi2SetContinuousStates => NOT_ME;
    fmi2GetDerivatives => NOT_ME;
    fmi2GetEventIndicators => NOT_ME;
    fmi2GetContinuousStates => NOT_ME;
    fmi2GetNominalsOfContinuousStates => NOT_ME;
}
