//! Tests of the FMI layer through the instance methods and, for FMI 3, through the C exports themselves.

use crate::layer::{Instance, Logger, Phase, Status};
use crate::model::RESOURCE_SCENE;
use crate::vars::{self, *};
use std::path::{Path, PathBuf};

fn manifest() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A resources directory holding the default FMU scene (coarsened further for speed).
fn resources(tag: &str, extra: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sphflume-fmu-test-{}-{tag}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let text =
        std::fs::read_to_string(manifest().join("../examples/scenes/fmu_flume.toml")).unwrap();
    std::fs::write(dir.join(RESOURCE_SCENE), format!("{text}\n{extra}")).unwrap();
    dir
}

fn token_of(dir: &Path) -> String {
    crate::model::Model::new(dir).unwrap().token
}

fn instance(version: u8, dir: &Path) -> Instance {
    Instance::new(
        version,
        "test",
        dir,
        &token_of(dir),
        Logger::Capture(Vec::new()),
    )
    .unwrap()
}

fn messages(i: &Instance) -> Vec<String> {
    match &i.logger {
        Logger::Capture(v) => v.iter().map(|(_, m)| m.clone()).collect(),
        _ => Vec::new(),
    }
}

fn initialise(i: &mut Instance) {
    assert_eq!(i.setup_experiment("setup", 0.0), Status::Ok);
    assert_eq!(i.enter_initialization("enter", None), Status::Ok);
    assert_eq!(
        i.exit_initialization("exit"),
        Status::Ok,
        "{:?}",
        messages(i)
    );
    assert_eq!(i.phase, Phase::Stepping);
}

#[test]
fn the_table_has_unique_value_references_and_units_and_the_token_follows_it() {
    let dir = resources("table", "");
    let m = crate::model::Model::new(&dir).unwrap();
    let mut vrs: Vec<u32> = m.vars.iter().map(|v| v.vr).collect();
    vrs.sort();
    vrs.dedup();
    assert_eq!(vrs.len(), m.vars.len());
    for v in &m.vars {
        if v.ty == Type::Real && v.causality != Causality::Parameter {
            assert!(v.unit.is_some(), "{} has no unit", v.name);
        }
        if let Some(u) = v.unit {
            assert!(UNITS.iter().any(|(n, _)| *n == u), "unit {u} undefined");
        }
    }
    let outputs: Vec<&str> = m
        .vars
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .map(|v| v.name.as_str())
        .collect();
    assert_eq!(
        outputs,
        [
            "eta_1m",
            "eta_1_5m",
            "p_bed_1m",
            "force_right_wall",
            "runup_right_wall",
            "force_paddle",
            "paddle_position_actual",
            "paddle_velocity_actual",
            "status",
            "rejected_commands",
            "gauges"
        ]
    );
    // Another probe list is another FMU.
    let other = resources(
        "table2",
        "[[probes]]\nname = \"eta_x\"\nkind = \"surface_elevation\"\nx_m = 1.3\n",
    );
    assert_ne!(token_of(&other), m.token);
    // Both descriptions carry the token; FMI 2 leaves out FMI 3's time and gauges array.
    let scene = sphflume::scene::Scene::load(&dir.join(RESOURCE_SCENE), &[]).unwrap();
    let d2 = crate::description::fmi2(&scene, &m.vars, &m.token);
    let d3 = crate::description::fmi3(&scene, &m.vars, &m.token);
    assert!(d2.contains(&format!("guid=\"{}\"", m.token)) && !d2.contains("\"gauges\""));
    assert!(d3.contains(&format!("instantiationToken=\"{}\"", m.token)));
    assert!(d3.contains("<Dimension start=\"2\"/>"));
}

#[test]
fn instantiation_checks_the_token_and_the_resources() {
    let dir = resources("token", "");
    let e = Instance::new(2, "x", &dir, "{wrong}", Logger::None)
        .err()
        .unwrap();
    assert!(e.contains("does not match"), "{e}");
    let e = Instance::new(
        3,
        "x",
        Path::new("/nonexistent/resources"),
        "t",
        Logger::None,
    )
    .err()
    .unwrap();
    assert!(e.contains("cannot read"), "{e}");
}

