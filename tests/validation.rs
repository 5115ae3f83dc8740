//! Validation against published experiments and analytical solutions in `../shared/reference/`.
//! Each test prints its measured error; tolerances are the issue's, never widened to pass.

use sphflume::scene::Scene;
use sphflume::sph::{Flume, ProbeKind};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn reference(rel: &str) -> String {
    let p = root().join("../shared/reference").join(rel);
    std::fs::read_to_string(&p).unwrap_or_else(|e| {
        panic!(
            "{}: {e} (the reference data live in ../shared)",
            p.display()
        )
    })
}

/// `(T, Z)` points of a Martin & Moyce table. The n² = 1 file lists up to three transcriptions of T per Z:
/// their mean is used, as its header says.
fn martin_moyce(rel: &str, t_first: bool) -> Vec<(f64, f64)> {
    reference(rel)
        .lines()
        .filter(|l| !l.starts_with('#') && l.chars().next().is_some_and(|c| c.is_ascii_digit()))
        .map(|l| {
            let v: Vec<Option<f64>> = l.split(',').map(|s| s.trim().parse().ok()).collect();
            if t_first {
                (v[0].unwrap(), v[1].unwrap())
            } else {
                let ts: Vec<f64> = v[1..].iter().flatten().copied().collect();
                (ts.iter().sum::<f64>() / ts.len() as f64, v[0].unwrap())
            }
        })
        .collect()
}

/// Run a dam-break scene, sampling the surge front; return `(T, Z)` with `T = n t √(g/a)`, `Z = front/a`.
fn simulate_front(scene: &Path, n2: f64) -> (Vec<(f64, f64)>, f64) {
    let scene = Scene::load(scene, &[]).expect("scene loads");
    let a = scene.geometry.fluid[0].width_m;
    let g = 9.81;
    let t_scale = (n2 * g / a).sqrt();
    let mut flume = Flume::new(scene.params.clone(), scene.geometry.clone());
    let mut out = vec![];
    let dt_out = 0.02 / t_scale; // every 0.02 in T
    let mut k = 0;
    while (k as f64) * dt_out * t_scale <= 3.4 {
        flume.advance_to(k as f64 * dt_out).expect("dam break runs");
        out.push((
            flume.time() * t_scale,
            flume.measure(&ProbeKind::SurgeFront) / a,
        ));
        k += 1;
    }
    (out, a)
}

fn interp(series: &[(f64, f64)], t: f64) -> f64 {
    let i = series
        .partition_point(|p| p.0 <= t)
        .clamp(1, series.len() - 1);
    let (p, q) = (series[i - 1], series[i]);
    p.1 + (q.1 - p.1) * (t - p.0) / (q.0 - p.0)
}

/// RMS of the relative front error over 0.8 ≤ T ≤ 3, with the simulated clock delayed by `shift` (the lab gate
/// takes time to lift: the reference README's 0.1–0.2 in T).
fn rms_error(sim: &[(f64, f64)], exp: &[(f64, f64)], shift: f64) -> f64 {
    let e: Vec<f64> = exp
        .iter()
        .filter(|(t, _)| (0.8..=3.0).contains(t))
        .map(|&(t, z)| (interp(sim, t - shift) - z) / z)
        .collect();
    (e.iter().map(|x| x * x).sum::<f64>() / e.len() as f64).sqrt()
}

