//! The `[paddle]` section: where the wavemaker stands, how high it is, its motion's own fields (a time series is
//! read here, beside the scene file), and whether its stroke, sampled over the run, leaves room behind it for
//! its boundary lines and ahead of it before the far end.

use super::field::FieldCheck;
use super::sph::Method;
use super::tank::eps_m;
use crate::scene::error::SceneError;
use crate::scene::schema::{PaddleKindSpec, PaddleSpec};
use crate::sph::paddle::PaddleType;
use crate::sph::{FluidBlock, PaddleGeom, PaddleMotion, Tank};
use std::path::Path;

/// The paddle's geometry and its motion with the defaults resolved (an external drive's limits) or the samples
/// read (a time series). `top` is the still level (m); `end_time` the run's end, as written.
pub(super) fn paddle(
    chk: FieldCheck,
    p: &PaddleSpec,
    end_time: f64,
    method: &Method,
    tank: &Tank,
    blocks: &[FluidBlock],
    top: f64,
) -> Result<(PaddleGeom, PaddleMotion), SceneError> {
    let Method { dx, g, layers, .. } = *method;
    let eps = eps_m(tank);
    let resolved_motion: Option<PaddleMotion>;
    let x_rest = chk.pos("paddle.x_rest_m", p.x_rest_m)?;
    let height = match p.height_m {
        Some(h) => chk.pos("paddle.height_m", h)?,
        None => tank.height_m,
    };
    if height > tank.height_m + eps {
        return Err(chk.bad(
            "paddle.height_m",
            format!("{height} m is above the tank's walls ({} m)", tank.height_m),
        ));
    }
    if height < top {
        return Err(chk.bad(
            "paddle.height_m",
            format!("{height} m is below the water ({top} m): water would pass over it"),
        ));
    }
    let paddle_type = match p.kind {
        PaddleKindSpec::Piston => PaddleType::Piston,
        PaddleKindSpec::Flap => PaddleType::Flap,
    };
    let behind = (layers as f64 + 1.0) * dx;
    let room_back = x_rest - behind;
    let room_forward = tank.length_m - 4.0 * dx - x_rest;
    let mut motion = p.motion.clone();
    motion_fields(chk, p, &mut motion, paddle_type, top)?;
    let (back, forward) = match &motion {
        PaddleMotion::External {
            max_travel_m,
            max_speed_m_s,
            brake_s,
            horizon_s,
        } => {
            let travel = match max_travel_m {
                Some(t) => chk.pos("paddle.motion.max_travel_m", *t)?,
                None => room_back.min(room_forward).max(0.0),
            };
            if let Some(u) = max_speed_m_s {
                chk.pos("paddle.motion.max_speed_m_s", *u)?;
            }
            chk.non_negative("paddle.motion.brake_s", *brake_s)?;
            if let Some(h) = horizon_s {
                chk.pos("paddle.motion.horizon_s", *h)?;
            }
            let l = motion
                .command_limits(travel)
                .expect("an external motion has command limits");
            resolved_motion = Some(PaddleMotion::External {
                max_travel_m: Some(l.max_travel_m),
                max_speed_m_s: Some(l.max_speed_m_s),
                brake_s: Some(l.brake_s),
                horizon_s: Some(l.horizon_s),
            });
            (travel, travel)
        }
        m => {
            // Travel of a prescribed drive: sampled densely over the run (and a brake after it).
            let drive = m.drive_for(paddle_type, top, g);
            let n = 20_000;
            let (mut lo, mut hi) = (0.0f64, 0.0f64);
            for i in 0..=n {
                let x = drive.at(end_time * 1.05 * i as f64 / n as f64).x_m;
                if !x.is_finite() {
                    return Err(chk.bad(
                        "paddle.motion",
                        format!(
                            "the motion is not finite at t = {} s",
                            end_time * 1.05 * i as f64 / n as f64
                        ),
                    ));
                }
                lo = lo.min(x);
                hi = hi.max(x);
            }
            resolved_motion = Some(motion.clone());
            // 0 − lo, not −lo: a motion that never goes back gives +0, which prints as 0.0000, not -0.0000.
            (0.0 - lo, hi)
        }
    };
    if x_rest - back < behind {
        return Err(chk.bad(
            "paddle.x_rest_m",
            format!("{x_rest} m leaves no room behind the paddle: it needs {behind:.4} m for its boundary lines plus {back:.4} m of backward stroke"),
        ));
    }
    if x_rest + forward > tank.length_m - 4.0 * dx {
        return Err(chk.bad("paddle.x_rest_m", format!("the stroke ({forward:.4} m forward from {x_rest} m) reaches the far end of the tank")));
    }
    for (i, b) in blocks.iter().enumerate() {
        if b.x_m < x_rest - eps {
            return Err(chk.bad(
                &format!("fluid[{i}].x_m"),
                format!("{} m is behind the paddle face at {x_rest} m", b.x_m),
            ));
        }
    }
    let geom = PaddleGeom {
        x_rest_m: x_rest,
        height_m: height,
        flap: paddle_type == PaddleType::Flap,
    };
    Ok((geom, resolved_motion.unwrap_or_else(|| p.motion.clone())))
}

