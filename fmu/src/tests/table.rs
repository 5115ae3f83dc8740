//! The variable table and the token: unique value references, units, the outputs in order, a token that follows
//! the probes, and an instantiation that checks the token and the resources.

use super::{resources, token_of};
use crate::layer::{Instance, Logger};
use crate::model::RESOURCE_SCENE;
use crate::vars::{Causality, Role, Type};
use std::path::Path;

#[test]
fn the_table_has_unique_value_references_and_units_and_the_token_follows_it() {
    let dir = resources("table", "");
    let m = crate::model::Model::new(&dir).unwrap();
    let mut vrs: Vec<u32> = m.vars.iter().map(|v| v.vr).collect();
    vrs.sort();
    vrs.dedup();
    assert_eq!(vrs.len(), m.vars.len());
    let scene = sphflume::scene::Scene::load(&dir.join(RESOURCE_SCENE), &[]).unwrap();
    for v in &m.vars {
        if v.ty == Type::Real && v.causality != Causality::Parameter {
            assert!(v.unit.is_some(), "{} has no unit", v.name);
        }
        // A probe's unit and description are its own (its kind's, with how it samples), from the core.
        if let Role::Probe(i) = v.role {
            let probe = &scene.probes[i];
            assert_eq!(v.unit, Some(probe.unit()), "{}", v.name);
            assert_eq!(v.description, probe.description(), "{}", v.name);
            assert!(
                v.description.starts_with(&probe.kind.description()),
                "{}",
                v.name
            );
        }
    }
    // The status's counters are numbered below the probes.
    let counters = sphflume::cosim::Status::default().counters().len() as u32;
    assert!(crate::vars::VR_COUNTER0 + counters <= crate::vars::VR_PROBE0);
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
            "lost_particles",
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
    let d2 = crate::description::fmi2(&scene, &m.vars, &m.token, "2026-01-01T00:00:00Z");
    let d3 = crate::description::fmi3(&scene, &m.vars, &m.token, "2026-01-01T00:00:00Z");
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
