//! The `[sph]` section: the numerical method and fluid properties. Its own fields are checked first, before any
//! other section ([`method`]); the speed of sound, the repulsion and the activity depend on the water and the
//! paddle, so they are resolved after those sections, into the core's [`Params`] ([`params`]).

use super::field::FieldCheck;
use crate::scene::error::SceneError;
use crate::scene::schema::SphSpec;
use crate::sph::{
    Activity, BoundaryMethod, DensityDiffusion, FreeSurfaceRule, PairFormulation, Params,
    ParticleShifting, Tank, TimeStepControl,
};

/// What the method's own checks resolve and the later sections build on.
#[derive(Clone, Copy, Debug)]
pub(super) struct Method {
    /// Particle spacing (m).
    pub dx: f64,
    /// Smoothing length (m).
    pub h: f64,
    /// Reference density (kg/m³).
    pub rho0: f64,
    /// Tait exponent.
    pub gamma: f64,
    /// Gravity's magnitude (m/s²).
    pub g: f64,
    /// Boundary lines.
    pub layers: u32,
}

/// Check the `[sph]` fields that depend on nothing else.
pub(super) fn method(chk: FieldCheck, s: &SphSpec) -> Result<Method, SceneError> {
    let dx = chk.pos("sph.dx_m", s.dx_m)?;
    let h_over_dx = chk.pos("sph.h_over_dx", s.h_over_dx)?;
    if !(1.0..=3.0).contains(&h_over_dx) {
        return Err(chk.bad("sph.h_over_dx", format!("{h_over_dx} is outside [1, 3]")));
    }
    let h = h_over_dx * dx;
    let rho0 = chk.pos("sph.rho0_kg_m3", s.rho0_kg_m3)?;
    let gamma = chk.pos("sph.gamma", s.gamma)?;
    if !s.gravity_m_s2.iter().all(|g| g.is_finite()) {
        return Err(chk.bad("sph.gravity_m_s2", "must be finite".into()));
    }
    let g = s.gravity_m_s2[0].hypot(s.gravity_m_s2[1]);
    if !(s.artificial_viscosity_alpha.is_finite() && s.artificial_viscosity_alpha >= 0.0) {
        return Err(chk.bad("sph.artificial_viscosity_alpha", "must be ≥ 0".into()));
    }
    if !(s.kinematic_viscosity_m2_s.is_finite() && s.kinematic_viscosity_m2_s >= 0.0) {
        return Err(chk.bad("sph.kinematic_viscosity_m2_s", "must be ≥ 0".into()));
    }
    match s.density_diffusion {
        DensityDiffusion::MolteniColagrossi2009 { delta }
        | DensityDiffusion::Fourtakas2019 { delta }
        | DensityDiffusion::Antuono2010 { delta }
            if !(0.0..=1.0).contains(&delta) =>
        {
            return Err(chk.bad(
                "sph.density_diffusion.delta",
                format!("{delta} is outside [0, 1]"),
            ));
        }
        _ => {}
    }
    if let PairFormulation::ZhangHuAdams2017 { eta } = s.formulation {
        if !(eta.is_finite() && eta >= 0.0) {
            return Err(chk.bad("sph.formulation.eta", format!("must be ≥ 0, got {eta}")));
        }
    }
    if let ParticleShifting::Lind2012 { coefficient, .. } = s.particle_shifting {
        if !(coefficient > 0.0 && coefficient <= 10.0) {
            return Err(chk.bad(
                "sph.particle_shifting.coefficient",
                format!("{coefficient} is outside (0, 10]"),
            ));
        }
    }
    if let FreeSurfaceRule::Koshizuka1996 { beta } = s.free_surface {
        if !(beta > 0.0 && beta < 1.0) {
            return Err(chk.bad("sph.free_surface.beta", format!("{beta} is outside (0, 1)")));
        }
    }
    let layers = s.boundary.layers();
    if !(2..=8).contains(&layers) {
        return Err(chk.bad("sph.boundary.layers", format!("{layers} is outside [2, 8]")));
    }
    if (layers as f64) * dx < 2.0 * h - 0.5 * dx {
        return Err(chk.bad(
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
            return Err(chk.bad("sph.time_step.cfl", format!("{cfl} is outside (0, 1]")));
        }
        TimeStepControl::Fixed { dt_s } if !(dt_s.is_finite() && dt_s > 0.0) => {
            return Err(chk.bad(
                "sph.time_step.dt_s",
                format!("must be positive, got {dt_s}"),
            ));
        }
        _ => {}
    }
    let [lo, hi] = s.density_bounds;
    if !(lo > 0.0 && lo < 1.0 && hi > 1.0 && hi.is_finite()) {
        return Err(chk.bad(
            "sph.density_bounds",
            format!("[{lo}, {hi}] must satisfy 0 < low < 1 < high"),
        ));
    }
    let f = s.max_lost_fraction;
    if !(0.0..1.0).contains(&f) {
        return Err(chk.bad(
            "sph.max_lost_fraction",
            format!("{f} is outside [0, 1) (a fraction of the fluid particles)"),
        ));
    }
    if !(s.search_skin_over_h.is_finite()
        && s.search_skin_over_h >= 0.05
        && s.search_skin_over_h <= 2.0)
    {
        return Err(chk.bad(
            "sph.search_skin_over_h",
            format!("{} is outside [0.05, 2]", s.search_skin_over_h),
        ));
    }
    Ok(Method {
        dx,
        h,
        rho0,
        gamma,
        g,
        layers,
    })
}

/// Resolve the speed of sound (from the water's height `top` unless given), check that the equation of state
/// stays finite, and resolve the wall repulsion, the activity (from the paddle) and the smallest step.
pub(super) fn params(
    chk: FieldCheck,
    s: &SphSpec,
    m: &Method,
    tank: &Tank,
    top: f64,
) -> Result<Params, SceneError> {
    let Method {
        dx,
        h,
        rho0,
        gamma,
        g,
        ..
    } = *m;
    let v_max = match s.expected_speed_m_s {
        Some(v) => chk.pos("sph.expected_speed_m_s", v)?,
        None => (2.0 * g * top).sqrt(),
    };
    let c0 = match s.c0_m_s {
        Some(c) => chk.pos("sph.c0_m_s", c)?,
        None => chk.pos("sph.expected_speed_m_s", 10.0 * v_max)?,
    };
    // The Tait pressure B((ρ/ρ0)^γ − 1), B = ρ0 c0²/γ, must stay finite over the allowed densities (and the
    // pressure gradient's p/ρ² with it): otherwise the initial state already holds infinities and NaNs.
    let b = rho0 * c0 * c0 / gamma;
    let p_max = b * s.density_bounds[1].powf(gamma);
    if !(b.is_finite() && p_max.is_finite() && (p_max / (rho0 * rho0) * 1e6).is_finite()) {
        return Err(chk.bad(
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
            return Err(chk.bad(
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
                return Err(chk.bad(
                    "sph.activity",
                    "held_ahead_of_wave_front counts from the paddle face, and the scene has no paddle"
                        .into(),
                ));
            };
            let c = match celerity_m_s {
                Some(c) => chk.pos("sph.activity.celerity_m_s", c)?,
                None => (2.0 * g * top).sqrt(),
            };
            let m = match margin_m {
                Some(m) => {
                    chk.non_negative("sph.activity.margin_m", Some(m))?;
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
        Some(d) => chk.pos("sph.dt_min_s", d)?,
        None => 1e-4 * h / c0,
    };
    Ok(Params {
        dx_m: dx,
        h_m: h,
        kernel: s.kernel,
        rho0_kg_m3: rho0,
        c0_m_s: c0,
        gamma,
        gravity_m_s2: s.gravity_m_s2,
        artificial_viscosity_alpha: s.artificial_viscosity_alpha,
        kinematic_viscosity_m2_s: s.kinematic_viscosity_m2_s,
        formulation: s.formulation,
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
    })
}