/// Check the motion's own fields; a time series' samples are read into it. `top` is the depth they default to.
fn motion_fields(
    chk: FieldCheck,
    p: &PaddleSpec,
    motion: &mut PaddleMotion,
    paddle_type: PaddleType,
    top: f64,
) -> Result<(), SceneError> {
    match motion {
        PaddleMotion::Still => {}
        PaddleMotion::SolitaryGoring1978 {
            wave_height_m,
            depth_m,
        } => {
            let h = chk.pos("paddle.motion.wave_height_m", *wave_height_m)?;
            let d = chk.pos("paddle.motion.depth_m", depth_m.unwrap_or(top))?;
            if h >= d {
                return Err(chk.bad(
                    "paddle.motion.wave_height_m",
                    format!("{h} m is not below the depth {d} m"),
                ));
            }
            if paddle_type == PaddleType::Flap {
                return Err(chk.bad(
                    "paddle.kind",
                    "Goring's solitary-wave motion is for a piston".into(),
                ));
            }
        }
        PaddleMotion::RegularBiesel {
            wave_height_m,
            period_s,
            depth_m,
            ramp_s,
            second_order,
        } => {
            chk.pos("paddle.motion.wave_height_m", *wave_height_m)?;
            chk.pos("paddle.motion.period_s", *period_s)?;
            chk.pos("paddle.motion.depth_m", depth_m.unwrap_or(top))?;
            chk.non_negative("paddle.motion.ramp_s", *ramp_s)?;
            if *second_order == Some(true) && paddle_type == PaddleType::Flap {
                return Err(chk.bad(
                    "paddle.motion.second_order",
                    "Madsen's correction is for a piston; a flap takes first order only".into(),
                ));
            }
        }
        PaddleMotion::IrregularCycles {
            cycles,
            blending,
            ramp_s,
        } => {
            if cycles.is_empty() {
                return Err(chk.bad(
                    "paddle.motion.cycles",
                    "at least one cycle is needed".into(),
                ));
            }
            for (i, c) in cycles.iter().enumerate() {
                chk.pos(&format!("paddle.motion.cycles[{i}].period_s"), c.period_s)?;
                if !c.amplitude_m.is_finite() {
                    return Err(chk.bad(
                        &format!("paddle.motion.cycles[{i}].amplitude_m"),
                        "must be finite".into(),
                    ));
                }
            }
            chk.non_negative("paddle.motion.ramp_s", *ramp_s)?;
            if *blending == crate::sph::paddle::CycleBlending::None && !p.allow_discontinuous {
                return Err(chk.bad("paddle.motion.blending", "\"none\" makes the paddle velocity jump at every junction between cycles, which blows SPH up (the seed's section 3.3.2); use the default tanh blending, or set paddle.allow_discontinuous = true for a stability study".into()));
            }
        }
        PaddleMotion::Spectrum {
            spectrum,
            significant_height_m,
            peak_period_s,
            depth_m,
            components,
            ramp_s,
            ..
        } => {
            chk.pos("paddle.motion.significant_height_m", *significant_height_m)?;
            chk.pos("paddle.motion.peak_period_s", *peak_period_s)?;
            chk.pos("paddle.motion.depth_m", depth_m.unwrap_or(top))?;
            chk.non_negative("paddle.motion.ramp_s", *ramp_s)?;
            if let Some(n) = components {
                if !(1..=4096).contains(n) {
                    return Err(chk.bad(
                        "paddle.motion.components",
                        format!("{n} is outside [1, 4096]"),
                    ));
                }
            }
            if let crate::sph::paddle::SeaSpectrum::Jonswap { gamma: Some(g) } = spectrum {
                if !(g.is_finite() && (1.0..=10.0).contains(g)) {
                    return Err(chk.bad(
                        "paddle.motion.spectrum.gamma",
                        format!("{g} is outside [1, 10]"),
                    ));
                }
            }
        }
        PaddleMotion::TimeSeries {
            file,
            ramp_s,
            on_discontinuity,
            samples,
        } => {
            chk.non_negative("paddle.motion.ramp_s", *ramp_s)?;
            let csv = chk.path.parent().unwrap_or(Path::new(".")).join(&*file);
            *samples = read_paddle_series(&csv).map_err(|reason| {
                chk.bad("paddle.motion.file", format!("{}: {reason}", csv.display()))
            })?;
            let [t0, x0, u0] = samples[0];
            let at_rest = x0.abs() <= 1e-9 && (u0.is_nan() || u0.abs() <= 1e-9);
            if !at_rest {
                match on_discontinuity {
                    crate::sph::paddle::OnDiscontinuity::Reject => {
                        return Err(chk.bad("paddle.motion.file", format!("{}: row 1 (t = {t0} s) is not at rest (x = {x0} m, u = {u0} m/s): the paddle would jump; set on_discontinuity = \"smooth\" to ramp it in", csv.display())));
                    }
                    crate::sph::paddle::OnDiscontinuity::Smooth => {
                        if ramp_s == &Some(0.0) {
                            return Err(chk.bad(
                                "paddle.motion.ramp_s",
                                "the signal does not start at rest, so it needs a ramp > 0".into(),
                            ));
                        }
                    }
                }
            }
        }
        PaddleMotion::External { .. } => {}
    }
    Ok(())
}

