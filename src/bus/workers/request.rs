//! A worker request made from a scene file: its text, the files it names and the overrides, so that the worker
//! needs no shared filesystem.

use crate::scene::Scene;
use crate::wire::{PointSpec, WorkRequest, WorkRequestSchema};
use std::collections::BTreeMap;
use std::path::Path;

pub use crate::record::referenced_files;

/// A request for `scene_path` with `overrides` (and `point`, if any), the files it names embedded.
pub fn request(
    id: &str,
    scene_path: &Path,
    overrides: &[String],
    point: Option<PointSpec>,
) -> Result<WorkRequest, String> {
    let text = std::fs::read_to_string(scene_path)
        .map_err(|e| format!("{}: cannot read: {e}", scene_path.display()))?;
    request_from_text(id, scene_path, text, overrides, point)
}

/// [`request`] of a scene already read (`scene_path` names it; the files it refers to are read beside it).
pub fn request_from_text(
    id: &str,
    scene_path: &Path,
    text: String,
    overrides: &[String],
    point: Option<PointSpec>,
) -> Result<WorkRequest, String> {
    let scene = Scene::from_text(scene_path, &text, overrides).map_err(|e| e.to_string())?;
    let dir = scene_path.parent().unwrap_or(Path::new("."));
    let mut files = BTreeMap::new();
    for f in referenced_files(&scene) {
        let p = dir.join(&f);
        let t = std::fs::read_to_string(&p).map_err(|e| format!("{}: {e}", p.display()))?;
        files.insert(f, t);
    }
    let scene_name = scene_path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .ok_or_else(|| format!("{}: not a file", scene_path.display()))?;
    Ok(WorkRequest {
        schema: WorkRequestSchema::V1,
        id: id.to_string(),
        scene_name,
        scene_text: text,
        files,
        overrides: overrides.to_vec(),
        point,
    })
}
