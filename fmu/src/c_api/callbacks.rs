//! The importer's logging callbacks: FMI 2's C-variadic logger (in [`Fmi2CallbackFunctions`]) and FMI 3's
//! `logMessage`, always called with clean NUL-terminated strings and never with the message as a format. An
//! instance logs through them as a [`LogCallback`] ([`Fmi2Callback`], [`Fmi3Callback`]), so that the layer below
//! needs no C.

use super::c_string;
use crate::layer::{LogCallback, Status};
use std::ffi::{c_char, c_int, c_void};

/// `fmi2CallbackLogger`: C-variadic (printf-like).
pub type Fmi2Logger =
    unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char, ...);

#[repr(C)]
pub struct Fmi2CallbackFunctions {
    pub logger: Option<Fmi2Logger>,
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    pub step_finished: Option<unsafe extern "C" fn(*mut c_void, c_int)>,
    pub component_environment: *mut c_void,
}

/// `fmi3LogMessageCallback`.
pub type Fmi3LogMessage = unsafe extern "C" fn(*mut c_void, c_int, *const c_char, *const c_char);

/// Call the FMI 2 logger with `"%s"` and the message (never the message as the format).
pub(crate) fn fmi2_log(
    f: Fmi2Logger,
    env: *mut c_void,
    name: &str,
    status: Status,
    category: &str,
    message: &str,
) {
    let (name, category, message) = (c_string(name), c_string(category), c_string(message));
    // SAFETY: the importer's logger, with valid NUL-terminated strings and a format taking one string.
    unsafe {
        f(
            env,
            name.as_ptr(),
            status as c_int,
            category.as_ptr(),
            c"%s".as_ptr(),
            message.as_ptr(),
        )
    }
}

/// Call FMI 3's `logMessage`.
pub(crate) fn fmi3_log(
    f: Fmi3LogMessage,
    env: *mut c_void,
    status: Status,
    category: &str,
    message: &str,
) {
    let (category, message) = (c_string(category), c_string(message));
    // SAFETY: the importer's callback with valid NUL-terminated strings.
    unsafe { f(env, status as c_int, category.as_ptr(), message.as_ptr()) }
}

/// FMI 2's logger and its `componentEnvironment`, as an instance logs through it.
pub struct Fmi2Callback {
    pub f: Fmi2Logger,
    pub env: *mut c_void,
}

impl LogCallback for Fmi2Callback {
    fn log(&self, name: &str, status: Status, category: &str, message: &str) {
        fmi2_log(self.f, self.env, name, status, category, message)
    }
}

/// FMI 3's `logMessage` and its `instanceEnvironment`, as an instance logs through it (FMI 3 passes no name).
pub struct Fmi3Callback {
    pub f: Fmi3LogMessage,
    pub env: *mut c_void,
}

impl LogCallback for Fmi3Callback {
    fn log(&self, _name: &str, status: Status, category: &str, message: &str) {
        fmi3_log(self.f, self.env, status, category, message)
    }
}

/// Log an error before there is an instance to log through (a failed instantiate), when there is a callback.
pub(crate) fn fmi3_log_error(f: Option<Fmi3LogMessage>, env: *mut c_void, message: &str) {
    if let Some(f) = f {
        fmi3_log(f, env, Status::Error, "logStatusError", message);
    }
}
