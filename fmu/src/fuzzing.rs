//! The FMI fuzz target's body: random call sequences with random values through the exported C functions of
//! FMI 2 and FMI 3 (instantiate with good and bad arguments, setup, enter/exit initialisation, doStep with random
//! sizes, get/set of every type including NaN and infinities, get/set/serialise/deserialise state with random
//! bytes, reset, terminate, free). `fuzz/fuzz_targets/fmi.rs` wraps it for libFuzzer; the unit test below runs the
//! committed corpus (`fuzz/corpus/fmi/`) and deterministic random sequences on stable.
//!
//! A panic inside an export is caught there (no panic crosses the C boundary) and answered with an error status,
//! so the harness counts panics on its own thread with a panic hook and fails if any happened: a caught panic is
//! still a bug. Values that would only make a run long, not wrong, are bounded (steps ≤ 5 ms, about ten time
//! steps of the fuzz scene; `dx_m` ≥ 0.02 m; `output_interval_s` ≥ 1 ms unless non-finite, zero or negative) so
//! that one input takes milliseconds.

use crate::c_api::fmi2::*;
use crate::c_api::fmi3::*;
use crate::model::{Snapshot, RESOURCE_SCENE};
use crate::vars::*;
use std::cell::Cell;
use std::ffi::{c_char, c_int, c_void, CString};
use std::path::PathBuf;
use std::sync::OnceLock;

/// The scene the fuzzer instantiates: the FMU scene's probes in a tank small enough that a step takes microseconds.
const TINY_SCENE: &str = r#"
[run]
end_time_s = 1.0
output_interval_s = 0.01
[sph]
dx_m = 0.02
[tank]
length_m = 0.55
height_m = 0.2
[paddle]
x_rest_m = 0.15
height_m = 0.2
[paddle.motion]
method = "external"
max_travel_m = 0.05
max_speed_m_s = 0.3
brake_s = 0.2
[[fluid]]
x_m = 0.15
width_m = 0.4
height_m = 0.08
[[probes]]
name = "eta_a"
kind = "surface_elevation"
x_m = 0.3
[[probes]]
name = "eta_b"
kind = "surface_elevation"
x_m = 0.4
[[probes]]
name = "p_bed"
kind = "pressure"
x_m = 0.3
y_m = 0.0
[[probes]]
name = "force_right_wall"
kind = "wall_force"
wall = "right"
[[probes]]
name = "runup_right_wall"
kind = "runup"
[[probes]]
name = "force_paddle"
kind = "paddle_force"
"#;

struct Fixture {
    dir: PathBuf,
    token: CString,
    path: CString,
    uri: CString,
}

fn fixture() -> &'static Fixture {
    static F: OnceLock<Fixture> = OnceLock::new();
    F.get_or_init(|| {
        // One directory for every run (a directory per process was left behind by each libFuzzer run); the
        // scene goes in under a temporary name and is renamed, so that concurrent runs never read half a file.
        let dir = std::env::temp_dir().join("sphflume-fmi-fuzz");
        std::fs::create_dir_all(&dir).expect("a temporary directory");
        let part = dir.join(format!("{RESOURCE_SCENE}.{}", std::process::id()));
        std::fs::write(&part, TINY_SCENE).expect("the fuzz scene is written");
        std::fs::rename(&part, dir.join(RESOURCE_SCENE)).expect("the fuzz scene is renamed");
        let token = crate::model::Model::new(&dir)
            .expect("the fuzz scene loads")
            .token;
        // Panics on this thread are counted, caught or not.
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            PANICS.with(|p| p.set(p.get() + 1));
            previous(info);
        }));
        Fixture {
            path: CString::new(format!("{}/", dir.display())).unwrap(),
            uri: CString::new(format!("file://{}", dir.display())).unwrap(),
            token: CString::new(token).unwrap(),
            dir,
        }
    })
}

thread_local! {
    static PANICS: Cell<u64> = const { Cell::new(0) };
}

unsafe extern "C" fn log3(_: *mut c_void, _: c_int, _: *const c_char, _: *const c_char) {}

/// The FMI 2 logger is C-variadic; a function taking the fixed arguments and one string is called the same way
/// on x86_64 System V (the ABI this FMU is built for), which is what the harness relies on.
unsafe extern "C" fn log2_fixed(
    _: *mut c_void,
    _: *const c_char,
    _: c_int,
    _: *const c_char,
    _: *const c_char,
    _: *const c_char,
) {
}

fn log2() -> Fmi2Logger {
    // SAFETY: see `log2_fixed`.
    unsafe {
        std::mem::transmute::<
            unsafe extern "C" fn(
                *mut c_void,
                *const c_char,
                c_int,
                *const c_char,
                *const c_char,
                *const c_char,
            ),
            Fmi2Logger,
        >(log2_fixed)
    }
}

