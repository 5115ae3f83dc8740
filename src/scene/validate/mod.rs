//! Validation: a [`SceneFile`] as written becomes the [`Scene`] the core and the runner take. Every field is
//! checked once and its defaults resolved into the core's [`Params`], [`Geometry`] and [`Probe`]s; the first bad
//! field found is the error.

use crate::scene::error::SceneError;
use crate::scene::schema::{PaddleKindSpec, ProbeSpec, SceneFile};
use crate::sph::paddle::PaddleType;
use crate::sph::{
    Activity, BoundaryMethod, DensityDiffusion, FluidBlock, FreeSurfaceRule, Geometry, Params,
    ParticleShifting, Probe, ProbeKind, Tank, TimeStepControl, WallId,
};
use crate::sph::{PaddleGeom, PaddleMotion};
use std::path::{Path, PathBuf};

fn non_negative<E>(bad: &impl Fn(&str, String) -> E, field: &str, v: Option<f64>) -> Result<(), E> {
    match v {
        Some(r) if !(r.is_finite() && r >= 0.0) => Err(bad(field, format!("must be ≥ 0, got {r}"))),
        _ => Ok(()),
    }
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

/// A validated scene: what the core and the runner take.
#[derive(Clone, Debug)]
pub struct Scene {
    pub source: PathBuf,
    pub description: String,
    pub params: Params,
    pub geometry: Geometry,
    pub probes: Vec<Probe>,
    pub end_time_s: f64,
    pub output_interval_s: f64,
    pub paddle_motion: PaddleMotion,
}

impl Scene {
    /// A flume at t = 0 with this scene's paddle drive.
    pub fn flume(&self) -> crate::sph::Flume {
        let mut f = crate::sph::Flume::new(self.params.clone(), self.geometry.clone());
        let g = self.params.gravity_m_s2[0].hypot(self.params.gravity_m_s2[1]);
        if self.geometry.tank.paddle.is_some() {
            let kind = match self.geometry.tank.paddle {
                Some(PaddleGeom { flap: true, .. }) => PaddleType::Flap,
                _ => PaddleType::Piston,
            };
            f.set_paddle_drive(self.paddle_motion.drive_for(
                kind,
                self.geometry.still_level_m(),
                g,
            ));
            if let Some(limits) = self.paddle_motion.command_limits(0.0) {
                f.use_paddle_commands(limits)
                    .expect("a new flume's paddle is at rest");
            }
        }
        f
    }
}

/// Largest particle count a scene may ask for; beyond this it is almost surely a units mistake.
pub const MAX_PARTICLES: f64 = 20e6;

impl SceneFile {
    /// Check every field once and resolve defaults into the core's types.
    pub fn validate(self, path: &Path) -> Result<Scene, SceneError> {
        let bad = |field: &str, reason: String| SceneError::Invalid {
            file: path.to_path_buf(),
            field: field.to_string(),
            reason,
        };
        let pos = |field: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(v)
            } else {
                Err(bad(
                    field,
                    format!("must be a positive finite number, got {v}"),
                ))
            }
        };
        let s = &self.sph;
        let dx = pos("sph.dx_m", s.dx_m)?;
        let h_over_dx = pos("sph.h_over_dx", s.h_over_dx)?;
        if !(1.0..=3.0).contains(&h_over_dx) {
            return Err(bad(
                "sph.h_over_dx",
                format!("{h_over_dx} is outside [1, 3]"),
            ));
        }
        let h = h_over_dx * dx;
        let rho0 = pos("sph.rho0_kg_m3", s.rho0_kg_m3)?;
        let gamma = pos("sph.gamma", s.gamma)?;
        if !s.gravity_m_s2.iter().all(|g| g.is_finite()) {
            return Err(bad("sph.gravity_m_s2", "must be finite".into()));
        }
        let g = s.gravity_m_s2[0].hypot(s.gravity_m_s2[1]);
        if !(s.artificial_viscosity_alpha.is_finite() && s.artificial_viscosity_alpha >= 0.0) {
            return Err(bad("sph.artificial_viscosity_alpha", "must be ≥ 0".into()));
        }
        if !(s.kinematic_viscosity_m2_s.is_finite() && s.kinematic_viscosity_m2_s >= 0.0) {
            return Err(bad("sph.kinematic_viscosity_m2_s", "must be ≥ 0".into()));
        }
        match s.density_diffusion {
            DensityDiffusion::MolteniColagrossi2009 { delta }
            | DensityDiffusion::Fourtakas2019 { delta }
            | DensityDiffusion::Antuono2010 { delta }
                if !(0.0..=1.0).contains(&delta) =>
            {
                return Err(bad(
                    "sph.density_diffusion.delta",
                    format!("{delta} is outside [0, 1]"),
                ));
            }
            _ => {}
        }
        if let ParticleShifting::Lind2012 { coefficient, .. } = s.particle_shifting {
            if !(coefficient > 0.0 && coefficient <= 10.0) {
                return Err(bad(
                    "sph.particle_shifting.coefficient",
                    format!("{coefficient} is outside (0, 10]"),
                ));
            }
        }
        if let FreeSurfaceRule::Koshizuka1996 { beta } = s.free_surface {
            if !(beta > 0.0 && beta < 1.0) {
                return Err(bad(
                    "sph.free_surface.beta",
                    format!("{beta} is outside (0, 1)"),
                ));
            }
        }
        let layers = s.boundary.layers();
        if !(2..=8).contains(&layers) {
            return Err(bad(
                "sph.boundary.layers",
                format!("{layers} is outside [2, 8]"),
            ));
        }
        if (layers as f64) * dx < 2.0 * h - 0.5 * dx {
            return Err(bad(
                "sph.boundary.layers",
                format!(
                    "{layers} lines ({:.4} m) do not cover the kernel support 2h = {:.4} m",
                    layers as f64 * dx,
                    2.0 * h
                ),
            ));
        }
        match s.time_step {
            TimeStepControl::Adaptive { cfl } if !(cfl > 0.0 && cfl <= 1.0) => {
                return Err(bad("sph.time_step.cfl", format!("{cfl} is outside (0, 1]")));
            }
            TimeStepControl::Fixed { dt_s } if !(dt_s.is_finite() && dt_s > 0.0) => {
                return Err(bad(
                    "sph.time_step.dt_s",
                    format!("must be positive, got {dt_s}"),
                ));
            }
            _ => {}
        }
        let [lo, hi] = s.density_bounds;
        if !(lo > 0.0 && lo < 1.0 && hi > 1.0 && hi.is_finite()) {
            return Err(bad(
                "sph.density_bounds",
                format!("[{lo}, {hi}] must satisfy 0 < low < 1 < high"),
            ));
        }
        if !(s.search_skin_over_h.is_finite()
            && s.search_skin_over_h >= 0.05
            && s.search_skin_over_h <= 2.0)
        {
            return Err(bad(
                "sph.search_skin_over_h",
                format!("{} is outside [0.05, 2]", s.search_skin_over_h),
            ));
        }

        let tank = Tank {
            length_m: pos("tank.length_m", self.tank.length_m)?,
            height_m: pos("tank.height_m", self.tank.height_m)?,
            right_wall: self.tank.right_wall,
            paddle: None,
            beach: None,
        };
        if self.fluid.is_empty() {
            return Err(bad("fluid", "at least one fluid block is needed".into()));
        }
        let mut blocks = Vec::new();
        let eps = 1e-9 * tank.length_m.max(tank.height_m);
        let mut n_particles = 0.0;
        for (i, f) in self.fluid.iter().enumerate() {
            let field = |name: &str| format!("fluid[{i}].{name}");
            let w = pos(&field("width_m"), f.width_m)?;
            let hgt = pos(&field("height_m"), f.height_m)?;
            if !(f.x_m.is_finite() && f.y_m.is_finite()) {
                return Err(bad(&field("x_m"), "must be finite".into()));
            }
            if f.x_m < -eps || f.x_m + w > tank.length_m + eps {
                return Err(bad(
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
                return Err(bad(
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
                return Err(bad(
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
            return Err(bad("sph.dx_m", format!("{dx} m gives about {n_particles:.3e} particles, over the limit {MAX_PARTICLES:.0e}")));
        }
        let top = blocks
            .iter()
            .map(|b| b.y_m + b.height_m)
            .fold(0.0, f64::max);
        let mut tank = tank;
        let mut paddle_motion = PaddleMotion::Still;
        let resolved_motion: Option<PaddleMotion>;
        if let Some(p) = &self.paddle {
            let x_rest = pos("paddle.x_rest_m", p.x_rest_m)?;
            let height = match p.height_m {
                Some(h) => pos("paddle.height_m", h)?,
                None => tank.height_m,
            };
            if height > tank.height_m + eps {
                return Err(bad(
                    "paddle.height_m",
                    format!("{height} m is above the tank's walls ({} m)", tank.height_m),
                ));
            }
            if height < top {
                return Err(bad(
                    "paddle.height_m",
                    format!("{height} m is below the water ({top} m): water would pass over it"),
                ));
            }
            let end_time = self.run.end_time_s;
            let paddle_type = match p.kind {
                PaddleKindSpec::Piston => PaddleType::Piston,
                PaddleKindSpec::Flap => PaddleType::Flap,
            };
            let behind = (layers as f64 + 1.0) * dx;
            let room_back = x_rest - behind;
            let room_forward = tank.length_m - 4.0 * dx - x_rest;
            let mut motion = p.motion.clone();
            match &mut motion {
                PaddleMotion::Still => {}
                PaddleMotion::SolitaryGoring1978 {
                    wave_height_m,
                    depth_m,
                } => {
                    let h = pos("paddle.motion.wave_height_m", *wave_height_m)?;
                    let d = pos("paddle.motion.depth_m", depth_m.unwrap_or(top))?;
                    if h >= d {
                        return Err(bad(
                            "paddle.motion.wave_height_m",
                            format!("{h} m is not below the depth {d} m"),
                        ));
                    }
                    if paddle_type == PaddleType::Flap {
                        return Err(bad(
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
                    pos("paddle.motion.wave_height_m", *wave_height_m)?;
                    pos("paddle.motion.period_s", *period_s)?;
                    pos("paddle.motion.depth_m", depth_m.unwrap_or(top))?;
                    non_negative(&bad, "paddle.motion.ramp_s", *ramp_s)?;
                    if *second_order == Some(true) && paddle_type == PaddleType::Flap {
                        return Err(bad(
                            "paddle.motion.second_order",
                            "Madsen's correction is for a piston; a flap takes first order only"
                                .into(),
                        ));
                    }
                }
                PaddleMotion::IrregularCycles {
                    cycles,
                    blending,
                    ramp_s,
                } => {
                    if cycles.is_empty() {
                        return Err(bad(
                            "paddle.motion.cycles",
                            "at least one cycle is needed".into(),
                        ));
                    }
                    for (i, c) in cycles.iter().enumerate() {
                        pos(&format!("paddle.motion.cycles[{i}].period_s"), c.period_s)?;
                        if !c.amplitude_m.is_finite() {
                            return Err(bad(
                                &format!("paddle.motion.cycles[{i}].amplitude_m"),
                                "must be finite".into(),
                            ));
                        }
                    }
                    non_negative(&bad, "paddle.motion.ramp_s", *ramp_s)?;
                    if *blending == crate::sph::paddle::CycleBlending::None
                        && !p.allow_discontinuous
                    {
                        return Err(bad("paddle.motion.blending", "\"none\" makes the paddle velocity jump at every junction between cycles, which blows SPH up (the seed's section 3.3.2); use the default tanh blending, or set paddle.allow_discontinuous = true for a stability study".into()));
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
                    pos("paddle.motion.significant_height_m", *significant_height_m)?;
                    pos("paddle.motion.peak_period_s", *peak_period_s)?;
                    pos("paddle.motion.depth_m", depth_m.unwrap_or(top))?;
                    non_negative(&bad, "paddle.motion.ramp_s", *ramp_s)?;
                    if let Some(n) = components {
                        if !(1..=4096).contains(n) {
                            return Err(bad(
                                "paddle.motion.components",
                                format!("{n} is outside [1, 4096]"),
                            ));
                        }
                    }
                    if let crate::sph::paddle::SeaSpectrum::Jonswap { gamma: Some(g) } = spectrum {
                        if !(g.is_finite() && (1.0..=10.0).contains(g)) {
                            return Err(bad(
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
                    non_negative(&bad, "paddle.motion.ramp_s", *ramp_s)?;
                    let csv = path.parent().unwrap_or(Path::new(".")).join(&*file);
                    *samples = read_paddle_series(&csv).map_err(|reason| {
                        bad("paddle.motion.file", format!("{}: {reason}", csv.display()))
                    })?;
                    let [t0, x0, u0] = samples[0];
                    let at_rest = x0.abs() <= 1e-9 && (u0.is_nan() || u0.abs() <= 1e-9);
                    if !at_rest {
                        match on_discontinuity {
                            crate::sph::paddle::OnDiscontinuity::Reject => {
                                return Err(bad("paddle.motion.file", format!("{}: row 1 (t = {t0} s) is not at rest (x = {x0} m, u = {u0} m/s): the paddle would jump; set on_discontinuity = \"smooth\" to ramp it in", csv.display())));
                            }
                            crate::sph::paddle::OnDiscontinuity::Smooth => {
                                if ramp_s == &Some(0.0) {
                                    return Err(bad(
                                        "paddle.motion.ramp_s",
                                        "the signal does not start at rest, so it needs a ramp > 0"
                                            .into(),
                                    ));
                                }
                            }
                        }
                    }
                }
                PaddleMotion::External { .. } => {}
            }
            let (back, forward) = match &motion {
                PaddleMotion::External {
                    max_travel_m,
                    max_speed_m_s,
                    brake_s,
                } => {
                    let travel = match max_travel_m {
                        Some(t) => pos("paddle.motion.max_travel_m", *t)?,
                        None => room_back.min(room_forward).max(0.0),
                    };
                    if let Some(u) = max_speed_m_s {
                        pos("paddle.motion.max_speed_m_s", *u)?;
                    }
                    non_negative(&bad, "paddle.motion.brake_s", *brake_s)?;
                    resolved_motion = Some(PaddleMotion::External {
                        max_travel_m: Some(travel),
                        max_speed_m_s: Some(max_speed_m_s.unwrap_or(1.0)),
                        brake_s: Some(brake_s.unwrap_or(0.5)),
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
                            return Err(bad(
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
                    (-lo, hi)
                }
            };
            if x_rest - back < behind {
                return Err(bad(
                    "paddle.x_rest_m",
                    format!("{x_rest} m leaves no room behind the paddle: it needs {behind:.4} m for its boundary lines plus {back:.4} m of backward stroke"),
                ));
            }
            if x_rest + forward > tank.length_m - 4.0 * dx {
                return Err(bad("paddle.x_rest_m", format!("the stroke ({forward:.4} m forward from {x_rest} m) reaches the far end of the tank")));
            }
            for (i, b) in blocks.iter().enumerate() {
                if b.x_m < x_rest - eps {
                    return Err(bad(
                        &format!("fluid[{i}].x_m"),
                        format!("{} m is behind the paddle face at {x_rest} m", b.x_m),
                    ));
                }
            }
            tank.paddle = Some(PaddleGeom {
                x_rest_m: x_rest,
                height_m: height,
                flap: paddle_type == PaddleType::Flap,
            });
            paddle_motion = resolved_motion.unwrap_or_else(|| p.motion.clone());
        }
        if let Some(b) = &self.beach {
            let tan = match (b.one_in, b.angle_deg) {
                (Some(s), None) => 1.0 / pos("beach.one_in", s)?,
                (None, Some(a)) if a.is_finite() && a > 0.0 && a < 90.0 => a.to_radians().tan(),
                (None, Some(a)) => {
                    return Err(bad("beach.angle_deg", format!("{a} is outside (0, 90)")))
                }
                _ => {
                    return Err(bad(
                        "beach.one_in",
                        "give exactly one of one_in and angle_deg".into(),
                    ))
                }
            };
            if !(b.x_toe_m.is_finite() && b.x_toe_m >= 0.0 && b.x_toe_m < tank.length_m) {
                return Err(bad(
                    "beach.x_toe_m",
                    format!("{} m is outside [0, {}) m", b.x_toe_m, tank.length_m),
                ));
            }
            if let Some(p) = &tank.paddle {
                if b.x_toe_m < p.x_rest_m + 0.1 * tank.length_m {
                    return Err(bad(
                        "beach.x_toe_m",
                        format!(
                            "{} m is too close to the paddle at {} m",
                            b.x_toe_m, p.x_rest_m
                        ),
                    ));
                }
            }
            tank.beach = Some(crate::sph::params::Beach {
                x_toe_m: b.x_toe_m,
                tan_beta: tan,
            });
        }
        let sponge = match &self.sponge {
            None => None,
            Some(sp) => {
                let x_end = sp.x_end_m.unwrap_or(tank.length_m);
                if !(sp.x_start_m.is_finite()
                    && sp.x_start_m >= 0.0
                    && sp.x_start_m < x_end
                    && x_end <= tank.length_m + eps)
                {
                    return Err(bad(
                        "sponge.x_start_m",
                        format!(
                            "[{}, {x_end}] m must satisfy 0 ≤ start < end ≤ the tank's length {} m",
                            sp.x_start_m, tank.length_m
                        ),
                    ));
                }
                let strength = pos("sponge.strength_per_s", sp.strength_per_s)?;
                Some(crate::sph::params::Sponge {
                    x_start_m: sp.x_start_m,
                    x_end_m: x_end,
                    strength_per_s: strength,
                })
            }
        };
        let v_max = match s.expected_speed_m_s {
            Some(v) => pos("sph.expected_speed_m_s", v)?,
            None => (2.0 * g * top).sqrt(),
        };
        let c0 = match s.c0_m_s {
            Some(c) => pos("sph.c0_m_s", c)?,
            None => pos("sph.expected_speed_m_s", 10.0 * v_max)?,
        };
        // The Tait pressure B((ρ/ρ0)^γ − 1), B = ρ0 c0²/γ, must stay finite over the allowed densities (and the
        // pressure gradient's p/ρ² with it): otherwise the initial state already holds infinities and NaNs.
        let b = rho0 * c0 * c0 / gamma;
        let p_max = b * s.density_bounds[1].powf(gamma);
        if !(b.is_finite() && p_max.is_finite() && (p_max / (rho0 * rho0) * 1e6).is_finite()) {
            return Err(bad(
                "sph.c0_m_s",
                format!(
                    "c0 = {c0} m/s with γ = {gamma} and ρ0 = {rho0} kg/m³: the equation of state overflows \
                     (B = ρ0 c0²/γ = {b:e} Pa, {p_max:e} Pa at the density bound)"
                ),
            ));
        }
        let repulsion = match s.boundary {
            BoundaryMethod::MirrorParticles {
                repulsion_m2_s2: Some(d),
                ..
            } if d.is_finite() && d >= 0.0 => d,
            BoundaryMethod::MirrorParticles {
                repulsion_m2_s2: Some(d),
                ..
            } => {
                return Err(bad(
                    "sph.boundary.repulsion_m2_s2",
                    format!("must be ≥ 0 (0: no repulsion), got {d}"),
                ))
            }
            _ => c0 * c0 / 100.0,
        };
        let held_ahead = match s.activity {
            Activity::Everywhere => None,
            Activity::HeldAheadOfWaveFront {
                celerity_m_s,
                margin_m,
            } => {
                let Some(p) = &tank.paddle else {
                    return Err(bad(
                        "sph.activity",
                        "held_ahead_of_wave_front counts from the paddle face, and the scene has no paddle"
                            .into(),
                    ));
                };
                let c = match celerity_m_s {
                    Some(c) => pos("sph.activity.celerity_m_s", c)?,
                    None => (2.0 * g * top).sqrt(),
                };
                let m = match margin_m {
                    Some(m) => {
                        non_negative(&bad, "sph.activity.margin_m", Some(m))?;
                        m
                    }
                    None => top + 4.0 * h,
                };
                Some(crate::sph::methods::HeldAhead {
                    x0_m: p.x_rest_m + m,
                    celerity_m_s: c,
                })
            }
        };
        let dt_min = match s.dt_min_s {
            Some(d) => pos("sph.dt_min_s", d)?,
            None => 1e-4 * h / c0,
        };
        let params = Params {
            dx_m: dx,
            h_m: h,
            kernel: s.kernel,
            rho0_kg_m3: rho0,
            c0_m_s: c0,
            gamma,
            gravity_m_s2: s.gravity_m_s2,
            artificial_viscosity_alpha: s.artificial_viscosity_alpha,
            kinematic_viscosity_m2_s: s.kinematic_viscosity_m2_s,
            density_diffusion: s.density_diffusion,
            free_surface: s.free_surface,
            boundary: s.boundary,
            repulsion_m2_s2: repulsion,
            integrator: s.integrator,
            shifting: s.particle_shifting,
            time_step: s.time_step,
            dt_min_s: dt_min,
            density_bounds: s.density_bounds,
            search_skin_over_h: s.search_skin_over_h,
            held_ahead,
        };

        let end = pos("run.end_time_s", self.run.end_time_s)?;
        let interval = match self.run.output_interval_s {
            Some(i) => pos("run.output_interval_s", i)?,
            None => end / 200.0,
        };
        if end / interval > 1e7 {
            return Err(bad(
                "run.output_interval_s",
                format!("{interval} s gives more than 1e7 rows"),
            ));
        }

        let mut probes = Vec::new();
        for (i, p) in self.probes.iter().enumerate() {
            let name = p.name().trim();
            if name.is_empty() || name.contains([',', '"', '\n']) || name == "t" {
                return Err(bad(
                    &format!("probes[{i}].name"),
                    format!("`{name}` must be non-empty, not `t`, without commas or quotes"),
                ));
            }
            if probes.iter().any(|q: &Probe| q.name == name) {
                return Err(bad(
                    &format!("probes[{i}].name"),
                    format!("`{name}` is used twice"),
                ));
            }
            let kind = match *p {
                ProbeSpec::SurgeFront { .. } => ProbeKind::SurgeFront,
                ProbeSpec::ColumnHeight { .. } => ProbeKind::ColumnHeight,
                ProbeSpec::Pressure { x_m, y_m, .. } => {
                    if !(x_m >= 0.0 && x_m <= tank.length_m && y_m >= 0.0 && y_m <= tank.height_m) {
                        return Err(bad(
                            &format!("probes[{i}].x_m"),
                            format!("({x_m}, {y_m}) m is outside the tank"),
                        ));
                    }
                    ProbeKind::Pressure { x_m, y_m }
                }
                ProbeSpec::WallForce { wall, .. } => {
                    if wall == WallId::Right && !tank.right_wall {
                        return Err(bad(
                            &format!("probes[{i}].wall"),
                            "the tank has no right wall".into(),
                        ));
                    }
                    if wall == WallId::Paddle && tank.paddle.is_none() {
                        return Err(bad(
                            &format!("probes[{i}].wall"),
                            "the scene has no paddle".into(),
                        ));
                    }
                    ProbeKind::WallForce { wall }
                }
                ProbeSpec::SurfaceElevation { x_m, .. } => {
                    if !(x_m >= 0.0 && x_m <= tank.length_m) {
                        return Err(bad(
                            &format!("probes[{i}].x_m"),
                            format!("{x_m} m is outside the tank"),
                        ));
                    }
                    ProbeKind::SurfaceElevation { x_m }
                }
                ProbeSpec::Runup { .. } => {
                    if tank.beach.is_none() && !tank.right_wall {
                        return Err(bad(
                            &format!("probes[{i}].kind"),
                            "runup needs a beach or a right wall".into(),
                        ));
                    }
                    ProbeKind::Runup
                }
                ProbeSpec::PaddleForce { .. } => {
                    if tank.paddle.is_none() {
                        return Err(bad(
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

        Ok(Scene {
            source: path.to_path_buf(),
            description: self.description,
            params,
            geometry: Geometry {
                tank,
                fluid: blocks,
                sponge,
            },
            probes,
            end_time_s: end,
            output_interval_s: interval,
            paddle_motion,
        })
    }
}
