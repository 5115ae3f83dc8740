//! `cargo run --release -p sphflume-fmu --bin package-fmu [-- --scene FILE] [--out DIR]`: writes
//! `target/fmu/sphflume.fmu` (FMI 2.0) and `target/fmu/sphflume-fmi3.fmu` (FMI 3.0) with the library of the
//! profile this packager was built in (release with `--release`, dev otherwise).
//!
//! `--scene FILE` packages another scene: its probes become the FMU's outputs (default:
//! `examples/scenes/fmu_flume.toml`).
//!
//! `cargo run` builds only the packager, not the crate's cdylib: the packager first runs
//! `cargo build -p sphflume-fmu --lib` in its own profile (a no-op when the library is up to date; `--no-build`
//! skips it).

use clap::Parser;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

/// Package sphflume as FMI 2.0 and FMI 3.0 Co-Simulation FMUs: target/fmu/sphflume.fmu and sphflume-fmi3.fmu,
/// each with the shared library of this packager's profile, a modelDescription.xml generated from the variable
/// table, and the scene as resources/scene.toml. The scene's probes become the FMU's outputs, in scene order.
#[derive(Parser)]
#[command(name = "package-fmu", version)]
struct Args {
    /// The scene to package (default: examples/scenes/fmu_flume.toml).
    #[arg(long, value_name = "FILE")]
    scene: Option<PathBuf>,
    /// Where the FMUs go (default: target/fmu beside this packager's profile directory).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Do not run `cargo build -p sphflume-fmu --lib` first (the library must then be up to date).
    #[arg(long)]
    no_build: bool,
}

fn main() -> ExitCode {
    let args = Args::parse();
    match run(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("package-fmu: {e}");
            ExitCode::from(2)
        }
    }
}

fn run(args: Args) -> Result<(), String> {
    let manifest = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let scene = args
        .scene
        .unwrap_or_else(|| manifest.join("../examples/scenes/fmu_flume.toml"));
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    // target/<profile>/package-fmu: the cdylib sits beside it, the FMUs go to target/fmu.
    let profile_dir = exe
        .parent()
        .ok_or("cannot locate the build directory")?
        .to_path_buf();
    let out = match args.out {
        Some(o) => o,
        None => profile_dir
            .parent()
            .ok_or("cannot locate the target directory")?
            .join("fmu"),
    };
    let build = !args.no_build;
    if build {
        build_library(&manifest, &profile_dir)?;
    }
    let library = profile_dir.join("libsphflume_fmu.so");
    let p = sphflume_fmu::package::package(&scene, &library, &out)?;
    let outputs: Vec<&str> = p
        .variables
        .iter()
        .filter(|v| v.causality == sphflume_fmu::vars::Causality::Output)
        .map(|v| v.name.as_str())
        .collect();
    println!("scene: {}", scene.canonicalize().unwrap_or(scene).display());
    println!("library: {}", library.display());
    println!("outputs: {}", outputs.join(", "));
    println!("{}", p.fmi2.display());
    println!("{}", p.fmi3.display());
    Ok(())
}

/// Build this crate's cdylib in the profile whose output directory is `profile_dir` (`debug` is the dev profile).
fn build_library(manifest: &Path, profile_dir: &Path) -> Result<(), String> {
    let profile = profile_dir
        .file_name()
        .and_then(|n| n.to_str())
        .ok_or("cannot tell the build profile")?;
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let mut cmd = Command::new(cargo);
    cmd.current_dir(manifest)
        .args(["build", "-p", "sphflume-fmu", "--lib"]);
    match profile {
        "debug" => {}
        "release" => {
            cmd.arg("--release");
        }
        other => {
            cmd.args(["--profile", other]);
        }
    }
    let status = cmd
        .status()
        .map_err(|e| format!("cannot run cargo to build the library: {e}"))?;
    if !status.success() {
        return Err(format!("building the library failed ({status})"));
    }
    Ok(())
}