/// Bytes read as a stream of choices; zeros once they run out.
struct Bytes<'a>(&'a [u8]);
impl Bytes<'_> {
    fn u8(&mut self) -> u8 {
        match self.0.split_first() {
            Some((&b, rest)) => {
                self.0 = rest;
                b
            }
            None => 0,
        }
    }
    fn u64(&mut self) -> u64 {
        (0..8).fold(0u64, |a, _| (a << 8) | self.u8() as u64)
    }
    fn done(&self) -> bool {
        self.0.is_empty()
    }
    /// A real: often an edge value, else a raw bit pattern or a small number.
    fn real(&mut self) -> f64 {
        match self.u8() % 12 {
            0 => f64::NAN,
            1 => f64::INFINITY,
            2 => f64::NEG_INFINITY,
            3 => 0.0,
            4 => -0.0,
            5 => f64::MAX,
            6 => f64::MIN_POSITIVE,
            7 => 1e-300,
            8 => f64::from_bits(self.u64()),
            _ => (self.u8() as f64 - 128.0) * 1e-3,
        }
    }
    fn vr(&mut self) -> u32 {
        const VRS: &[u32] = &[
            VR_TIME,
            VR_SCENE,
            VR_SCENE_OVERRIDES,
            VR_DX,
            VR_OUTPUT_INTERVAL,
            VR_PADDLE_POSITION,
            VR_PADDLE_VELOCITY,
            VR_PADDLE_POSITION_ACTUAL,
            VR_PADDLE_VELOCITY_ACTUAL,
            VR_STATUS,
            VR_REJECTED_COMMANDS,
            VR_PROBE0,
            VR_PROBE0 + 5,
            VR_PROBE0 + 6,
            VR_GAUGES,
            VR_THREADS,
            // Unknown ones.
            8,
            u32::MAX,
        ];
        VRS[self.u8() as usize % VRS.len()]
    }
    fn string(&mut self) -> CString {
        const STRINGS: &[&str] = &[
            "",
            "sph.dx_m=0.04",
            "sph.dx_m=oops",
            "run.output_interval_s=0.02",
            "sponge.x_start_m=0.3;sponge.x_end_m=0.5;sponge.strength_per_s=5",
            "fluid.0.height_m=0.5",
            "no_such=1",
            "/nonexistent/scene.toml",
            "[[[",
        ];
        let i = self.u8() as usize;
        if i < 200 {
            CString::new(STRINGS[i % STRINGS.len()]).unwrap()
        } else {
            let n = self.u8() as usize % 24;
            let v: Vec<u8> = (0..n).map(|_| self.u8().max(1)).collect();
            CString::new(v).unwrap()
        }
    }
}

/// Bound a value that would only make a run long (see the module doc), keeping every edge value.
fn bounded(vr: u32, v: f64) -> f64 {
    let long = |min: f64| v.is_finite() && v > 0.0 && v < min;
    match vr {
        VR_DX if long(0.02) => 0.02,
        VR_OUTPUT_INTERVAL if long(1e-3) => 1e-3,
        _ => v,
    }
}

/// The longest communication step a sequence takes (s): the fuzz scene's time step is about 0.4 ms, and what a
/// step exercises (substeps, output grid, paddle limits) is there after a few of them.
const MAX_STEP_S: f64 = 0.005;

fn step_size(b: &mut Bytes) -> f64 {
    match b.u8() % 8 {
        0 => b.real().min(MAX_STEP_S),
        1 => f64::NAN,
        2 => f64::INFINITY,
        _ => (b.u8() as f64 + 1.0) * MAX_STEP_S / 256.0,
    }
}

/// One instance of either version with its state handles.
struct Fmi {
    version: u8,
    c: *mut c_void,
    states: Vec<*mut c_void>,
    time: f64,
}

impl Fmi {
    unsafe fn free(&mut self) {
        for s in self.states.iter_mut() {
            let r = match self.version {
                2 => fmi2FreeFMUstate(self.c, s),
                _ => fmi3FreeFMUState(self.c, s),
            };
            if !s.is_null() {
                // Refused in this phase: the harness frees it itself, so that only real leaks are reported.
                let _ = r;
                drop(Box::from_raw(*s as *mut Snapshot));
            }
        }
        self.states.clear();
        match self.version {
            2 => fmi2FreeInstance(self.c),
            _ => fmi3FreeInstance(self.c),
        }
        self.c = std::ptr::null_mut();
    }
}

/// Run one call sequence described by `data`. Panics (fails the input) if any export panicked.
pub fn fmi(data: &[u8]) {
    let fx = fixture();
    let before = PANICS.with(|p| p.get());
    // SAFETY: every pointer passed is valid for the length passed, or null with a zero length, or deliberately
    // null where the standard allows the FMU to be handed one; state handles are ones this FMU returned.
    unsafe { sequence(fx, &mut Bytes(data)) };
    let after = PANICS.with(|p| p.get());
    assert_eq!(
        before, after,
        "an FMI export panicked (caught at the boundary)"
    );
}

