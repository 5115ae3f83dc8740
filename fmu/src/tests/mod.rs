//! Tests of the FMI layer through the instance methods and, for FMI 3, through the C exports themselves; the
//! helpers here give each test a resources directory and an instance.

#[allow(unsafe_code)]
mod c_exports;
mod call_order;
mod description;
mod failures;
mod fmu_state;
mod paddle_inputs;
mod table;

use crate::layer::{Instance, Logger, Phase, Status};
use crate::model::RESOURCE_SCENE;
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
