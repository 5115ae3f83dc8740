//! FMI 3 through the C exports themselves: a null instance, a wrong token, misuse; statuses, never a panic.

use super::{resources, token_of};
use crate::c_api::fmi3::*;
use crate::vars::*;
use std::ffi::{c_char, c_int, c_void, CString};

/// FMI 3 through the C exports: a null instance, a wrong token, misuse, no panic.
#[test]
fn fmi3_c_exports_answer_misuse_with_statuses() {
    unsafe extern "C" fn logger(
        _env: *mut c_void,
        _s: c_int,
        _c: *const c_char,
        _m: *const c_char,
    ) {
    }
    let dir = resources("c3", "");
    let token = CString::new(token_of(&dir)).unwrap();
    let path = CString::new(format!("{}/", dir.display())).unwrap();
    let name = CString::new("c").unwrap();
    // SAFETY: every pointer passed is null where the export must refuse it, or points to a live local or C
    // string of the length passed; the instance and state handles are ones these exports returned.
    unsafe {
        assert_eq!(
            fmi3DoStep(
                std::ptr::null_mut(),
                0.0,
                0.1,
                0,
                std::ptr::null_mut(),
                std::ptr::null_mut(),
                std::ptr::null_mut(),
                std::ptr::null_mut()
            ),
            3
        );
        let bad = CString::new("{bad}").unwrap();
        let inst = |tok: &CString, log: Option<Fmi3LogMessage>| {
            fmi3InstantiateCoSimulation(
                name.as_ptr(),
                tok.as_ptr(),
                path.as_ptr(),
                0,
                0,
                0,
                0,
                std::ptr::null(),
                0,
                std::ptr::null_mut(),
                log,
                None,
            )
        };
        assert!(inst(&bad, Some(logger)).is_null());
        assert!(fmi3InstantiateCoSimulation(
            std::ptr::null(),
            token.as_ptr(),
            path.as_ptr(),
            0,
            0,
            0,
            0,
            std::ptr::null(),
            0,
            std::ptr::null_mut(),
            Some(logger),
            None
        )
        .is_null());
        let c = inst(&token, Some(logger));
        assert!(!c.is_null());
        let (mut e, mut t, mut r, mut l) = (0u8, 0u8, 0u8, 0.0f64);
        assert_eq!(
            fmi3DoStep(c, 0.0, 0.1, 0, &mut e, &mut t, &mut r, &mut l),
            3
        );
        assert_eq!(fmi3EnterEventMode(c), 3);
        assert_eq!(fmi3EnterInitializationMode(c, 0, 0.0, 0.0, 0, 0.0), 0);
        assert_eq!(fmi3ExitInitializationMode(c), 0);
        let vr = [VR_PROBE0, 4242];
        let mut out = [0.0; 2];
        assert_eq!(fmi3GetFloat64(c, vr.as_ptr(), 2, out.as_mut_ptr(), 2), 3);
        assert_eq!(
            fmi3GetFloat64(c, vr.as_ptr(), 1, out.as_mut_ptr(), 2),
            3,
            "nValues checked"
        );
        assert_eq!(
            fmi3GetFloat64(c, vr.as_ptr(), 1, std::ptr::null_mut(), 1),
            3
        );
        assert_eq!(fmi3GetFloat64(c, vr.as_ptr(), 1, out.as_mut_ptr(), 1), 0);
        assert_eq!(
            fmi3DoStep(c, 0.0, 0.02, 0, &mut e, &mut t, &mut r, &mut l),
            0
        );
        assert_eq!((t, r, l), (0, 0, 0.02));
        let mut state: *mut c_void = std::ptr::null_mut();
        assert_eq!(fmi3GetFMUState(c, &mut state), 0);
        let mut size = 0usize;
        assert_eq!(fmi3SerializedFMUStateSize(c, state, &mut size), 0);
        let mut buf = vec![0u8; size];
        assert_eq!(
            fmi3SerializeFMUState(c, state, buf.as_mut_ptr(), size - 1),
            3
        );
        assert_eq!(fmi3SerializeFMUState(c, state, buf.as_mut_ptr(), size), 0);
        assert_eq!(fmi3FreeFMUState(c, &mut state), 0);
        assert!(state.is_null());
        assert_eq!(fmi3Terminate(c), 0);
        fmi3FreeInstance(c);
    }
}