unsafe fn sequence(fx: &Fixture, b: &mut Bytes) {
    let mut inst: Option<Fmi> = None;
    let name = c"fuzz";
    let bad_token = c"{00000000-bad}";
    let mut ops = 0;
    while !b.done() && ops < 64 {
        ops += 1;
        let op = b.u8();
        let Some(f) = inst.as_mut() else {
            // Instantiate: mostly with good arguments.
            let version = if op & 1 == 0 { 2 } else { 3 };
            let flaw = b.u8() % 8;
            let token = if flaw == 1 {
                bad_token
            } else {
                fx.token.as_c_str()
            };
            let name_p = if flaw == 2 {
                std::ptr::null()
            } else {
                name.as_ptr()
            };
            let c = if version == 2 {
                let callbacks = Fmi2CallbackFunctions {
                    logger: if flaw == 3 { None } else { Some(log2()) },
                    allocate_memory: None,
                    free_memory: None,
                    step_finished: None,
                    component_environment: std::ptr::null_mut(),
                };
                let location = if flaw == 4 {
                    c"file:///nonexistent"
                } else {
                    fx.uri.as_c_str()
                };
                fmi2Instantiate(
                    name_p,
                    if flaw == 5 { 0 } else { 1 },
                    token.as_ptr(),
                    location.as_ptr(),
                    if flaw == 6 {
                        std::ptr::null()
                    } else {
                        &callbacks
                    },
                    0,
                    (b.u8() & 1) as c_int,
                )
            } else {
                let path = if flaw == 4 {
                    c"/nonexistent/"
                } else {
                    fx.path.as_c_str()
                };
                fmi3InstantiateCoSimulation(
                    name_p,
                    token.as_ptr(),
                    path.as_ptr(),
                    0,
                    b.u8() & 1,
                    if flaw == 5 { 1 } else { 0 },
                    b.u8() & 1,
                    std::ptr::null(),
                    0,
                    std::ptr::null_mut(),
                    if flaw == 3 { None } else { Some(log3) },
                    None,
                )
            };
            if !c.is_null() {
                inst = Some(Fmi {
                    version,
                    c,
                    states: Vec::new(),
                    time: 0.0,
                });
            }
            continue;
        };
        let c = f.c;
        let v2 = f.version == 2;
        match op % 16 {
            0 => {
                let t = if b.u8() & 1 == 0 { 0.0 } else { b.real() };
                if v2 {
                    fmi2SetupExperiment(c, 0, 0.0, t, 0, 0.0);
                } else {
                    fmi3EnterInitializationMode(c, 0, 0.0, t, 0, 0.0);
                }
            }
            1 => {
                if v2 {
                    fmi2EnterInitializationMode(c);
                } else {
                    fmi3EnterInitializationMode(c, 0, 0.0, 0.0, b.u8() as u8 & 1, 1.0);
                }
            }
            2 => {
                if v2 {
                    fmi2ExitInitializationMode(c);
                } else {
                    fmi3ExitInitializationMode(c);
                }
            }
            3 | 4 | 5 => {
                let h = step_size(b);
                let t = if b.u8() % 8 == 0 { b.real() } else { f.time };
                let s = if v2 {
                    fmi2DoStep(c, t, h, 1)
                } else {
                    let (mut ev, mut term, mut early, mut last) = (0u8, 0u8, 0u8, 0.0f64);
                    let s = fmi3DoStep(c, t, h, 1, &mut ev, &mut term, &mut early, &mut last);
                    assert!(last.is_finite(), "lastSuccessfulTime {last}");
                    s
                };
                if s == 0 || s == 1 {
                    f.time = t + h;
                }
            }
            6 | 7 => {
                let n = 1 + b.u8() as usize % 4;
                let vrs: Vec<u32> = (0..n).map(|_| b.vr()).collect();
                let vals: Vec<f64> = vrs.iter().map(|&vr| bounded(vr, b.real())).collect();
                if v2 {
                    fmi2SetReal(c, vrs.as_ptr(), n, vals.as_ptr());
                } else {
                    fmi3SetFloat64(c, vrs.as_ptr(), n, vals.as_ptr(), n);
                }
            }
            8 => {
                let n = 1 + b.u8() as usize % 4;
                let vrs: Vec<u32> = (0..n).map(|_| b.vr()).collect();
                let mut vals = vec![0.0f64; n + 2];
                let s = if v2 {
                    fmi2GetReal(c, vrs.as_ptr(), n, vals.as_mut_ptr())
                } else {
                    fmi3GetFloat64(c, vrs.as_ptr(), n, vals.as_mut_ptr(), n + 2)
                };
                if s == 0 {
                    for (vr, v) in vrs.iter().zip(&vals) {
                        assert!(v.is_finite(), "output {vr} = {v}");
                    }
                }
            }
            9 => {
                let vr = if b.u8() & 1 == 0 {
                    VR_SCENE_OVERRIDES
                } else {
                    b.vr()
                };
                let s = b.string();
                let p = s.as_ptr();
                if v2 {
                    fmi2SetString(c, &vr, 1, &p);
                } else {
                    fmi3SetString(c, &vr, 1, &p, 1);
                }
            }
            10 => {
                let mut s: *mut c_void = std::ptr::null_mut();
                let r = if v2 {
                    fmi2GetFMUstate(c, &mut s)
                } else {
                    fmi3GetFMUState(c, &mut s)
                };
                if r == 0 && !s.is_null() {
                    f.states.push(s);
                }
            }
            11 if !f.states.is_empty() => {
                let s = f.states[b.u8() as usize % f.states.len()];
                if v2 {
                    fmi2SetFMUstate(c, s);
                } else {
                    fmi3SetFMUState(c, s);
                }
            }
            12 => {
                // Serialise a held state, perhaps damage the bytes, and deserialise them.
                let mut bytes = match f.states.first() {
                    Some(&s) => {
                        let mut size = 0usize;
                        let r = if v2 {
                            fmi2SerializedFMUstateSize(c, s, &mut size)
                        } else {
                            fmi3SerializedFMUStateSize(c, s, &mut size)
                        };
                        let mut v = vec![0u8; if r == 0 { size.min(1 << 24) } else { 16 }];
                        if v2 {
                            fmi2SerializeFMUstate(c, s, v.as_mut_ptr(), v.len());
                        } else {
                            fmi3SerializeFMUState(c, s, v.as_mut_ptr(), v.len());
                        }
                        v
                    }
                    None => Vec::new(),
                };
                match b.u8() % 4 {
                    0 => {}
                    1 if !bytes.is_empty() => {
                        let i = b.u64() as usize % bytes.len();
                        bytes[i] ^= b.u8().max(1);
                    }
                    2 => bytes.truncate(b.u64() as usize % (bytes.len() + 1)),
                    _ => bytes = (0..b.u8()).map(|_| b.u8()).collect(),
                }
                let mut s: *mut c_void = std::ptr::null_mut();
                let r = if v2 {
                    fmi2DeSerializeFMUstate(c, bytes.as_ptr(), bytes.len(), &mut s)
                } else {
                    fmi3DeserializeFMUState(c, bytes.as_ptr(), bytes.len(), &mut s)
                };
                if !s.is_null() {
                    let _ = r;
                    f.states.push(s);
                }
            }
            13 => {
                if v2 {
                    fmi2Reset(c);
                } else {
                    fmi3Reset(c);
                }
                f.time = 0.0;
            }
            14 => {
                if v2 {
                    fmi2Terminate(c);
                } else {
                    fmi3Terminate(c);
                }
            }
            _ => {
                if b.u8() % 4 == 0 {
                    f.free();
                    inst = None;
                } else if v2 {
                    let mut t = 0.0;
                    let mut term = 0;
                    fmi2GetRealStatus(c, 2, &mut t);
                    fmi2GetBooleanStatus(c, 3, &mut term);
                    // Null instances are refused, never followed.
                    fmi2DoStep(std::ptr::null_mut(), 0.0, 0.01, 1);
                    fmi2GetRealStatus(c, b.u8() as c_int, std::ptr::null_mut());
                }
            }
        }
    }
    if let Some(mut f) = inst {
        f.free();
    }
    let _ = &fx.dir;
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The short run: the committed corpus, then deterministic random sequences.
    #[test]
    fn fuzz_fmi_corpus_and_random_sequences_never_panic() {
        let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../fuzz/corpus/fmi");
        let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
            .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "bin"))
            .collect();
        files.sort();
        assert!(files.len() >= 3, "{} corpus files", files.len());
        for p in &files {
            fmi(&std::fs::read(p).unwrap());
        }
        let mut x = 0x5eed_u64;
        let mut next = || {
            x = x.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = x;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            z ^ (z >> 31)
        };
        let corpus: Vec<Vec<u8>> = files.iter().map(|p| std::fs::read(p).unwrap()).collect();
        for k in 0..1500 {
            let input: Vec<u8> = if k % 2 == 0 {
                // A corpus sequence with some bytes changed.
                let mut v = corpus[next() as usize % corpus.len()].clone();
                for _ in 0..1 + next() % 6 {
                    if !v.is_empty() {
                        let i = next() as usize % v.len();
                        v[i] = next() as u8;
                    }
                }
                v
            } else {
                (0..next() % 160).map(|_| next() as u8).collect()
            };
            fmi(&input);
        }
    }
}