#[test]
fn calls_out_of_order_are_refused_and_change_nothing() {
    let dir = resources("order", "");
    for version in [2u8, 3] {
        let mut i = instance(version, &dir);
        // doStep, getReal, terminate before initialisation.
        assert_eq!(i.do_step("doStep", 0.0, 0.01).0, Status::Error);
        assert_eq!(i.get_reals("getReal", &[VR_PROBE0]).0, Status::Error);
        assert_eq!(i.terminate("terminate"), Status::Error);
        assert_eq!(i.exit_initialization("exit"), Status::Error);
        assert_eq!(
            i.phase,
            Phase::Instantiated,
            "a refused call leaves the phase"
        );
        assert!(messages(&i)
            .iter()
            .any(|m| m.contains("doStep: not allowed in phase Instantiated")));
        initialise(&mut i);
        assert_eq!(i.enter_initialization("enter", None), Status::Error);
        // A wrong communication point, a non-positive step.
        assert_eq!(i.do_step("doStep", 0.5, 0.01).0, Status::Error);
        assert!(i
            .last_message
            .as_ref()
            .unwrap()
            .contains("but the FMU is at 0 s"));
        assert_eq!(i.phase, Phase::Stepping, "a refused doStep changes nothing");
        assert_eq!(i.do_step("doStep", 0.0, 0.0).0, Status::Error);
        assert_eq!(i.do_step("doStep", 0.0, f64::NAN).0, Status::Error);
        assert_eq!(i.model.time(), 0.0);
        // Reset goes back to Instantiated from anywhere.
        assert_eq!(i.reset("reset"), Status::Ok);
        assert_eq!(i.phase, Phase::Instantiated);
        initialise(&mut i);
        // Unknown value references, wrong types, NaN input, outputs and fixed parameters: refused, phase kept.
        assert_eq!(i.get_reals("getReal", &[9999]).0, Status::Error);
        assert_eq!(i.get_reals("getReal", &[VR_STATUS]).0, Status::Error);
        assert_eq!(
            i.set_reals("setReal", &[VR_PADDLE_POSITION], &[f64::NAN]),
            Status::Error
        );
        assert!(i
            .last_message
            .as_ref()
            .unwrap()
            .contains("not a finite number"));
        assert_eq!(i.set_reals("setReal", &[VR_PROBE0], &[1.0]), Status::Error);
        assert_eq!(i.set_reals("setReal", &[VR_DX], &[0.02]), Status::Error);
        assert!(i.last_message.as_ref().unwrap().contains("fixed parameter"));
        assert_eq!(
            i.get_reals("getReal", &[VR_PADDLE_POSITION]).1,
            [0.0],
            "NaN not applied"
        );
        assert_eq!(i.phase, Phase::Stepping);
        let gauges = i.get_reals("getReal", &[VR_GAUGES]);
        if version == 2 {
            assert_eq!(gauges.0, Status::Error, "FMI 2 has no arrays");
        } else {
            assert_eq!((gauges.0, gauges.1.len()), (Status::Ok, 2));
        }
        assert_eq!(i.do_step("doStep", 0.0, 0.01).0, Status::Ok);
        assert_eq!(i.terminate("terminate"), Status::Ok);
        assert_eq!(i.do_step("doStep", 0.01, 0.01).0, Status::Error);
        assert_eq!(i.phase, Phase::Terminated);
    }
}

