//! What every section's checks share: the error that names the file and the field, and the two tests most
//! numbers take (positive and finite; absent or ≥ 0).

use crate::scene::error::SceneError;
use std::path::Path;

/// The scene file being validated, so that each error names it.
#[derive(Clone, Copy)]
pub(super) struct FieldCheck<'a> {
    pub(super) path: &'a Path,
}

impl FieldCheck<'_> {
    /// The error for `field` (its path in the file, e.g. `fluid[0].x_m`).
    pub(super) fn bad(&self, field: &str, reason: String) -> SceneError {
        SceneError::Invalid {
            file: self.path.to_path_buf(),
            field: field.to_string(),
            reason,
        }
    }

    /// `v`, if it is a positive finite number.
    pub(super) fn pos(&self, field: &str, v: f64) -> Result<f64, SceneError> {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(self.bad(field, format!("must be a positive finite number, got {v}")))
        }
    }

    /// Nothing, or a finite number ≥ 0.
    pub(super) fn non_negative(&self, field: &str, v: Option<f64>) -> Result<(), SceneError> {
        match v {
            Some(r) if !(r.is_finite() && r >= 0.0) => {
                Err(self.bad(field, format!("must be ≥ 0, got {r}")))
            }
            _ => Ok(()),
        }
    }
}
