//! The C exports of both versions, [`fmi2`] and [`fmi3`], over one [`Instance`] of [`crate::layer`], and what they
//! share: the FMU-state functions written once (`state`), the importer's loggers ([`callbacks`]), reaching the
//! instance behind a pointer with every panic caught, and reading C arrays and strings without trusting them.
//!
//! Nothing below calls C: the imports go one way, c_api → layer → model → vars.

pub mod callbacks;
pub mod fmi2;
pub mod fmi3;
mod state;

use crate::layer::{Instance, Phase, Status};
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

/// Run `f` on the instance behind `c`. A null instance is an error status; a panic inside is caught, logged,
/// moves the instance to the error phase and is answered with an error status: no panic crosses the C boundary.
///
/// # Safety
/// `c` is null or a pointer this library returned from an instantiate function and has not freed.
pub unsafe fn with(
    c: *mut std::ffi::c_void,
    function: &str,
    f: impl FnOnce(&mut Instance) -> Status,
) -> c_int {
    if c.is_null() {
        return Status::Error as c_int;
    }
    let inst = c as *mut Instance;
    // SAFETY: a non-null `c` is a live instance of ours (the caller's contract), borrowed for this call only.
    match catch_unwind(AssertUnwindSafe(|| f(&mut *inst))) {
        Ok(s) => s as c_int,
        Err(panic) => {
            let why = panic_message(&panic);
            let _ = catch_unwind(AssertUnwindSafe(|| {
                // SAFETY: as above; the panicked borrow has ended.
                let i = &mut *inst;
                i.phase = Phase::Error;
                i.log(Status::Error, &format!("{function}: internal error: {why}"));
            }));
            Status::Error as c_int
        }
    }
}

/// `FreeInstance` of either version: frees an instance this library returned (nothing to do for null).
///
/// # Safety
/// `c` is null or a pointer this library returned from an instantiate function and has not freed.
pub(crate) unsafe fn free_instance(c: *mut c_void) {
    if !c.is_null() {
        // SAFETY: a non-null `c` is a boxed instance of ours, not yet freed (the caller's contract).
        let _ = catch_unwind(AssertUnwindSafe(|| drop(Box::from_raw(c as *mut Instance))));
    }
}

pub fn panic_message(p: &Box<dyn std::any::Any + Send>) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "panic".into())
}

/// A C array as a slice; `None` when the pointer is null but the length is not zero.
///
/// # Safety
/// A non-null `p` points to `n` valid elements.
pub unsafe fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: non-null, and `n` valid elements (the caller's contract).
        Some(std::slice::from_raw_parts(p, n))
    }
}

/// A writable C array as a slice; `None` when the pointer is null but the length is not zero.
///
/// # Safety
/// A non-null `p` points to `n` writable elements.
pub unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: non-null, and `n` writable elements (the caller's contract).
        Some(std::slice::from_raw_parts_mut(p, n))
    }
}

/// A C string, `None` when null; invalid UTF-8 is replaced.
///
/// # Safety
/// A non-null `s` is NUL-terminated.
pub unsafe fn string(s: *const c_char) -> Option<String> {
    // SAFETY: read only when non-null, and then NUL-terminated (the caller's contract).
    (!s.is_null()).then(|| CStr::from_ptr(s).to_string_lossy().into_owned())
}

/// `s` as a C string, its NULs replaced by spaces (a C string ends at its first NUL).
pub(crate) fn c_string(s: &str) -> CString {
    CString::new(s.replace('\0', " ")).expect("NULs removed")
}

/// `GetString` of either version: hands out `values` through `out` as C strings that the instance keeps alive
/// until its next `GetString`.
pub(crate) fn hand_out_strings(i: &mut Instance, values: &[String], out: &mut [*const c_char]) {
    i.strings = values.iter().map(|x| c_string(x)).collect();
    for (o, cs) in out.iter_mut().zip(&i.strings) {
        *o = cs.as_ptr();
    }
}

/// The directory of a resource location: FMI 2 passes a URI (`file:///dir/resources`, `file:/dir/...`,
/// `file://localhost/dir/...`, percent-encoded), FMI 3 a path.
pub fn resource_dir(location: &str) -> std::path::PathBuf {
    let rest = if let Some(r) = location.strip_prefix("file://") {
        r.strip_prefix("localhost").unwrap_or(r)
    } else if let Some(r) = location.strip_prefix("file:") {
        r
    } else {
        return location.into();
    };
    let bytes = rest.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        let hex = |b: u8| (b as char).to_digit(16);
        if bytes[i] == b'%' && i + 2 < bytes.len() {
            if let (Some(a), Some(b)) = (hex(bytes[i + 1]), hex(bytes[i + 2])) {
                out.push((a * 16 + b) as u8);
                i += 3;
                continue;
            }
        }
        out.push(bytes[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned().into()
}

#[cfg(test)]
mod tests {
    use super::resource_dir;
    use std::path::Path;

    #[test]
    fn resource_uris_become_paths() {
        assert_eq!(
            resource_dir("file:///tmp/a%20b/resources"),
            Path::new("/tmp/a b/resources")
        );
        assert_eq!(
            resource_dir("file:/tmp/x/resources/"),
            Path::new("/tmp/x/resources/")
        );
        assert_eq!(resource_dir("file://localhost/tmp/x"), Path::new("/tmp/x"));
        assert_eq!(
            resource_dir("/tmp/x/resources/"),
            Path::new("/tmp/x/resources/")
        );
        assert_eq!(resource_dir("file:///tmp/100%"), Path::new("/tmp/100%"));
    }
}