#[test]
fn a_rejected_command_is_a_warning_with_a_status_output() {
    let dir = resources("reject", "");
    let mut i = instance(2, &dir);
    initialise(&mut i);
    // 0.05 m in 0.01 s is 5 m/s, over the scene's 0.6 m/s limit.
    assert_eq!(
        i.set_reals("setReal", &[VR_PADDLE_POSITION], &[0.05]),
        Status::Ok
    );
    assert_eq!(i.do_step("doStep", 0.0, 0.01).0, Status::Warning);
    assert!(
        i.last_message.as_ref().unwrap().contains("rejected"),
        "{:?}",
        i.last_message
    );
    assert_eq!(
        i.get_integers("getInteger", &[VR_STATUS, VR_REJECTED_COMMANDS])
            .1,
        [1, 1]
    );
    assert_eq!(
        i.get_reals("getReal", &[VR_PADDLE_POSITION_ACTUAL]).1,
        [0.0]
    );
    // A reachable target: accepted, status back to 0, and the paddle is exactly there at the step's end.
    assert_eq!(
        i.set_reals(
            "setReal",
            &[VR_PADDLE_POSITION, VR_PADDLE_VELOCITY],
            &[0.002, 0.1]
        ),
        Status::Ok
    );
    assert_eq!(i.do_step("doStep", 0.01, 0.02).0, Status::Ok);
    assert_eq!(
        i.get_integers("getInteger", &[VR_STATUS, VR_REJECTED_COMMANDS])
            .1,
        [0, 1]
    );
    let p = i
        .get_reals(
            "getReal",
            &[VR_PADDLE_POSITION_ACTUAL, VR_PADDLE_VELOCITY_ACTUAL],
        )
        .1;
    assert!(
        (p[0] - 0.002).abs() < 1e-12 && (p[1] - 0.1).abs() < 1e-12,
        "{p:?}"
    );
}

#[test]
fn input_derivatives_extrapolate_the_target_to_the_end_of_the_step() {
    let dir = resources("deriv", "");
    let mut i = instance(2, &dir);
    initialise(&mut i);
    assert_eq!(
        i.set_reals("setReal", &[VR_PADDLE_POSITION], &[0.0]),
        Status::Ok
    );
    assert_eq!(
        i.set_input_derivatives(
            "der",
            &[VR_PADDLE_POSITION, VR_PADDLE_VELOCITY],
            &[1, 1],
            &[0.1, 2.0]
        ),
        Status::Ok
    );
    assert_eq!(i.do_step("doStep", 0.0, 0.02).0, Status::Ok);
    let p = i
        .get_reals(
            "getReal",
            &[VR_PADDLE_POSITION_ACTUAL, VR_PADDLE_VELOCITY_ACTUAL],
        )
        .1;
    assert!(
        (p[0] - 0.002).abs() < 1e-12 && (p[1] - 0.04).abs() < 1e-12,
        "{p:?}"
    );
    // Cleared after the step: the next target is the held input again.
    assert_eq!(
        i.set_reals(
            "setReal",
            &[VR_PADDLE_POSITION, VR_PADDLE_VELOCITY],
            &[0.003, 0.0]
        ),
        Status::Ok
    );
    assert_eq!(i.do_step("doStep", 0.02, 0.02).0, Status::Ok);
    let p = i.get_reals("getReal", &[VR_PADDLE_POSITION_ACTUAL]).1;
    assert!((p[0] - 0.003).abs() < 1e-12, "{p:?}");
    assert_eq!(
        i.set_input_derivatives("der", &[VR_PROBE0], &[1], &[0.0]),
        Status::Error
    );
    assert_eq!(
        i.set_input_derivatives("der", &[VR_PADDLE_POSITION], &[2], &[0.0]),
        Status::Warning
    );
}

fn drive(i: &mut Instance, from: usize, to: usize, h: f64) -> Vec<Vec<f64>> {
    let vrs: Vec<u32> = i
        .model
        .vars
        .iter()
        .filter(|v| {
            v.causality == Causality::Output && v.ty == Type::Real && v.versions == Versions::Both
        })
        .map(|v| v.vr)
        .collect();
    let mut rows = Vec::new();
    for k in from..to {
        let t = k as f64 * h;
        let x = 0.01 * (1.0 - (4.0 * t).cos());
        let u = 0.04 * (4.0 * t).sin();
        assert_eq!(
            i.set_reals("set", &[VR_PADDLE_POSITION, VR_PADDLE_VELOCITY], &[x, u]),
            Status::Ok
        );
        assert_eq!(
            i.do_step("doStep", t, h).0,
            Status::Ok,
            "{:?}",
            i.last_message
        );
        rows.push(i.get_reals("get", &vrs).1);
    }
    rows
}

