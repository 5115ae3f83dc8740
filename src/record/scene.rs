//! The scene a recording carries: read from its file with its text kept ([`load_scene`]), stored as the
//! [`SCENE_METADATA`] record, and validated again when read back ([`RecordedScene`]).

use crate::scene::Scene;
use crate::wire::SceneInfo;
use std::path::Path;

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
    /// Validate the stored scene again.
    pub fn scene(&self) -> Result<Scene, String> {
        Scene::from_text(Path::new(&self.source), &self.text, &self.overrides)
            .map_err(|e| format!("the recorded scene: {e}"))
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
