//! The `[tank]`, `[[fluid]]`, `[beach]` and `[sponge]` sections: the walls, the water at rest, the bed's slope and
//! the damping layer, checked against the tank's size.

use super::field::FieldCheck;
use super::sph::Method;
use crate::scene::error::SceneError;
use crate::scene::schema::{BeachSpec, FluidSpec, SpongeSpec, TankSpec};
use crate::sph::params::{Beach, Sponge};
use crate::sph::{FluidBlock, Tank};

/// Largest particle count a scene may ask for; beyond this it is almost surely a units mistake.
pub const MAX_PARTICLES: f64 = 20e6;

/// Lengths within this of a bound are on it: 10⁻⁹ of the tank's larger side.
pub(super) fn eps_m(tank: &Tank) -> f64 {
    1e-9 * tank.length_m.max(tank.height_m)
}

/// The tank's size and walls, with no paddle or beach yet.
pub(super) fn walls(chk: FieldCheck, t: &TankSpec) -> Result<Tank, SceneError> {
    Ok(Tank {
        length_m: chk.pos("tank.length_m", t.length_m)?,
        height_m: chk.pos("tank.height_m", t.height_m)?,
        right_wall: t.right_wall,
        paddle: None,
        beach: None,
    })
}

/// The blocks of water, each inside the tank and at least one spacing across, and the particle count they and
/// the walls make kept under [`MAX_PARTICLES`].
pub(super) fn fluid(
    chk: FieldCheck,
    fluid: &[FluidSpec],
    tank: &Tank,
    m: &Method,
) -> Result<Vec<FluidBlock>, SceneError> {
    let Method { dx, layers, .. } = *m;
    if fluid.is_empty() {
        return Err(chk.bad("fluid", "at least one fluid block is needed".into()));
    }
    let mut blocks = Vec::new();
    let eps = eps_m(tank);
    let mut n_particles = 0.0;
    for (i, f) in fluid.iter().enumerate() {
        let field = |name: &str| format!("fluid[{i}].{name}");
        let w = chk.pos(&field("width_m"), f.width_m)?;
        let hgt = chk.pos(&field("height_m"), f.height_m)?;
        if !(f.x_m.is_finite() && f.y_m.is_finite()) {
            return Err(chk.bad(&field("x_m"), "must be finite".into()));
        }
        if f.x_m < -eps || f.x_m + w > tank.length_m + eps {
            return Err(chk.bad(
                &field("x_m"),
                format!(
                    "block [{}, {}] m is outside the tank [0, {}] m",
                    f.x_m,
                    f.x_m + w,
                    tank.length_m
                ),
            ));
        }
        if f.y_m < -eps || f.y_m + hgt > tank.height_m + eps {
            return Err(chk.bad(
                &field("y_m"),
                format!(
                    "block [{}, {}] m is outside the tank [0, {}] m",
                    f.y_m,
                    f.y_m + hgt,
                    tank.height_m
                ),
            ));
        }
        if w < dx || hgt < dx {
            return Err(chk.bad(
                &field("width_m"),
                format!("block is smaller than one particle spacing {dx} m"),
            ));
        }
        n_particles += (w / dx) * (hgt / dx);
        blocks.push(FluidBlock {
            x_m: f.x_m,
            y_m: f.y_m,
            width_m: w,
            height_m: hgt,
        });
    }
    n_particles += 2.0 * layers as f64 * (tank.length_m + 2.0 * tank.height_m) / dx;
    if n_particles > MAX_PARTICLES {
        return Err(chk.bad("sph.dx_m", format!("{dx} m gives about {n_particles:.3e} particles, over the limit {MAX_PARTICLES:.0e}")));
    }
    Ok(blocks)
}

/// The highest fluid top above the bed (m): the still level.
pub(super) fn top(blocks: &[FluidBlock]) -> f64 {
    blocks
        .iter()
        .map(|b| b.y_m + b.height_m)
        .fold(0.0, f64::max)
}

/// The beach's slope (one of `one_in`, `angle_deg`) and toe, clear of the paddle.
pub(super) fn beach(chk: FieldCheck, b: &BeachSpec, tank: &Tank) -> Result<Beach, SceneError> {
    let tan = match (b.one_in, b.angle_deg) {
        (Some(s), None) => 1.0 / chk.pos("beach.one_in", s)?,
        (None, Some(a)) if a.is_finite() && a > 0.0 && a < 90.0 => a.to_radians().tan(),
        (None, Some(a)) => {
            return Err(chk.bad("beach.angle_deg", format!("{a} is outside (0, 90)")))
        }
        _ => {
            return Err(chk.bad(
                "beach.one_in",
                "give exactly one of one_in and angle_deg".into(),
            ))
        }
    };
    if !(b.x_toe_m.is_finite() && b.x_toe_m >= 0.0 && b.x_toe_m < tank.length_m) {
        return Err(chk.bad(
            "beach.x_toe_m",
            format!("{} m is outside [0, {}) m", b.x_toe_m, tank.length_m),
        ));
    }
    if let Some(p) = &tank.paddle {
        if b.x_toe_m < p.x_rest_m + 0.1 * tank.length_m {
            return Err(chk.bad(
                "beach.x_toe_m",
                format!(
                    "{} m is too close to the paddle at {} m",
                    b.x_toe_m, p.x_rest_m
                ),
            ));
        }
    }
    Ok(Beach {
        x_toe_m: b.x_toe_m,
        tan_beta: tan,
        wall_shear: b.wall_shear,
    })
}

/// The sponge's extent, inside the tank, and its strength.
pub(super) fn sponge(chk: FieldCheck, sp: &SpongeSpec, tank: &Tank) -> Result<Sponge, SceneError> {
    let eps = eps_m(tank);
    let x_end = sp.x_end_m.unwrap_or(tank.length_m);
    if !(sp.x_start_m.is_finite()
        && sp.x_start_m >= 0.0
        && sp.x_start_m < x_end
        && x_end <= tank.length_m + eps)
    {
        return Err(chk.bad(
            "sponge.x_start_m",
            format!(
                "[{}, {x_end}] m must satisfy 0 ≤ start < end ≤ the tank's length {} m",
                sp.x_start_m, tank.length_m
            ),
        ));
    }
    let strength = chk.pos("sponge.strength_per_s", sp.strength_per_s)?;
    Ok(Sponge {
        x_start_m: sp.x_start_m,
        x_end_m: x_end,
        strength_per_s: strength,
    })
}