/// Rows `t_s,x_m[,u_m_s]` of a paddle signal: optional header, `#` comments; times increasing, values finite.
/// A missing velocity is NaN (the drive fills it in).
fn read_paddle_series(path: &Path) -> Result<Vec<[f64; 3]>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read: {e}"))?;
    let mut rows: Vec<[f64; 3]> = Vec::new();
    let mut header = false;
    for (ln, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        let nums: Result<Vec<f64>, _> = cells.iter().map(|c| c.parse::<f64>()).collect();
        let nums = match nums {
            Ok(v) => v,
            Err(_) if rows.is_empty() && !header => {
                header = true; // the first line that is not a comment may be a header
                continue;
            }
            Err(_) => return Err(format!("line {}: not numbers: {line:?}", ln + 1)),
        };
        if !(nums.len() == 2 || nums.len() == 3) {
            return Err(format!(
                "line {}: expected t_s,x_m[,u_m_s], got {} columns",
                ln + 1,
                nums.len()
            ));
        }
        if nums.iter().any(|v| !v.is_finite()) {
            return Err(format!("line {}: values must be finite", ln + 1));
        }
        let row = [nums[0], nums[1], nums.get(2).copied().unwrap_or(f64::NAN)];
        if row[0] < 0.0 {
            return Err(format!("line {}: time {} s is negative", ln + 1, row[0]));
        }
        if let Some(prev) = rows.last() {
            if row[0] <= prev[0] {
                return Err(format!(
                    "line {}: time {} s is not after {} s",
                    ln + 1,
                    row[0],
                    prev[0]
                ));
            }
        }
        rows.push(row);
        if rows.len() > 10_000_000 {
            return Err("more than 10⁷ rows".into());
        }
    }
    if rows.len() < 2 {
        return Err("at least two rows are needed".into());
    }
    Ok(rows)
}