#[test]
fn a_restored_state_continues_bit_identically_in_both_versions() {
    let dir = resources("state", "");
    for version in [2u8, 3] {
        let mut a = instance(version, &dir);
        initialise(&mut a);
        drive(&mut a, 0, 10, 0.01);
        let snap = a.get_fmu_state("get").unwrap();
        let bytes = crate::model::Model::serialize(&snap);
        let rest_a = drive(&mut a, 10, 25, 0.01);
        // In place (SetFMUState on the same instance).
        assert_eq!(a.set_fmu_state("set", &snap), Status::Ok);
        let again = drive(&mut a, 10, 25, 0.01);
        // Serialised and restored into a fresh instance.
        let mut b = instance(version, &dir);
        initialise(&mut b);
        let snap_b = b.deserialize_fmu_state("de", &bytes).unwrap();
        assert_eq!(b.set_fmu_state("set", &snap_b), Status::Ok);
        let rest_b = drive(&mut b, 10, 25, 0.01);
        let bits = |r: &Vec<Vec<f64>>| {
            r.iter()
                .flatten()
                .map(|x| x.to_bits())
                .collect::<Vec<u64>>()
        };
        assert_eq!(bits(&rest_a), bits(&again));
        assert_eq!(bits(&rest_a), bits(&rest_b));
        assert!(rest_a.iter().flatten().all(|x| x.is_finite()));
        // Garbage is refused and leaves the instance as it was.
        assert!(b.deserialize_fmu_state("de", b"not a state").is_err());
        assert_eq!(b.phase, Phase::Stepping);
    }
}

#[test]
fn a_reset_instance_runs_as_a_fresh_one_even_with_its_resources_gone() {
    let bits = |r: &Vec<Vec<f64>>| {
        r.iter()
            .flatten()
            .map(|x| x.to_bits())
            .collect::<Vec<u64>>()
    };
    for version in [2u8, 3] {
        let dir = resources(&format!("reset{version}"), "");
        let mut fresh = instance(version, &dir);
        initialise(&mut fresh);
        let expected = drive(&mut fresh, 0, 8, 0.01);
        // Change a parameter and step away from the start, then reset: the parameter and the flume go back
        // to the packaged ones. The resources are removed first: a reset does not read them again.
        let mut i = instance(version, &dir);
        assert_eq!(
            i.set_reals("set", &[VR_OUTPUT_INTERVAL], &[0.02]),
            Status::Ok
        );
        initialise(&mut i);
        drive(&mut i, 0, 3, 0.01);
        std::fs::remove_dir_all(&dir).unwrap();
        assert_eq!(i.reset("reset"), Status::Ok, "{:?}", i.last_message);
        initialise(&mut i);
        assert_eq!(i.get_reals("get", &[VR_OUTPUT_INTERVAL]).1, [0.0]);
        assert_eq!(bits(&drive(&mut i, 0, 8, 0.01)), bits(&expected));
    }
}

