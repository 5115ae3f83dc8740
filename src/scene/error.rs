//! Why a scene was refused: the file, and the read, parse, `--set` or field error, so that the first bad
//! field is what a user is told.

use std::path::PathBuf;

/// Why a scene was rejected.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    #[error("{file}: cannot read: {source}")]
    Read {
        file: PathBuf,
        source: std::io::Error,
    },
    #[error("{file}: {reason}")]
    Parse { file: PathBuf, reason: String },
    #[error("{file}: --set {set}: {reason}")]
    Override {
        file: PathBuf,
        set: String,
        reason: String,
    },
    #[error("{file}: field `{field}`: {reason}")]
    Invalid {
        file: PathBuf,
        field: String,
        reason: String,
    },
}
