//! FMU state and reset: a restored or deserialised state continues bit-identically, and a reset instance runs
//! as a fresh one.

use super::{initialise, instance, resources};
use crate::layer::{Instance, Phase, Status};
use crate::vars::*;

/// Drive the paddle from step `from` to `to` (steps of `h` s) and return the real outputs of both versions
/// after each step.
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

/// The bit patterns of driven outputs, to compare runs exactly.
fn bits(rows: &[Vec<f64>]) -> Vec<u64> {
    rows.iter().flatten().map(|x| x.to_bits()).collect()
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
