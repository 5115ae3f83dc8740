//! Packaging: `modelDescription.xml` (generated from the variable table of the scene), the library renamed to
//! the model identifier, and the scene in `resources/`, zipped into `sphflume.fmu` (FMI 2.0) and
//! `sphflume-fmi3.fmu` (FMI 3.0).

use crate::description::{self, MODEL_IDENTIFIER_FMI2, MODEL_IDENTIFIER_FMI3};
use crate::model::RESOURCE_SCENE;
use crate::vars;
use sphflume::scene::Scene;
use std::io::Write;
use std::path::{Path, PathBuf};

/// The FMI platform folders of this build: (FMI 2, FMI 3).
pub fn platform() -> Result<(&'static str, &'static str), String> {
    if cfg!(all(target_os = "linux", target_arch = "x86_64")) {
        Ok(("linux64", "x86_64-linux"))
    } else {
        Err(
            "package-fmu supports x86_64 Linux only (binaries/linux64, binaries/x86_64-linux)"
                .into(),
        )
    }
}

/// The paths of the written FMUs.
pub struct Packaged {
    pub fmi2: PathBuf,
    pub fmi3: PathBuf,
    pub variables: Vec<vars::Var>,
}

/// Write both FMUs for `scene_path` with the library `library` (the cdylib of this crate) into `out`.
pub fn package(scene_path: &Path, library: &Path, out: &Path) -> Result<Packaged, String> {
    let scene_text = std::fs::read_to_string(scene_path)
        .map_err(|e| format!("{}: {e}", scene_path.display()))?;
    // The FMU reads its scene as resources/scene.toml: validate it under that name (TOML only).
    let scene =
        Scene::from_text(Path::new(RESOURCE_SCENE), &scene_text, &[]).map_err(|e| e.to_string())?;
    let variables = vars::variables(&scene)?;
    let token = vars::token(&variables);
    let generated = description::generation_date_time()?;
    let lib = std::fs::read(library).map_err(|e| {
        format!(
            "{}: {e} (build the crate first: cargo build -p sphflume-fmu)",
            library.display()
        )
    })?;
    let (p2, p3) = platform()?;
    std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
    let fmi2 = out.join("sphflume.fmu");
    let fmi3 = out.join("sphflume-fmi3.fmu");
    write_zip(
        &fmi2,
        &[
            (
                "modelDescription.xml",
                description::fmi2(&scene, &variables, &token, &generated).as_bytes(),
            ),
            (&format!("binaries/{p2}/{MODEL_IDENTIFIER_FMI2}.so"), &lib),
            (
                &format!("resources/{RESOURCE_SCENE}"),
                scene_text.as_bytes(),
            ),
        ],
    )?;
    write_zip(
        &fmi3,
        &[
            (
                "modelDescription.xml",
                description::fmi3(&scene, &variables, &token, &generated).as_bytes(),
            ),
            (&format!("binaries/{p3}/{MODEL_IDENTIFIER_FMI3}.so"), &lib),
            (
                &format!("resources/{RESOURCE_SCENE}"),
                scene_text.as_bytes(),
            ),
        ],
    )?;
    Ok(Packaged {
        fmi2,
        fmi3,
        variables,
    })
}

fn write_zip(path: &Path, entries: &[(&str, &[u8])]) -> Result<(), String> {
    let err = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let tmp = path.with_extension("fmu.tmp");
    let file = std::fs::File::create(&tmp).map_err(|e| err(&e))?;
    let mut zip = zip::ZipWriter::new(file);
    let options = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .unix_permissions(0o644);
    for (name, bytes) in entries {
        let opts = if name.ends_with(".so") {
            options.unix_permissions(0o755)
        } else {
            options
        };
        zip.start_file(*name, opts).map_err(|e| err(&e))?;
        zip.write_all(bytes).map_err(|e| err(&e))?;
    }
    zip.finish().map_err(|e| err(&e))?;
    std::fs::rename(&tmp, path).map_err(|e| err(&e))
}
