//! The Riemann pairs (Zhang, Hu & Adams 2017) in a flume: still water stays at rest and hydrostatic with either
//! wall model, and a dam break is the same on one and two threads.

use super::{on_threads, same_bits, tank_scene, SMALL_DAM_BREAK};
use crate::scene::Scene;
use std::path::Path;

const RIEMANN: &str = "[sph.formulation]\nmethod = \"zhang_hu_adams2017\"\n\
                       [sph.density_diffusion]\nmethod = \"none\"\n";

#[test]
fn still_water_stays_at_rest_and_hydrostatic_with_riemann_pairs() {
    for walls in ["continuity", "adami2012"] {
        let probe = "[[probes]]\nname = \"p\"\nkind = \"pressure\"\nx_m = 0.5\ny_m = 0.0\n\
                     sampling = \"instant\"\n";
        let extra =
            format!("{RIEMANN}[sph.boundary]\nmethod = \"mirror_particles\"\nwall_pressure = \"{walls}\"\n{probe}");
        let s = tank_scene(0.0, 0.1, &extra);
        let mut f = s.flume();
        f.advance_to(0.5).unwrap();
        let p = f.observe(&s.probes).values[0];
        let rho_g_d = s.params.rho0_kg_m3 * 9.81 * 0.1;
        // Within 3 % of ρ g d at the bed (the free-surface rule and the kernel's reach at the surface leave a
        // little), and no flow to speak of: the largest speed of the run (the settling included) under 5 % of
        // √(g d), as for Antuono's δ-SPH.
        assert!(
            (p / rho_g_d - 1.0).abs() < 0.03,
            "{walls}: bed pressure {p:.1} Pa against ρgd = {rho_g_d:.1} Pa"
        );
        assert!(
            f.max_speed < 0.05,
            "{walls}: still water moving at {} m/s",
            f.max_speed
        );
    }
}

#[test]
fn a_riemann_dam_break_is_the_same_on_one_and_two_threads() {
    let run = |threads| {
        on_threads(threads, || {
            // dx = 0.004 m: 1,250 fluid particles, so the rates' pass is split between the threads.
            let text = format!("[run]\nend_time_s = 0.05\n{SMALL_DAM_BREAK}{RIEMANN}");
            let mut f = Scene::from_text(Path::new("t.toml"), &text, &["sph.dx_m=0.004".into()])
                .unwrap()
                .flume();
            f.advance_to(0.05).unwrap();
            f
        })
    };
    let (a, b) = (run(1), run(2));
    same_bits(&a, &b);
}
