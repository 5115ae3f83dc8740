//! The scene a recording carries: read from its file with its text kept ([`load_scene`]), stored as the
//! [`SCENE_METADATA`] record, and validated again when read back ([`RecordedScene`]).

use crate::scene::Scene;
use crate::wire::SceneInfo;
use std::path::{Component, Path, PathBuf};

/// Name of the metadata record that stores the scene.
pub const SCENE_METADATA: &str = "sphflume.scene";

/// The scene as a recording stores it.
#[derive(Clone, Debug, Default)]
pub struct RecordedScene {
    pub source: String,
    pub text: String,
    pub overrides: Vec<String>,
    pub fingerprint: String,
    pub id: String,
    pub mode: String,
    pub version: String,
}

impl RecordedScene {
    /// Validate the stored scene again, reading the files it names beside its recorded path.
    pub fn scene(&self) -> Result<Scene, String> {
        Scene::from_text(Path::new(&self.source), &self.text, &self.overrides)
            .map_err(|e| format!("the recorded scene: {e}"))
    }

    /// Validate the stored scene again from the recording alone when it carries the scene file as an attachment:
    /// the attachments (the scene and the files it names) are written to a temporary directory and the scene is
    /// read from there. Without that attachment (a recording made before them), as [`RecordedScene::scene`].
    pub fn scene_from(&self, attachments: &[(String, Vec<u8>)]) -> Result<Scene, String> {
        let Some(name) = Path::new(&self.source)
            .file_name()
            .map(|n| n.to_string_lossy())
        else {
            return self.scene();
        };
        if !attachments.iter().any(|(n, _)| *n == name) {
            return self.scene();
        }
        let n = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_nanos());
        let dir = std::env::temp_dir().join(format!("sphflume-replay-{}-{n}", std::process::id()));
        let files: Vec<(&str, &[u8])> = attachments
            .iter()
            .map(|(n, d)| (n.as_str(), d.as_slice()))
            .collect();
        let dir = TempDir::with_files(dir, &files)?;
        Scene::from_text(&dir.0.join(&*name), &self.text, &self.overrides).map_err(|e| {
            let e = e.to_string().replace(&format!("{}/", dir.0.display()), "");
            format!("the recorded scene (from its attachments): {e}")
        })
    }
}

/// The files a validated scene refers to (its paddle time series), by the name the scene uses.
pub fn referenced_files(scene: &Scene) -> Vec<String> {
    match &scene.paddle_motion {
        crate::sph::PaddleMotion::TimeSeries { file, .. } => vec![file.clone()],
        _ => vec![],
    }
}

/// `name` as a path that stays inside the directory it is joined to: relative, plain components only.
pub fn relative_name(name: &str) -> Result<PathBuf, String> {
    let p = Path::new(name);
    let ok = !name.is_empty()
        && name.len() <= 255
        && p.components().all(|c| matches!(c, Component::Normal(_)));
    if ok {
        Ok(p.to_path_buf())
    } else {
        Err(format!(
            "file name {name:?}: a relative path of plain components (no '..', not absolute)"
        ))
    }
}

/// A temporary directory, removed on drop.
pub struct TempDir(pub PathBuf);

impl TempDir {
    /// Create `dir` afresh holding `files` (name, bytes), each name checked by [`relative_name`].
    pub fn with_files(dir: PathBuf, files: &[(&str, &[u8])]) -> Result<TempDir, String> {
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        let dir = TempDir(dir);
        for (name, data) in files {
            let p = dir
                .0
                .join(relative_name(name).map_err(|e| format!("files: {e}"))?);
            if let Some(parent) = p.parent() {
                std::fs::create_dir_all(parent)
                    .map_err(|e| format!("{}: {e}", parent.display()))?;
            }
            std::fs::write(&p, data).map_err(|e| format!("{}: {e}", p.display()))?;
        }
        Ok(dir)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Read and validate a scene file, keeping its text for recordings and `ctl/state`.
pub fn load_scene(
    path: &Path,
    overrides: &[String],
    interval_s: Option<f64>,
) -> Result<(Scene, SceneInfo), String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
    let scene = Scene::from_text(path, &text, overrides).map_err(|e| e.to_string())?;
    let interval_s = match interval_s {
        Some(i) if !(i.is_finite() && i > 0.0) => {
            return Err(format!("--interval: {i} s is not a positive time"))
        }
        Some(i) => i,
        None => scene.output_interval_s,
    };
    let info = SceneInfo {
        source: path.display().to_string(),
        text,
        overrides: overrides.to_vec(),
        fingerprint: format!("{:016x}", crate::cosim::scene_fingerprint(&scene)),
        end_time_s: scene.end_time_s,
        interval_s,
        takes_commands: crate::cosim::takes_commands(&scene),
    };
    Ok((scene, info))
}
