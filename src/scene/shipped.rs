//! The shipped scenes (`examples/scenes/*.toml`), built into the binary so that the studies starting from them
//! (`sweep`, `stability`, `bench sph`, the workers) work from any directory; `--scenes DIR` reads another copy
//! instead. A file a scene names (a paddle time series) is still read beside the scene's path.

use super::{Scene, SceneError};
use std::path::{Path, PathBuf};

/// Every `examples/scenes/*.toml`, by file name (a test checks the list is complete).
pub const SHIPPED: &[(&str, &str)] = &[
    (
        "beach_runup_breaking_long.toml",
        include_str!("../../examples/scenes/beach_runup_breaking_long.toml"),
    ),
    (
        "beach_runup_nonbreaking.toml",
        include_str!("../../examples/scenes/beach_runup_nonbreaking.toml"),
    ),
    (
        "beach_runup_zheng2012.toml",
        include_str!("../../examples/scenes/beach_runup_zheng2012.toml"),
    ),
    (
        "cosim_flume.toml",
        include_str!("../../examples/scenes/cosim_flume.toml"),
    ),
    (
        "dam_break_buchner2002.toml",
        include_str!("../../examples/scenes/dam_break_buchner2002.toml"),
    ),
    (
        "dam_break_martin_moyce.toml",
        include_str!("../../examples/scenes/dam_break_martin_moyce.toml"),
    ),
    (
        "dam_break_zheng2012.toml",
        include_str!("../../examples/scenes/dam_break_zheng2012.toml"),
    ),
    (
        "fmu_flume.toml",
        include_str!("../../examples/scenes/fmu_flume.toml"),
    ),
    (
        "irregular_zheng2012.toml",
        include_str!("../../examples/scenes/irregular_zheng2012.toml"),
    ),
    (
        "jonswap_flume.toml",
        include_str!("../../examples/scenes/jonswap_flume.toml"),
    ),
    (
        "regular_zheng2012.toml",
        include_str!("../../examples/scenes/regular_zheng2012.toml"),
    ),
    (
        "sloshing_mode1.toml",
        include_str!("../../examples/scenes/sloshing_mode1.toml"),
    ),
    (
        "solitary_zheng2012.toml",
        include_str!("../../examples/scenes/solitary_zheng2012.toml"),
    ),
    (
        "time_series_paddle.toml",
        include_str!("../../examples/scenes/time_series_paddle.toml"),
    ),
    (
        "wall_runup_zheng2012.toml",
        include_str!("../../examples/scenes/wall_runup_zheng2012.toml"),
    ),
];

/// Where the shipped scenes are read from: the copy built in (`None`), or a directory laid out as
/// `examples/scenes/`.
#[derive(Clone, Debug, Default)]
pub struct ShippedScenes {
    pub dir: Option<PathBuf>,
}

impl ShippedScenes {
    pub fn new(dir: Option<PathBuf>) -> Self {
        ShippedScenes { dir }
    }

    /// The path that names scene `name` (where files it refers to are looked for) and its text.
    pub fn read(&self, name: &str) -> Result<(PathBuf, String), SceneError> {
        match &self.dir {
            Some(dir) => {
                let path = dir.join(name);
                let text = std::fs::read_to_string(&path).map_err(|source| SceneError::Read {
                    file: path.clone(),
                    source,
                })?;
                Ok((path, text))
            }
            None => {
                let path = Path::new("examples/scenes").join(name);
                SHIPPED
                    .iter()
                    .find(|(n, _)| *n == name)
                    .map(|(_, text)| (path.clone(), text.to_string()))
                    .ok_or_else(|| SceneError::Read {
                        file: path,
                        source: std::io::Error::new(
                            std::io::ErrorKind::NotFound,
                            "not a scene built into sphflume (see examples/scenes/)",
                        ),
                    })
            }
        }
    }

    /// Read scene `name`, apply `overrides` and validate it.
    pub fn load(&self, name: &str, overrides: &[String]) -> Result<Scene, SceneError> {
        let (path, text) = self.read(name)?;
        Scene::from_text(&path, &text, overrides)
    }
}
