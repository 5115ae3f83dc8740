//! Scene files: what to simulate. TOML (or JSON), typed with serde, described by `schemas/scene.schema.json`
//! (generated from these types), validated once into the core's [`Params`](crate::sph::Params),
//! [`Geometry`](crate::sph::Geometry) and [`Probe`](crate::sph::Probe)s.
//!
//! Every field states its unit and default. A scene says only what it needs. Loading is here: read, parse,
//! apply the `--set` overrides (`overrides`), type the tree (`schema`), validate it (`validate`); the first
//! failure is the [`SceneError`] (`error`).

mod error;
mod overrides;
mod schema;
mod shipped;
mod validate;

pub use error::SceneError;
pub use schema::{
    schema_json, BeachSpec, FluidSpec, PaddleKindSpec, PaddleSpec, ProbeSpec, ReferenceSpec,
    RunSpec, SceneFile, SphSpec, SpongeSpec, TankSpec,
};
pub use shipped::{ShippedScenes, SHIPPED};
pub use validate::{ReferenceCurve, Scene, MAX_PARTICLES};

use overrides::apply_override;
use serde::Deserialize;
use std::path::Path;

impl Scene {
    /// Read, override (`key.path=value`, TOML values; array elements by index, e.g. `fluid.0.width_m=0.2`),
    /// parse and validate a scene file.
    pub fn load(path: &Path, overrides: &[String]) -> Result<Scene, SceneError> {
        let text = std::fs::read_to_string(path).map_err(|e| SceneError::Read {
            file: path.into(),
            source: e,
        })?;
        Scene::from_text(path, &text, overrides)
    }

    /// As [`Scene::load`], from text already read. JSON when the path ends in `.json`, else TOML.
    pub fn from_text(path: &Path, text: &str, overrides: &[String]) -> Result<Scene, SceneError> {
        let file = path.to_path_buf();
        let parse_err = |reason: String| SceneError::Parse {
            file: file.clone(),
            reason,
        };
        let mut value: toml::Value = if path.extension().is_some_and(|e| e == "json") {
            let j: serde_json::Value =
                serde_json::from_str(text).map_err(|e| parse_err(format!("JSON: {e}")))?;
            toml::Value::try_from(j).map_err(|e| parse_err(format!("JSON: {e}")))?
        } else {
            toml::Value::Table(
                text.parse::<toml::Table>()
                    .map_err(|e| parse_err(e.to_string()))?,
            )
        };
        for set in overrides {
            apply_override(&mut value, set).map_err(|reason| SceneError::Override {
                file: file.clone(),
                set: set.clone(),
                reason,
            })?;
        }
        let spec: SceneFile =
            SceneFile::deserialize(value).map_err(|e| parse_err(e.to_string()))?;
        spec.validate(path)
    }
}

#[cfg(test)]
mod tests;