#[test]
fn a_blow_up_is_a_discard_with_the_last_successful_time() {
    // A fixed time step far beyond stability: the flume blows up within the first steps.
    let dir = resources("blowup", "");
    let mut i = instance(3, &dir);
    i.early_return_allowed = true;
    assert_eq!(
        i.set_strings(
            "set",
            &[VR_SCENE_OVERRIDES],
            &["sph.time_step={method=\"fixed\",dt_s=0.004}".into()]
        ),
        Status::Ok
    );
    assert_eq!(
        i.set_reals("set", &[VR_OUTPUT_INTERVAL], &[0.01]),
        Status::Ok
    );
    initialise(&mut i);
    let mut last = (Status::Ok, Default::default());
    let mut k = 0;
    while last.0 == Status::Ok && k < 200 {
        last = i.do_step("doStep", k as f64 * 0.05, 0.05);
        k += 1;
    }
    let (status, info) = last;
    assert_eq!(status, Status::Discard, "{:?}", i.last_message);
    assert!(info.terminate && info.early_return);
    let t_fail = (k - 1) as f64 * 0.05;
    assert!(
        info.last_successful_time >= t_fail && info.last_successful_time < t_fail + 0.05,
        "{info:?} {t_fail}"
    );
    // Landed on the output grid inside the step.
    let grid = info.last_successful_time / 0.01;
    assert!((grid - grid.round()).abs() < 1e-9, "{info:?}");
    assert!(i.last_message.as_ref().unwrap().contains("blew up"));
    assert_eq!(
        i.get_integers("get", &[VR_STATUS]).1,
        [vars::status_code::FAILED]
    );
    assert!(i.get_reals("get", &[VR_PROBE0]).1[0].is_finite());
    // Any further step is refused.
    assert_eq!(i.do_step("doStep", i.model.time(), 0.05).0, Status::Error);
}

#[test]
fn a_scene_with_other_probes_is_refused_at_initialisation() {
    let dir = resources("otherscene", "");
    let other = dir.join("other.toml");
    std::fs::write(&other, "[run]\nend_time_s = 1.0\n[tank]\nlength_m = 1.0\nheight_m = 0.3\n[sph]\ndx_m = 0.02\n[[fluid]]\nwidth_m = 1.0\nheight_m = 0.1\n").unwrap();
    let mut i = instance(2, &dir);
    assert_eq!(
        i.set_strings("set", &[VR_SCENE], &[other.display().to_string()]),
        Status::Ok
    );
    assert_eq!(i.enter_initialization("enter", None), Status::Ok);
    assert_eq!(i.exit_initialization("exit"), Status::Error);
    assert!(
        i.last_message
            .as_ref()
            .unwrap()
            .contains("package-fmu --scene"),
        "{:?}",
        i.last_message
    );
    assert_eq!(i.phase, Phase::Error);
    // A resolution override is fine.
    let mut j = instance(2, &dir);
    assert_eq!(j.set_reals("set", &[VR_DX], &[0.008]), Status::Ok);
    initialise(&mut j);
    assert_eq!(j.model.ensure_built().unwrap().scene().params.dx_m, 0.008);
}

/// FMI 3 through the C exports: a null instance, a wrong token, misuse, no panic.
#[test]
fn fmi3_c_exports_answer_misuse_with_statuses() {
    use crate::c_api::fmi3::*;
    use std::ffi::{c_char, c_int, c_void, CString};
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

/// `tests/fmu/sphflume_in.csv` (the fmpy tests' paddle input) is the core's Goring paddle for the scene's
/// solitary wave, H = 0.03 m on d = 0.1 m, sampled every 0.01 s. `SPHFLUME_WRITE_FMU_INPUT=1` rewrites it.
#[test]
fn the_committed_input_file_is_the_cores_goring_stroke() {
    use sphflume::sph::paddle::{Goring, PaddleDrive};
    let path = manifest().join("../tests/fmu/sphflume_in.csv");
    let g = Goring::new(0.03, 0.1, 9.81);
    let rows: Vec<(f64, f64, f64)> = (0..=220)
        .map(|k| {
            let t = k as f64 * 0.01;
            let s = g.at(t);
            (t, s.x_m, s.u_m_s)
        })
        .collect();
    if std::env::var_os("SPHFLUME_WRITE_FMU_INPUT").is_some() {
        let mut text = String::from("\"time\",\"paddle_position\",\"paddle_velocity\"\n");
        for (t, x, u) in &rows {
            text.push_str(&format!("{t},{x:e},{u:e}\n"));
        }
        std::fs::write(&path, text).unwrap();
    }
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let read: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(read.len(), rows.len());
    for (r, (t, x, u)) in read.iter().zip(&rows) {
        assert!(
            (r[0] - t).abs() < 1e-12 && (r[1] - x).abs() < 1e-12 && (r[2] - u).abs() < 1e-12,
            "{r:?}"
        );
    }
}