/// The gate shift in [0, 0.2] (steps of 0.01) that fits best, and the error there.
fn best_shift(sim: &[(f64, f64)], exp: &[(f64, f64)]) -> (f64, f64, f64) {
    let unshifted = rms_error(sim, exp, 0.0);
    let (s, e) = (0..=20)
        .map(|k| k as f64 * 0.01)
        .map(|s| (s, rms_error(sim, exp, s)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap();
    (s, e, unshifted)
}

#[test]
fn dam_break_square_column_front_matches_martin_moyce() {
    let (sim, _) = simulate_front(
        &root().join("examples/scenes/dam_break_martin_moyce.toml"),
        1.0,
    );
    let exp = martin_moyce("dam_break/martin_moyce_1952_n1_front.csv", false);
    let (shift, err, unshifted) = best_shift(&sim, &exp);
    println!(
        "n² = 1: surge-front RMS error {:.2} % with gate shift ΔT = {shift:.2} ({:.2} % unshifted)",
        100.0 * err,
        100.0 * unshifted
    );
    assert!(err <= 0.05, "RMS error {:.2} % > 5 %", 100.0 * err);
}

#[test]
fn dam_break_seed_column_front_matches_martin_moyce_table_2() {
    let (sim, _) = simulate_front(
        &root().join("examples/scenes/dam_break_zheng2012.toml"),
        2.0,
    );
    let exp = martin_moyce("dam_break/martin_moyce_1952_n2_front.csv", true);
    let (shift, err, unshifted) = best_shift(&sim, &exp);
    println!(
        "n² = 2: surge-front RMS error {:.2} % with gate shift ΔT = {shift:.2} ({:.2} % unshifted)",
        100.0 * err,
        100.0 * unshifted
    );
    assert!(err <= 0.05, "RMS error {:.2} % > 5 %", 100.0 * err);
}

struct StillWater {
    p_err: f64,
    /// Largest displacement over the 1 s window, in dx.
    drift_max: f64,
}

/// A tank of still water, 0.2 m deep, dx = 0.005 m, with the scene defaults plus `sets`: settle 0.5 s, then
/// measure the bed pressure against ρgh and every particle's displacement over the next 1 s.
fn still_water(label: &str, sets: &[&str]) -> StillWater {
    let text = r#"
        [run]
        end_time_s = 1.5
        [sph]
        dx_m = 0.005
        [tank]
        length_m = 0.2
        height_m = 0.3
        [[fluid]]
        width_m = 0.2
        height_m = 0.2
        [[probes]]
        name = "p_bed"
        kind = "pressure"
        x_m = 0.1
        y_m = 0.0
    "#;
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let scene = Scene::from_text(Path::new("still_water.toml"), text, &sets).unwrap();
    let depth = 0.2;
    let rho_g_h = scene.params.rho0_kg_m3 * 9.81 * depth;
    let mut flume = Flume::new(scene.params.clone(), scene.geometry.clone());
    let settle = 0.5;
    flume.advance_to(settle).expect("settles");
    let positions = |f: &Flume| {
        let ps = f.particles();
        let mut v: Vec<(u32, f64, f64)> = (ps.n_boundary..ps.len())
            .map(|i| (ps.id[i], ps.x[i], ps.y[i]))
            .collect();
        v.sort_by_key(|p| p.0);
        v
    };
    let before = positions(&flume);
    flume.advance_to(settle + 1.0).expect("stays still");
    let after = positions(&flume);
    let dx = scene.params.dx_m;
    let mut drift: Vec<f64> = before
        .iter()
        .zip(&after)
        .map(|(a, b)| (a.1 - b.1).hypot(a.2 - b.2) / dx)
        .collect();
    drift.sort_by(f64::total_cmp);
    let (drift_max, drift_p90) = (drift[drift.len() - 1], drift[drift.len() * 9 / 10]);
    let p_bed = flume.observe(&scene.probes).values[0];
    let p_err = (p_bed - rho_g_h).abs() / rho_g_h;
    println!(
        "still water ({label}): bed pressure {p_bed:.1} Pa vs ρgh {rho_g_h:.1} Pa ({:.2} %); drift in 1 s: largest {drift_max:.4} dx, 90th percentile {drift_p90:.4} dx",
        100.0 * p_err
    );
    StillWater { p_err, drift_max }
}

/// The configuration that keeps a tank still: Wendland C2 with h = 2 dx (the default cubic spline at h = 1.3 dx
/// lets the square lattice rearrange: 1.3 dx in 1 s, printed by the pressure test) and the seed's walls with the
/// wall particles' pressure extrapolated from the fluid (Adami et al. 2012); with continuity walls the particles
/// where the free surface meets a wall creep down it at about 0.1 dx/s.
const STILL: [&str; 3] = [
    "sph.kernel=\"wendland_c2\"",
    "sph.h_over_dx=2.0",
    "sph.boundary={method=\"mirror_particles\",layers=4,wall_pressure=\"adami2012\"}",
];

#[test]
fn still_water_bed_pressure_is_rho_g_h_and_particles_stay_still() {
    for (label, sets) in [
        ("defaults", &[][..]),
        ("Wendland C2 h = 2 dx, Adami walls", &STILL[..]),
    ] {
        let s = still_water(label, sets);
        assert!(
            s.p_err <= 0.02,
            "{label}: bed pressure off by {:.2} %",
            100.0 * s.p_err
        );
        if !sets.is_empty() {
            assert!(
                s.drift_max <= 0.1,
                "{label}: a particle drifted {:.4} dx in 1 s",
                s.drift_max
            );
        }
    }
}

/// Crest time (s, parabola through the highest sample and its neighbours) and crest elevation (m) of a gauge.
fn crest(t: &[f64], eta: &[f64]) -> (f64, f64) {
    let i = (1..eta.len() - 1)
        .max_by(|&a, &b| eta[a].total_cmp(&eta[b]))
        .unwrap();
    let (a, b, c) = (eta[i - 1], eta[i], eta[i + 1]);
    let d = 0.5 * (a - c) / (a - 2.0 * b + c);
    (t[i] + d * (t[i + 1] - t[i]), b - 0.25 * (a - c) * d)
}

/// A Goring solitary wave, H/d = 0.2 in d = 0.1 m at dx = 0.005 m (H/dx = 4: a coarse version of the seed's
/// §3.2 case, from its scene file with overrides): the crest celerity between gauges 0.75 m and 2.25 m from the
/// paddle (1.5 m from the far wall, so its reflection stays out) against √(g(d + H)) (reference:
/// shared/reference/waves/solitary_first_order.csv's formula). Not met yet (issue 4 is open): measured 1.040 m/s
/// against 1.085 m/s (−4.1 %), crest 0.0216 m falling to 0.0185 m over the 1.5 m; crest-to-crest speeds between
/// intermediate gauges scatter from 0.98 to 1.11 m/s, so a pulse-centroid or cross-correlation estimate is due.
#[test]
#[ignore = "target missed (issue 4 open): celerity −4.1 % at H/dx = 4, against ±1 %; about 3 min"]
fn solitary_wave_celerity_matches_boussinesq() {
    let sets: Vec<String> = [
        "sph.dx_m=0.005",
        "sph.h_over_dx=1.3",
        "sph.kernel=\"cubic_spline\"",
        "sph.boundary={method=\"mirror_particles\",layers=3}",
        "tank.length_m=3.8",
        "fluid.0.width_m=3.75",
        "run.end_time_s=3.2",
        "paddle.motion.wave_height_m=0.02",
        "probes=[{name=\"g1\",kind=\"surface_elevation\",x_m=0.8},{name=\"g2\",kind=\"surface_elevation\",x_m=2.3}]",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    let scene = Scene::load(
        &root().join("examples/scenes/solitary_zheng2012.toml"),
        &sets,
    )
    .unwrap();
    let mut flume = scene.flume();
    let (mut t, mut g1, mut g2) = (vec![], vec![], vec![]);
    for k in 0..=640 {
        flume
            .advance_to(k as f64 * 0.005)
            .expect("solitary wave runs");
        let o = flume.observe(&scene.probes);
        t.push(o.t_s);
        g1.push(o.values[0]);
        g2.push(o.values[1]);
    }
    let ((t1, e1), (t2, e2)) = (crest(&t, &g1), crest(&t, &g2));
    let (d, h) = (0.1, 0.02);
    let c_theory = (9.81f64 * (d + h)).sqrt();
    let c = 1.5 / (t2 - t1);
    let err = (c - c_theory) / c_theory;
    println!(
        "solitary H/d = 0.2, dx = 0.005 m: crest celerity {c:.4} m/s vs √(g(d+H)) {c_theory:.4} m/s ({:+.2} %); crest {:.4} m at 0.75 m, {:.4} m at 2.25 m (H = {h} m; loss over 1.5 m {:.1} %)",
        100.0 * err,
        e1,
        e2,
        100.0 * (e1 - e2) / e1
    );
    assert!(
        t2 < 3.15,
        "the crest must pass the far gauge inside the run"
    );
    assert!(err.abs() <= 0.01, "celerity off by {:.2} %", 100.0 * err);
}
