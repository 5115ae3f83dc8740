//! The FMU-state functions, written once for both versions: FMI 2's `fmi2GetFMUstate` … `fmi2DeSerializeFMUstate`
//! and FMI 3's `fmi3GetFMUState` … `fmi3DeserializeFMUState` differ only in their names, which [`Names`] carries
//! into the log messages. A state handle is a boxed [`Snapshot`] that this library made.

use super::{slice, with};
use crate::layer::{masks, Status};
use crate::model::{Model, Snapshot};
use std::ffi::{c_int, c_void};

/// What one version calls its state functions and the state itself (`FMUstate` or `FMUState`).
pub(super) struct Names {
    pub get: &'static str,
    pub set: &'static str,
    pub free: &'static str,
    pub size: &'static str,
    pub serialize: &'static str,
    pub deserialize: &'static str,
    pub state: &'static str,
}

/// `GetFMUState`: a new state in `*state`, or the one already there overwritten in place.
///
/// # Safety
/// `c` as for [`with`]; a non-null `state` is writable and holds null or a state this library returned.
pub(super) unsafe fn get(n: &Names, c: *mut c_void, state: *mut *mut c_void) -> c_int {
    with(c, n.get, |i| {
        if state.is_null() {
            return i.refuse(n.get, &format!("NULL {} pointer", n.state));
        }
        match i.get_fmu_state(n.get) {
            Ok(snap) => {
                // SAFETY: `state` is non-null and writable, and `*state` null or a boxed `Snapshot` of ours (the
                // caller's contract).
                if (*state).is_null() {
                    *state = Box::into_raw(Box::new(snap)) as *mut c_void;
                } else {
                    // A state this FMU returned earlier: overwrite it in place.
                    *(*state as *mut Snapshot) = snap;
                }
                Status::Ok
            }
            Err(s) => s,
        }
    })
}

/// `SetFMUState`.
///
/// # Safety
/// `c` as for [`with`]; `state` is null or a state this library returned and has not freed.
pub(super) unsafe fn set(n: &Names, c: *mut c_void, state: *mut c_void) -> c_int {
    with(c, n.set, |i| {
        if state.is_null() {
            return i.refuse(n.set, &format!("NULL {}", n.state));
        }
        // SAFETY: a non-null `state` is a live boxed `Snapshot` of ours (the caller's contract).
        i.set_fmu_state(n.set, &*(state as *const Snapshot))
    })
}

/// `FreeFMUState`: frees `*state` and sets it to null (nothing to do when either is null).
///
/// # Safety
/// `c` as for [`with`]; a non-null `state` is writable and holds null or a state this library returned.
pub(super) unsafe fn free(n: &Names, c: *mut c_void, state: *mut *mut c_void) -> c_int {
    with(c, n.free, |i| {
        if let Err(s) = i.allow(n.free, masks::STATE_OBJECTS) {
            return s;
        }
        // SAFETY: a non-null `state` is writable and a non-null `*state` a boxed `Snapshot` of ours, freed once:
        // the handle is nulled.
        if !state.is_null() && !(*state).is_null() {
            drop(Box::from_raw(*state as *mut Snapshot));
            *state = std::ptr::null_mut();
        }
        Status::Ok
    })
}

/// `SerializedFMUStateSize`.
///
/// # Safety
/// `c` as for [`with`]; `state` is null or a state this library returned; a non-null `size` is writable.
pub(super) unsafe fn size(
    n: &Names,
    c: *mut c_void,
    state: *mut c_void,
    size: *mut usize,
) -> c_int {
    with(c, n.size, |i| {
        if let Err(s) = i.allow(n.size, masks::STATE_OBJECTS) {
            return s;
        }
        if state.is_null() || size.is_null() {
            return i.refuse(n.size, "NULL argument");
        }
        // SAFETY: both non-null; `size` writable, `state` a live boxed `Snapshot` of ours (the caller's contract).
        *size = Model::serialize(&*(state as *const Snapshot)).len();
        Status::Ok
    })
}

/// `SerializeFMUState` into a buffer of exactly the serialised size.
///
/// # Safety
/// `c` as for [`with`]; `state` is null or a state this library returned; a non-null `bytes` has `size` writable
/// bytes.
pub(super) unsafe fn serialize(
    n: &Names,
    c: *mut c_void,
    state: *mut c_void,
    bytes: *mut u8,
    size: usize,
) -> c_int {
    with(c, n.serialize, |i| {
        if let Err(s) = i.allow(n.serialize, masks::STATE_OBJECTS) {
            return s;
        }
        if state.is_null() || bytes.is_null() {
            return i.refuse(n.serialize, "NULL argument");
        }
        // SAFETY: a non-null `state` is a live boxed `Snapshot` of ours (the caller's contract).
        let b = Model::serialize(&*(state as *const Snapshot));
        if b.len() != size {
            return i.refuse(
                n.serialize,
                &format!(
                    "buffer of {size} bytes, the state needs {} ({})",
                    b.len(),
                    n.size
                ),
            );
        }
        // SAFETY: `bytes` is non-null with `size` writable bytes, and `b` is exactly `size` bytes of our own.
        std::ptr::copy_nonoverlapping(b.as_ptr(), bytes, size);
        Status::Ok
    })
}

/// `DeserializeFMUState`: a new state in `*state`.
///
/// # Safety
/// `c` as for [`with`]; a non-null `bytes` has `size` readable bytes; a non-null `state` is writable.
pub(super) unsafe fn deserialize(
    n: &Names,
    c: *mut c_void,
    bytes: *const u8,
    size: usize,
    state: *mut *mut c_void,
) -> c_int {
    with(c, n.deserialize, |i| {
        let (Some(b), false) = (slice(bytes, size), state.is_null()) else {
            return i.refuse(n.deserialize, "NULL argument");
        };
        match i.deserialize_fmu_state(n.deserialize, b) {
            Ok(snap) => {
                // SAFETY: `state` is non-null (checked above) and writable (the caller's contract).
                *state = Box::into_raw(Box::new(snap)) as *mut c_void;
                Status::Ok
            }
            Err(s) => s,
        }
    })
}
