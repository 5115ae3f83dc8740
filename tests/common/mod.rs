//! What the binary's integration tests share: the real `sphflume` binary, a fresh temporary folder, the seed's
//! scene. Each test file uses only some of it.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_sphflume"))
}

pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

pub fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sphflume-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

pub fn run(args: &[&str]) -> Output {
    bin().args(args).output().expect("the binary runs")
}

/// `sphflume run SCENE --out OUT` plus `extra` arguments.
pub fn run_scene(scene: &str, out: &Path, extra: &[&str]) -> Output {
    let mut args = vec!["run", scene, "--out", out.to_str().unwrap()];
    args.extend_from_slice(extra);
    run(&args)
}

pub fn seed_scene() -> String {
    root()
        .join("examples/scenes/dam_break_zheng2012.toml")
        .display()
        .to_string()
}

/// A failed or stopped run leaves nothing that looks finished.
pub fn assert_nothing_finished(out: &Path) {
    assert!(
        !out.join("series.csv").exists(),
        "a series.csv that looks finished"
    );
    assert!(
        !out.join("summary.json").exists(),
        "a summary.json that looks finished"
    );
}
