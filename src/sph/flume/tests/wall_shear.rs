//! The beach's wall-shear models: what the beach's particles carry, what it does to water running up, and that
//! it is the same on one and two threads.

use super::{on_threads, same_bits};
use crate::scene::Scene;
use crate::sph::params::WallId;
use crate::sph::Flume;
use std::path::Path;

/// A 0.15 m × 0.1 m column collapsing onto a 1:5 beach from x = 0.3 m in a 1 m tank at dx = 0.01 m, 0.4 s,
/// with `sph` settings `extra`.
fn run_up(shear: &str, extra: &str) -> Flume {
    let text = format!(
        "[run]\nend_time_s = 0.4\n[sph]\ndx_m = 0.01\n{extra}[tank]\nlength_m = 1.0\nheight_m = 0.3\n\
         [[fluid]]\nwidth_m = 0.15\nheight_m = 0.1\n[beach]\nx_toe_m = 0.3\none_in = 5\nwall_shear = \"{shear}\"\n"
    );
    let mut f = Scene::from_text(Path::new("t.toml"), &text, &[])
        .unwrap_or_else(|e| panic!("{e}"))
        .flume();
    f.advance_to(0.4).unwrap();
    f
}

/// Mean velocity up the beach of the fluid within 2h of it, and the largest speed a beach particle shows the fluid.
fn along_beach(f: &Flume) -> (f64, f64) {
    let (ps, beach) = (f.particles(), f.geometry().tank.beach.unwrap());
    let c = 1.0 / (1.0 + beach.tan_beta * beach.tan_beta).sqrt();
    let t = [c, beach.tan_beta * c];
    let band = 2.0 * f.params().h_m;
    let near: Vec<f64> = (ps.n_boundary..ps.len())
        .filter(|&i| ps.x[i] > beach.x_toe_m && beach.height_above(ps.x[i], ps.y[i]) < band)
        .map(|i| ps.vx[i] * t[0] + ps.vy[i] * t[1])
        .collect();
    let beach_particles = (0..ps.n_boundary).filter(|&i| ps.boundary_wall[i] == WallId::Beach);
    // The particles themselves stay at rest; what they show the fluid is the model's.
    assert!(beach_particles
        .clone()
        .all(|i| ps.vx[i] == 0.0 && ps.vy[i] == 0.0));
    let wall = beach_particles
        .map(|i| {
            f.wall_shear_velocity(i)
                .map_or(0.0, |[vx, vy]| vx.hypot(vy))
        })
        .fold(0.0, f64::max);
    assert!(near.len() > 10, "{} particles near the beach", near.len());
    (near.iter().sum::<f64>() / near.len() as f64, wall)
}

/// With a viscosity large enough for the wall's shear to show (ν = 1e-3 m²/s, no artificial viscosity; at the
/// scenes' ν = 1e-6 and α = 0.01 the three differ by less than the flow's own scatter here), the water next to
/// a no-slip beach runs up it slowest and next to a free-slip one fastest.
#[test]
fn a_no_slip_beach_brakes_the_water_running_up_it_and_a_free_slip_one_does_not() {
    let viscous = "artificial_viscosity_alpha = 0.0\nkinematic_viscosity_m2_s = 1e-3\n";
    let (at_rest, at_rest_wall) = along_beach(&run_up("at_rest", viscous));
    let (no_slip, no_slip_wall) = along_beach(&run_up("no_slip_adami2012", viscous));
    let (free, free_wall) = along_beach(&run_up("free_slip", viscous));
    println!("mean velocity up the beach within 2h: at rest {at_rest:.4}, no-slip {no_slip:.4}, free slip {free:.4} m/s");
    assert_eq!(at_rest_wall, 0.0);
    assert!(
        no_slip_wall > 0.05 && free_wall > 0.05,
        "{no_slip_wall} {free_wall}"
    );
    assert!(at_rest > 0.05, "the water runs up the beach: {at_rest} m/s");
    assert!(
        no_slip < at_rest && at_rest < free,
        "{no_slip} {at_rest} {free}"
    );
}

/// On one state, the no-slip beach shows the fluid the opposite of what the free-slip one shows it, along the
/// beach, and nothing across it.
#[test]
fn no_slip_mirrors_the_free_slip_velocity_along_the_beach() {
    let mut f = run_up("free_slip", "");
    let beach: Vec<usize> = (0..f.ps.n_boundary)
        .filter(|&i| f.ps.boundary_wall[i] == WallId::Beach)
        .collect();
    let free: Vec<[f64; 2]> = beach
        .iter()
        .map(|&i| f.wall_shear_velocity(i).unwrap())
        .collect();
    f.geometry.tank.beach.as_mut().unwrap().wall_shear = crate::sph::WallShear::NoSlipAdami2012;
    f.beach_wall_velocity();
    let tan = f.geometry.tank.beach.unwrap().tan_beta;
    let mut moving = 0;
    for (k, &i) in beach.iter().enumerate() {
        let [u, v] = f.wall_shear_velocity(i).unwrap();
        assert_eq!([u, v], [-free[k][0], -free[k][1]], "beach particle {i}");
        // Along the beach: (u, v) ∥ (1, tan β).
        assert!((v - tan * u).abs() <= 1e-12 * (1.0 + u.abs()), "{u} {v}");
        moving += usize::from(u != 0.0);
    }
    assert!(moving > 10, "{moving} beach particles under moving water");
}

#[test]
fn a_no_slip_beach_is_the_same_on_one_and_two_threads() {
    let run = |threads| on_threads(threads, || run_up("no_slip_adami2012", ""));
    same_bits(&run(1), &run(2));
}

/// Under a no-slip beach the fluid's continuity sees the beach's own velocity (Adami et al. 2012): on one state,
/// the fluid's density rates equal those with the beach shown at rest, to rounding, while its accelerations
/// (the viscous terms) differ.
#[test]
fn a_no_slip_beach_leaves_the_fluid_continuity_at_the_wall_velocity() {
    let mut f = run_up("no_slip_adami2012", "");
    f.rates();
    let (drho, ax) = (f.rates.drho.clone(), f.rates.ax.clone());
    f.wall_v.fill([0.0; 2]);
    f.rates();
    let nb = f.ps.n_boundary;
    let scale = drho[nb..].iter().fold(0.0f64, |m, d| m.max(d.abs()));
    assert!(scale > 0.0);
    for i in nb..f.ps.len() {
        assert!(
            (drho[i] - f.rates.drho[i]).abs() <= 1e-9 * scale,
            "particle {i}: {} against {} at rest",
            drho[i],
            f.rates.drho[i]
        );
    }
    let moved = (nb..f.ps.len()).filter(|&i| ax[i] != f.rates.ax[i]).count();
    assert!(
        moved > 10,
        "{moved} accelerations changed by the wall's shear"
    );
}
