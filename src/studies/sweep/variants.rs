//! The method variants a sweep compares, each a name and the scene overrides that select it.

/// A method variant: a name and the scene overrides that select it.
#[derive(Clone, Debug, PartialEq)]
pub struct Variant {
    pub name: &'static str,
    pub sets: Vec<String>,
}

/// The method variants a sweep compares with the scene's defaults. The flume's neighbour search is the cell
/// list with a Verlet skin; its axis here is the skin (0.05 h rebuilds the list almost every step); the other
/// searches are compared on their own by `sphflume bench nnps`.
pub const VARIANTS: &[&str] = &[
    "defaults",
    "cubic_spline",
    "wendland_c2",
    "dynamic_boundary",
    "free_surface_off",
    "no_density_diffusion",
    "antuono_density_diffusion",
    "leapfrog",
    "particle_shifting",
    "fixed_dt",
    "verlet_skin_0.05",
    "no_artificial_viscosity",
];

/// The overrides of variant `name` for a scene at spacing `dx` with sound speed `c0` and `h/dx`.
pub fn variant(name: &str, dx: f64, c0: f64, h_over_dx: f64) -> Option<Variant> {
    let s = |v: &[&str]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>();
    let sets = match name {
        "defaults" => vec![],
        "cubic_spline" => s(&[
            "sph.kernel=\"cubic_spline\"",
            "sph.h_over_dx=1.3",
            "sph.boundary={method=\"mirror_particles\",layers=3}",
        ]),
        // h = 2 dx needs four wall lines to cover the 2h support.
        "wendland_c2" => s(&[
            "sph.kernel=\"wendland_c2\"",
            "sph.h_over_dx=2.0",
            "sph.boundary={method=\"mirror_particles\",layers=4}",
        ]),
        // Enough wall lines for the scene's kernel support 2h (3 at the cubic spline's 1.3 dx, 4 at 2 dx).
        "dynamic_boundary" => vec![format!(
            "sph.boundary={{method=\"dynamic_boundary\",layers={}}}",
            ((2.0 * h_over_dx - 1e-9).ceil() as usize).max(3)
        )],
        "free_surface_off" => s(&["sph.free_surface={method=\"off\"}"]),
        "no_density_diffusion" => s(&["sph.density_diffusion={method=\"none\"}"]),
        "antuono_density_diffusion" => s(&["sph.density_diffusion={method=\"antuono2010\"}"]),
        "leapfrog" => s(&["sph.integrator=\"leapfrog\""]),
        "particle_shifting" => s(&["sph.particle_shifting={method=\"lind2012\"}"]),
        // The seed's constant step, at the acoustic limit of the default CFL 0.2: dt = 0.2 h / c0.
        "fixed_dt" => vec![format!(
            "sph.time_step={{method=\"fixed\",dt_s={:e}}}",
            0.2 * h_over_dx * dx / c0
        )],
        "verlet_skin_0.05" => s(&["sph.search_skin_over_h=0.05"]),
        // Monaghan's α = 0.01 acts like ν ≈ α h c0 / 8 (1.25e-3 m²/s at h = 0.04 m, c0 = 25 m/s): enough to
        // damp a 1.5 m wave by a few per cent per wavelength (2 ν k² T). δ-SPH alone keeps the density smooth.
        "no_artificial_viscosity" => s(&["sph.artificial_viscosity_alpha=0.0"]),
        _ => return None,
    };
    let name = VARIANTS.iter().find(|v| **v == name).copied()?;
    Some(Variant { name, sets })
}
