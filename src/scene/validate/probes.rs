//! The `[[probes]]` section: each probe's name (a column of `series.csv`: non-empty, not `t`, unique, no commas
//! or quotes) and whether what it measures is in the scene.

use super::field::FieldCheck;
use crate::scene::error::SceneError;
use crate::scene::schema::{PressureEstimatorKind, ProbeSpec, SamplingKind, ShorelineKind};
use crate::sph::{PressureEstimator, Probe, ProbeKind, Sampling, Shoreline, Tank, WallId};

/// The probes, in the order written, against the finished tank (its paddle, beach and right wall); a load
/// probe's sampling interval defaults to the run's output interval `interval_s`.
pub(super) fn probes(
    chk: FieldCheck,
    specs: &[ProbeSpec],
    tank: &Tank,
    interval_s: f64,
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
        let sampling = match *p {
            ProbeSpec::Pressure {
                sampling,
                sample_interval_s,
                ..
            }
            | ProbeSpec::WallForce {
                sampling,
                sample_interval_s,
                ..
            }
            | ProbeSpec::PaddleForce {
                sampling,
                sample_interval_s,
                ..
            } => load_sampling(chk, i, sampling, sample_interval_s, interval_s)?,
            _ => Sampling::Instant,
        };
        let kind = match *p {
            ProbeSpec::SurgeFront { .. } => ProbeKind::SurgeFront,
            ProbeSpec::ColumnHeight { .. } => ProbeKind::ColumnHeight,
            ProbeSpec::Pressure {
                x_m,
                y_m,
                diameter_m,
                estimator,
                ..
            } => {
                if !(x_m >= 0.0 && x_m <= tank.length_m && y_m >= 0.0 && y_m <= tank.height_m) {
                    return Err(chk.bad(
                        &format!("probes[{i}].x_m"),
                        format!("({x_m}, {y_m}) m is outside the tank"),
                    ));
                }
                let field = format!("probes[{i}].diameter_m");
                chk.non_negative(&field, diameter_m)?;
                let diameter_m = diameter_m.unwrap_or(0.0);
                let on_wall = estimator == Some(PressureEstimatorKind::WallForce);
                let (face, wall) = if diameter_m > 0.0 || on_wall {
                    let field = if on_wall {
                        format!("probes[{i}].estimator")
                    } else {
                        field
                    };
                    sensor_face(tank, x_m, y_m, diameter_m).map_err(|r| chk.bad(&field, r))?
                } else {
                    ([0.0, 1.0], WallId::Bed)
                };
                ProbeKind::Pressure {
                    x_m,
                    y_m,
                    diameter_m,
                    face,
                    estimator: if on_wall {
                        PressureEstimator::WallForce { wall }
                    } else {
                        PressureEstimator::Shepard
                    },
                }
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
            ProbeSpec::Runup {
                shoreline,
                min_depth_m,
                ..
            } => {
                if tank.beach.is_none() && !tank.right_wall {
                    return Err(chk.bad(
                        &format!("probes[{i}].kind"),
                        "runup needs a beach or a right wall".into(),
                    ));
                }
                let field = format!("probes[{i}].min_depth_m");
                chk.non_negative(&field, min_depth_m)?;
                let shoreline = match shoreline.unwrap_or(ShorelineKind::MinDepth) {
                    ShorelineKind::MinDepth => Shoreline::MinDepth {
                        min_depth_m: min_depth_m.unwrap_or(Shoreline::DEFAULT_MIN_DEPTH_M),
                    },
                    ShorelineKind::HighestParticle if min_depth_m.is_some() => {
                        return Err(
                            chk.bad(&field, "is only for `shoreline = \"min_depth\"`".into())
                        )
                    }
                    ShorelineKind::HighestParticle => Shoreline::HighestParticle,
                };
                ProbeKind::Runup { shoreline }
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
            sampling,
        });
    }
    Ok(probes)
}

/// A load probe's sampling from its `sampling` and `sample_interval_s` fields.
fn load_sampling(
    chk: FieldCheck,
    i: usize,
    kind: Option<SamplingKind>,
    sample_interval_s: Option<f64>,
    default_interval_s: f64,
) -> Result<Sampling, SceneError> {
    let field = format!("probes[{i}].sample_interval_s");
    let kind = kind.unwrap_or(SamplingKind::Mean);
    if sample_interval_s.is_some() && kind != SamplingKind::Mean {
        return Err(chk.bad(&field, "is only for `sampling = \"mean\"`".into()));
    }
    Ok(match kind {
        SamplingKind::Instant => Sampling::Instant,
        SamplingKind::Impulse => Sampling::Impulse,
        SamplingKind::Mean => Sampling::Mean {
            interval_s: match sample_interval_s {
                Some(t) => chk.pos(&field, t)?,
                None => default_interval_s,
            },
        },
    })
}

/// The unit tangent of the wall that a sensor with a face sits on, and the wall; its face must lie on it.
fn sensor_face(tank: &Tank, x: f64, y: f64, d: f64) -> Result<([f64; 2], WallId), String> {
    const ON: f64 = 1e-9;
    let (face, along, span, wall) = if x.abs() <= ON {
        ([0.0, 1.0], y, tank.height_m, WallId::Left)
    } else if tank.right_wall && (x - tank.length_m).abs() <= ON {
        ([0.0, 1.0], y, tank.height_m, WallId::Right)
    } else if y.abs() <= ON && tank.beach.as_ref().is_none_or(|b| x <= b.x_toe_m) {
        ([1.0, 0.0], x, tank.length_m, WallId::Bed)
    } else {
        return Err(format!(
            "a sensor with a face ({d} m) must sit on the left wall (x_m = 0), the right wall (x_m = length) or \
             the bed (y_m = 0); ({x}, {y}) m is on none"
        ));
    };
    if along - 0.5 * d < -ON || along + 0.5 * d > span + ON {
        return Err(format!(
            "the face, {d} m wide about ({x}, {y}) m, runs past the end of its wall"
        ));
    }
    Ok((face, wall))
}
