//! The `[[probes]]` section: each probe's name (a column of `series.csv`: non-empty, not `t`, unique, no commas
//! or quotes) and whether what it measures is in the scene.

use super::field::FieldCheck;
use crate::scene::error::SceneError;
use crate::scene::schema::ProbeSpec;
use crate::sph::{Probe, ProbeKind, Tank, WallId};

/// The probes, in the order written, against the finished tank (its paddle, beach and right wall).
pub(super) fn probes(
    chk: FieldCheck,
    specs: &[ProbeSpec],
    tank: &Tank,
) -> Result<Vec<Probe>, SceneError> {
    let mut probes = Vec::new();
    for (i, p) in specs.iter().enumerate() {
        let name = p.name().trim();
        if name.is_empty() || name.contains([',', '"', '\n']) || name == "t" {
            return Err(chk.bad(
                &format!("probes[{i}].name"),
                format!("`{name}` must be non-empty, not `t`, without commas or quotes"),
            ));
        }
        if probes.iter().any(|q: &Probe| q.name == name) {
            return Err(chk.bad(
                &format!("probes[{i}].name"),
                format!("`{name}` is used twice"),
            ));
        }
        let kind = match *p {
            ProbeSpec::SurgeFront { .. } => ProbeKind::SurgeFront,
            ProbeSpec::ColumnHeight { .. } => ProbeKind::ColumnHeight,
            ProbeSpec::Pressure { x_m, y_m, .. } => {
                if !(x_m >= 0.0 && x_m <= tank.length_m && y_m >= 0.0 && y_m <= tank.height_m) {
                    return Err(chk.bad(
                        &format!("probes[{i}].x_m"),
                        format!("({x_m}, {y_m}) m is outside the tank"),
                    ));
                }
                ProbeKind::Pressure { x_m, y_m }
            }
            ProbeSpec::WallForce { wall, .. } => {
                if wall == WallId::Right && !tank.right_wall {
                    return Err(chk.bad(
                        &format!("probes[{i}].wall"),
                        "the tank has no right wall".into(),
                    ));
                }
                if wall == WallId::Paddle && tank.paddle.is_none() {
                    return Err(chk.bad(
                        &format!("probes[{i}].wall"),
                        "the scene has no paddle".into(),
                    ));
                }
                ProbeKind::WallForce { wall }
            }
            ProbeSpec::SurfaceElevation { x_m, .. } => {
                if !(x_m >= 0.0 && x_m <= tank.length_m) {
                    return Err(chk.bad(
                        &format!("probes[{i}].x_m"),
                        format!("{x_m} m is outside the tank"),
                    ));
                }
                ProbeKind::SurfaceElevation { x_m }
            }
            ProbeSpec::Runup { .. } => {
                if tank.beach.is_none() && !tank.right_wall {
                    return Err(chk.bad(
                        &format!("probes[{i}].kind"),
                        "runup needs a beach or a right wall".into(),
                    ));
                }
                ProbeKind::Runup
            }
            ProbeSpec::PaddleForce { .. } => {
                if tank.paddle.is_none() {
                    return Err(chk.bad(
                        &format!("probes[{i}].kind"),
                        "paddle_force needs a [paddle]".into(),
                    ));
                }
                ProbeKind::PaddleForce
            }
        };
        probes.push(Probe {
            name: name.to_string(),
            kind,
        });
    }
    Ok(probes)
}
