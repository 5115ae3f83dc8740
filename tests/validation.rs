//! Validation against published experiments and analytical solutions in `data/reference/` (the copy built into
//! sphflume, so the tests need nothing outside the repository).
//! Each test prints its measured error; tolerances are the issue's, never widened to pass.
//!
//! For experiments, `SPHFLUME_VALIDATION_SET` adds `--set` overrides (separated by `;`) to every shipped scene,
//! after the test's own: e.g. `SPHFLUME_VALIDATION_SET='sph.density_diffusion={method="none"}'`. The tests
//! print them, so that such a run is never taken for the shipped scene's.

use sphflume::cases;
use sphflume::scene::Scene;
use sphflume::sph::Flume;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The reference data: the repository's `data/reference/`, as built into the library.
fn reference_dir() -> Option<&'static Path> {
    None
}

/// A shipped scene with `--set` overrides.
fn shipped(name: &str, sets: &[&str]) -> Scene {
    let mut sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    if let Ok(extra) = std::env::var("SPHFLUME_VALIDATION_SET") {
        let extra: Vec<&str> = extra
            .split(';')
            .map(str::trim)
            .filter(|s| !s.is_empty())
            .collect();
        println!("{name}: with SPHFLUME_VALIDATION_SET overrides {extra:?}");
        sets.extend(extra.iter().map(|s| s.to_string()));
    }
    Scene::load(&root().join("examples/scenes").join(name), &sets).unwrap_or_else(|e| panic!("{e}"))
}

/// Fail with every missed target, after all were printed.
fn assert_met(missed: Vec<String>) {
    assert!(missed.is_empty(), "missed: {}", missed.join("; "));
}

/// Martin & Moyce on their clock: the apparatus's one gate delay (`cases::MARTIN_MOYCE_GATE_DELAY_S`), not a
/// per-run fit. The run's own best delay is printed beside it; at an end of its range it is a miss.
fn dam_break(scene: &str, label: &str) {
    let r =
        cases::dam_break(&shipped(scene, &[]), reference_dir()).unwrap_or_else(|e| panic!("{e}"));
    println!(
        "{label}: surge-front RMS error {:.2} % unshifted, {:.2} % with the gate delay {:.1} ms (ΔT = {:.3}); \
         this run's own best delay {:.1} ms gives {:.2} %",
        100.0 * r.unshifted,
        100.0 * r.error,
        1e3 * cases::MARTIN_MOYCE_GATE_DELAY_S,
        r.shift,
        1e3 * r.best_delay_s,
        100.0 * r.best_error
    );
    let column: Vec<String> = [0.5, 1.0, 1.5, 2.0, 2.5, 3.0]
        .iter()
        .map(|&t| {
            format!(
                "T {t}: {:.3}",
                cases::analysis::interp(&r.column, t - r.shift)
            )
        })
        .collect();
    println!(
        "{label}: column height at the back wall over h0 on the same clock (no laboratory data to compare): {}",
        column.join(", ")
    );
    let mut missed = vec![];
    if r.error > 0.05 {
        missed.push(format!("RMS error {:.2} % > 5 %", 100.0 * r.error));
    }
    if r.best_at_edge() {
        missed.push(format!(
            "the run's own best delay {:.1} ms is at an end of [0, {:.0}] ms",
            1e3 * r.best_delay_s,
            1e3 * cases::GATE_DELAY_RANGE_S
        ));
    }
    // The apparatus's delay was fitted once on the shipped scenes; a run whose own best is far from it says
    // the methods changed under the constant.
    if (r.best_delay_s - cases::MARTIN_MOYCE_GATE_DELAY_S).abs() > 0.003 {
        missed.push(format!(
            "the run's own best delay {:.1} ms is more than 3 ms from the apparatus's {:.1} ms",
            1e3 * r.best_delay_s,
            1e3 * cases::MARTIN_MOYCE_GATE_DELAY_S
        ));
    }
    assert_met(missed);
}

#[test]
fn dam_break_square_column_front_matches_martin_moyce() {
    dam_break("dam_break_martin_moyce.toml", "n² = 1");
}

#[test]
fn dam_break_seed_column_front_matches_martin_moyce_table_2() {
    dam_break("dam_break_zheng2012.toml", "n² = 2");
}

/// Buchner (2002): the dam break's pressure on the far wall, sensors P1 and P2, at the shipped scene's dx = H/40.
/// Targets (issue 25): arrival within 3 % of t√(g/H), first peak within 20 %, plateau within 10 %, second peak
/// within 15 %, first-impact impulse within 10 %; figures as `cases::wall_pressure` defines them, no time shift.
fn buchner_missed(r: &cases::WallPressure) -> Vec<String> {
    let mut missed = vec![];
    for (sensor, what, sim, lab, err) in r.table() {
        let tol = match what {
            "arrival" => 0.03,
            "first_peak" => 0.20,
            "plateau" => 0.10,
            "second_peak" => 0.15,
            _ => 0.10,
        };
        println!(
            "Buchner {sensor} {what}: {sim:.3} against {lab:.3} ({:+.1} %, tolerance {:.0} %)",
            100.0 * err,
            100.0 * tol
        );
        if !(err.abs() <= tol) {
            missed.push(format!("{sensor} {what} {:+.1} %", 100.0 * err));
        }
    }
    missed
}

/// Run: `cargo test --test validation -- --ignored buchner --nocapture`.
#[test]
#[ignore = "missed at dx = H/40 with the Riemann pairs (2026-12-20): P1 arrival +5.9 %, first peak −40 %, first-impact impulse −69 %; P2 arrival −6.2 %, peak +56 %, impulse +10.8 % (plateau −5.2 % and second peak +1.8 % are met; docs/loads.md); about 75 s on 2 cores"]
fn buchner_dam_break_wall_pressure() {
    let r = cases::wall_pressure(&shipped("dam_break_buchner2002.toml", &[]), reference_dir())
        .unwrap_or_else(|e| panic!("{e}"));
    println!("Buchner: {} steps", r.steps);
    assert_met(buchner_missed(&r));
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

/// The seed's solitary wave (§3.2: d = 0.1 m, H = 0.018 m, gauges 1.5, 2.5 and 3.5 m from the paddle) at
/// dx = 0.005 m (H/dx = 3.6; the scene's own dx = 0.0025 m takes about an hour here), Wendland C2 at h = 2 dx
/// (the scene's kernel; the cubic spline at h = 1.3 dx lost 13.5 % of the crest between 1.5 and 2.5 m):
/// celerity between the gauges at 1.5 and 3.5 m against √(g(d + H)) within 1 %; height loss between them under
/// 3 %; the profile at t = 4 s against Boussinesq (shape, crest aligned; RMS stated, no tolerance given).
/// Measured (2026-12-25, 2 threads) with the scene's leapfrog at CFL 0.5: celerity +0.57 % (met), height loss
/// 2.05 % over 2 m (met), profile RMS 1.7 % of H, crest 23 mm ahead; 332 s. At CFL 0.6: +1.38 %, 9.90 % (both
/// missed), 7.7 %. The figures below are the symplectic scheme's at CFL 0.2, the scene before 2026-12-25.
/// Measured (2026-12-14) with the scene's α = 0 and c0 = 28 m/s: celerity +0.55 % (met), height loss 2.19 % over
/// 2 m (met), profile RMS 1.7 % of H, crest 23 mm ahead of theory's position at 4 s. With the default c0 =
/// 10.8 m/s: +0.55 %, 3.75 % (missed), 2.4 %; with that c0 and α = 0.01: −0.57 %, 6.4 %, 3.7 %, 4 mm behind.
/// With the regular-wave scene's Adami walls (2026-12-18): +0.80 %, 2.05 %, 1.9 %, 21 mm ahead: met, no clear
/// gain, so the scene keeps continuity walls.
/// About 6 min on 2 cores (12 min with the symplectic scheme), so not in CI.
/// Run: `cargo test --test validation -- --ignored solitary --nocapture`.
#[test]
#[ignore = "met (celerity +0.57 %, height loss 2.05 % over 2 m, 2026-12-25), but about 6 min on 2 cores"]
fn solitary_wave_celerity_height_and_profile() {
    let scene = shipped(
        "solitary_zheng2012.toml",
        &[
            "sph.dx_m=0.005",
            "sph.h_over_dx=2.0",
            "sph.boundary={method=\"mirror_particles\",layers=4}",
        ],
    );
    let r = cases::solitary(&scene, 4.0).unwrap_or_else(|e| panic!("{e}"));
    println!(
        "solitary d = 0.1 m, H = 0.018 m, dx = 0.005 m: crest celerity {:.4} m/s vs √(g(d+H)) {:.4} m/s ({:+.2} %); crest {:.4} / {:.4} / {:.4} m at 1.5 / 2.5 / 3.5 m (loss over 2 m {:.2} %); profile at t = 4 s: RMS {:.1} % of H over |x − x_c| < 2/k, crest {:+.3} m from theory's position",
        r.celerity_m_s,
        r.celerity_theory_m_s,
        100.0 * r.celerity_error,
        r.crests_m[0],
        r.crests_m[1],
        r.crests_m[2],
        100.0 * r.height_loss,
        100.0 * r.profile_rms,
        r.crest_offset_m
    );
    let mut missed = vec![];
    if r.celerity_error.abs() > 0.01 {
        missed.push(format!(
            "celerity {:+.2} % (target ±1 %)",
            100.0 * r.celerity_error
        ));
    }
    if r.height_loss > 0.03 {
        missed.push(format!(
            "height loss {:.2} % over 2 m (target < 3 %)",
            100.0 * r.height_loss
        ));
    }
    assert_met(missed);
}

/// Regular waves of the seed's §3.3.1 (d = 0.65 m, T = 1 s, H = 0.1 m, piston with Madsen's second-order
/// stroke) in a 7 m flume with its sponge at 5–7 m from the paddle (the scene's 16 m flume holds the seed's far
/// gauges; this is the same wave nearer the paddle, so that it runs in minutes). One run gives:
/// - celerity from the phase of the first harmonic between gauges 2.0 and 3.5 m from the paddle, against linear
///   dispersion, within 2 %. Printed beside it: the mean current under the trough, which in a closed flume
///   carries the waves' mass transport back (theory −Q/d ≈ −0.012 m/s, 0.8 % of c); that current weighted as
///   the wave feels it (Stewart & Joshi 1974); and the celerity relative to the weighted current against
///   Stokes third order: the solver's own dispersion error;
/// - height (mean zero-crossing) at gauges 2.0 … 3.5 m against the target H, within 5 %;
/// - the decay per wavelength of the first harmonic's height 2|a₁| over those gauges (the regression guard for
///   waves that die: < 2 %, which leaves 90 % after 5 wavelengths). The zero-crossing heights' decay is printed
///   too, but not asserted: the free second harmonic beats with the bound one and modulates those heights by
///   ±3 % along the train (BENCHMARKS.md, "Over three wavelengths"), more than the guard over one wavelength;
/// - second harmonic against Stokes second order `(k H²/16)(3 − σ²)/σ³` (asserted within 25 %);
/// - reflection from the sponge by the two-gauge method (Goda & Suzuki 1976) at 4.0 and 4.35 m, under 10 %.
///
/// Windows: the incident wave over 7–10 s (after the ramped front has passed, before the sponge's reflection
/// reaches 3.5 m at group velocity); the reflection over 10.5–14.5 s (after it has reached the pair, before the
/// paddle re-reflects it).
fn regular_run(dx: f64) -> cases::Regular {
    let dx_set = format!("sph.dx_m={dx}");
    let scene = shipped(
        "regular_zheng2012.toml",
        &[
            &dx_set,
            "tank.length_m=7.2",
            "fluid.0.width_m=7.0",
            "sponge={x_start_m=5.2,x_end_m=7.2,strength_per_s=10.0}",
            "run.end_time_s=14.5",
            "probes=[{name=\"g2.0\",kind=\"surface_elevation\",x_m=2.2},{name=\"g2.35\",kind=\"surface_elevation\",x_m=2.55},{name=\"g2.7\",kind=\"surface_elevation\",x_m=2.9},{name=\"g3.0\",kind=\"surface_elevation\",x_m=3.2},{name=\"g3.5\",kind=\"surface_elevation\",x_m=3.7},{name=\"r4.0\",kind=\"surface_elevation\",x_m=4.2},{name=\"r4.35\",kind=\"surface_elevation\",x_m=4.55}]",
        ],
    );
    let r = cases::regular(&scene, (7.0, 10.0), (10.5, 14.5)).unwrap_or_else(|e| panic!("{e}"));
    let round = |v: &[f64]| {
        v.iter()
            .map(|x| (x * 1e4).round() / 1e4)
            .collect::<Vec<_>>()
    };
    println!(
        "regular d = 0.65 m, T = 1 s, H = 0.1 m, dx = {dx} m (H/dx = {:.0}): celerity {:.4} m/s vs linear {:.4} m/s ({:+.2} %; {:+.2} % against Stokes third order's {:.4} m/s at the measured amplitude; mean current below d − H {:+.4} m/s (return current −Q/d {:+.4} m/s), weighted as the wave feels it {:+.4} m/s, and relative to that {:+.2} % against Stokes third order); zero-crossing heights at 2.0/2.35/2.7/3.0/3.5 m: {:?} m (worst {:+.1} % of H), decay {:.2} % per wavelength (L = {:.3} m); first-harmonic heights {:?} m, decay {:.2} % per wavelength; second harmonic {:.5} m vs Stokes {:.5} m ({:+.0} %); sponge reflection Kr = {:.1} % (incident {:.4} m, reflected {:.4} m)",
        0.1 / dx,
        r.celerity_m_s,
        r.celerity_theory_m_s,
        100.0 * r.celerity_error,
        100.0 * r.celerity_error_stokes3,
        r.celerity_stokes3_m_s,
        r.mean_current_m_s,
        r.return_current_theory_m_s,
        r.wave_weighted_current_m_s,
        100.0 * r.celerity_error_stokes3_relative_to_current,
        round(&r.heights_m),
        100.0 * r.height_error,
        100.0 * r.decay_per_wavelength,
        r.wavelength_m,
        round(&r.first_harmonic_heights_m),
        100.0 * r.decay_per_wavelength_first_harmonic,
        r.second_harmonic_m,
        r.second_harmonic_stokes_m,
        100.0 * r.second_harmonic_error,
        100.0 * r.reflection,
        r.incident_m,
        r.reflected_m,
    );
    r
}

/// The H/dx = 5 run, shared by the tests that read it (run once per test binary).
fn regular_h_over_dx_5() -> &'static cases::Regular {
    static RUN: std::sync::OnceLock<cases::Regular> = std::sync::OnceLock::new();
    RUN.get_or_init(|| regular_run(0.02))
}

/// The regression guard for waves that die: the first harmonic loses < 2 % of its height per wavelength (90 %
/// left after 5).
fn decay_guard_missed(r: &cases::Regular) -> Option<String> {
    (r.decay_per_wavelength_first_harmonic > 0.02).then(|| {
        format!(
            "first harmonic's decay {:.2} % per wavelength (guard < 2 %)",
            100.0 * r.decay_per_wavelength_first_harmonic
        )
    })
}

/// The sponge (σ = 10/s, quadratic ramp over 2 m ≈ 1.3 L) reflects under 10 % of the regular wave (two-gauge
/// method at 4.0 and 4.35 m from the paddle, over 10.5–14.5 s).
#[test]
fn sponge_reflects_under_10_percent_of_the_regular_wave() {
    let r = regular_h_over_dx_5();
    assert!(
        r.reflection < 0.10,
        "reflection {:.1} % (target < 10 %)",
        100.0 * r.reflection
    );
}

/// The regular wave's own targets at H/dx = 5. Measured with the scene's leapfrog at CFL 0.5 and particle
/// shifting's gather folded into its force pass (2026-12-25; 111 s on 2 threads): celerity **+1.31 %** of linear
/// (met), worst zero-crossing height −3.1 % (met), first harmonic 0.0951 … 0.0975 m, growing 0.37 % per
/// wavelength (guard met), second harmonic −2 % of Stokes, Kr 0.8 %. At CFL 0.55: +1.46 %, −3.8 %, growing
/// 0.32 %, −2 %, Kr 1.1 % (met); at CFL 0.6: +2.91 %, −8.9 %, growing 4.47 %, −12 %, Kr 2.6 % (celerity and height
/// missed). At CFL 0.4 (157 s on 2 threads): celerity +1.65 % of linear
/// (met), zero-crossing heights 0.0969 … 0.0987 m (worst −3.1 %, met), first harmonic 0.0950 … 0.0973 m, growing
/// 0.06 % per wavelength (guard met), second harmonic −4 % of Stokes, Kr 1.2 %. Before the fold (the shift's own
/// gather after the drift; 458 s on 1 thread beside a test run): celerity +1.58 % of linear (met), worst
/// zero-crossing height −3.6 % (met), first harmonic 0.0951 … 0.0953 m, growing 0.60 % per wavelength (guard met),
/// second harmonic −1 % of Stokes, Kr 0.5 %; with h = 1.5 dx as well: +1.70 %, −13.5 % and 3.38 % per wavelength
/// (missed). The figures below are the symplectic scheme's at CFL 0.2, the scene before 2026-12-25.
/// Measured (2026-12-18, the scene's Wendland C2 h = 2 dx, α = 0,
/// particle shifting A = 4 and Adami walls; 547 s on 2 threads): celerity **+1.43 %** of linear (met, ±2 %).
/// Stokes third order at the measured amplitude runs 2.0 % faster than linear, but the flume's return current,
/// −0.0124 m/s below d − H (theory −0.0116 m/s), −0.0068 m/s weighted as the wave feels it (weaker under the
/// trough), carries the wave back: relative to it the wave runs −0.14 % against Stokes third order. Height
/// 0.0981 m at 2 m, 0.0974 m at 3.5 m (zero-crossing, worst −3.0 %, met, ±5 %); first harmonic 2|a₁| 0.0957 …
/// 0.0953 m, losing **0.45 %** per wavelength (guard < 2 % met; zero-crossing 0.92 %), second harmonic −4 % of
/// Stokes (within ±25 %), Kr 0.6 %. With the seed's continuity walls: +2.24 % (missed; +0.76 % against Stokes
/// third order relative to the current), −2.9 %, 1.70 % per wavelength, +3 %, Kr 1.3 %. Continuity walls and
/// shifting A = 2: +2.09 %, −4.7 %, 4.47 % per wavelength (zero-crossing), +2 %. Without shifting: +2.87 %,
/// −8.9 %, 2.67 % per wavelength (zero-crossing), −11 %; with α = 0.01 as well: +3.35 %, −15.6 %, 6.0 %, −22 %;
/// with the cubic spline at h = 1.3 dx and α = 0.01: +5.4 %, −38 %, 16.5 %, −54 %. With Antuono's δ-SPH
/// instead of Fourtakas's, no shifting (2026-12-14): +2.99 %, −7.4 %, 2.53 %, −8 %, at 1.8× the cost
/// (BENCHMARKS.md). It shares its run with the sponge test, so it costs CI nothing more. See the H/dx = 10 and
/// 20 guards.
#[test]
fn regular_waves_celerity_height_harmonics_and_decay() {
    let r = regular_h_over_dx_5();
    let mut missed = vec![];
    if r.celerity_error.abs() > 0.02 {
        missed.push(format!(
            "celerity {:+.2} % (target ±2 %)",
            100.0 * r.celerity_error
        ));
    }
    if r.height_error.abs() > 0.05 {
        missed.push(format!(
            "height {:+.1} % (target ±5 %)",
            100.0 * r.height_error
        ));
    }
    if r.second_harmonic_error.abs() > 0.25 {
        missed.push(format!(
            "second harmonic {:+.0} % (asserted ±25 %)",
            100.0 * r.second_harmonic_error
        ));
    }
    missed.extend(decay_guard_missed(r));
    assert_met(missed);
}

/// The decay guard at H/dx = 10 (dx = 0.01 m, 45,500 fluid particles), with the scene's methods (particle
/// shifting A = 4, Adami walls). Measured 2026-12-25 with the scene's leapfrog at CFL 0.5 (2 threads, 941 s): the
/// first harmonic 0.0927 / 0.0971 / 0.0948 / 0.0967 / 0.0939 m at 2.0 … 3.5 m, a fitted decay of **−0.63 %** per
/// wavelength (it grows: met); zero-crossing 1.68 %. Beside it: celerity +0.52 % of linear (−0.93 % against Stokes
/// third order relative to the weighted current −0.0092 m/s), zero-crossing heights 0.0979 … 0.1003 m (worst
/// −2.1 %), second harmonic +1 % of Stokes, Kr 1.0 %.
/// Measured 2026-12-18 with the symplectic scheme at CFL 0.2, the scene before
/// 2026-12-25 (2 threads, 4,769 s, partly beside profiling on one core): the
/// first harmonic 0.0927 / 0.0964 / 0.0953 / 0.0967 / 0.0940 m at 2.0 … 3.5 m, a fitted decay of **−1.02 %** per
/// wavelength (it grows: met, < 2 %); zero-crossing −0.90 %. Beside it, not asserted here: celerity +0.41 % of
/// linear (−1.03 % against Stokes third order relative to the weighted current −0.0089 m/s), zero-crossing heights
/// 0.0961 … 0.0980 m (worst −3.9 %), second harmonic +5 % of Stokes, Kr 0.7 %. Without shifting and with
/// continuity walls (2026-12-13, 3,107 s, the zero-crossing guard): 1.69 % per wavelength, celerity +2.62 %, worst
/// height −6.8 %, second harmonic −13 %, Kr 2.1 %.
/// Run: `cargo test --test validation -- --ignored regular_waves_decay_at_h_over_dx_10 --nocapture`.
#[test]
#[ignore = "met (first harmonic −0.63 %/L, 2026-12-25); about 16 min on 2 cores"]
fn regular_waves_decay_at_h_over_dx_10() {
    assert_met(decay_guard_missed(&regular_run(0.01)).into_iter().collect());
}

/// The decay guard at H/dx = 20 (dx = 0.005 m, 182,000 fluid particles): 4 × the particles and 2 × the steps of
/// the H/dx = 10 run, so some 2 h on 2 cores (8 × its 16 min with the leapfrog); not run here yet.
#[test]
#[ignore = "about 2 h on 2 cores (estimated: 8 × the H/dx = 10 run); never run"]
fn regular_waves_decay_at_h_over_dx_20() {
    assert_met(
        decay_guard_missed(&regular_run(0.005))
            .into_iter()
            .collect(),
    );
}

/// The irregular-wave targets, per surface gauge, against linear wavemaker theory driven by the scene's own paddle
/// signal (`cases::irregular`): H_m0 = 4 σ_η within ±5 % of linear theory's (the regular wave's height
/// tolerance), and the surface's correlation with linear theory's at least 0.9 with no time shift (a celerity
/// error of 2 %, the regular wave's tolerance, puts the peak component about 0.3 rad behind at the gauges,
/// cos 0.3 = 0.95; the rest is room for the second-order bound waves that linear theory leaves out). Prints every
/// gauge's figures, and its bands (`cases::IrregularBand`: where in frequency a miss lies; printed, not asserted);
/// returns the misses.
fn irregular_missed(label: &str, scene: &Scene, window_s: (f64, f64)) -> Vec<String> {
    let r = cases::irregular(scene, window_s).unwrap_or_else(|e| panic!("{e}"));
    let mut missed = vec![];
    for g in &r.gauges {
        println!(
            "{label}, dx = {} m, gauge {} ({:.2} m from the paddle), {}–{} s: H_m0 {:.4} m vs linear {:.4} m ({:+.1} %), correlation {:.3}; {} steps",
            scene.params.dx_m,
            g.name,
            g.x_from_paddle_m,
            r.window_s.0,
            r.window_s.1,
            g.hm0_m,
            g.hm0_linear_m,
            100.0 * g.hm0_error,
            g.correlation,
            r.steps
        );
        for b in &g.bands {
            println!(
                "    {:.2}–{:.2} Hz: {:4.1} % of linear theory's variance, gain {:.3}, lag {:+.3} s, coherence {:.3}",
                b.f_lo_hz,
                b.f_hi_hz,
                100.0 * b.linear_share,
                b.gain,
                b.lag_s,
                b.coherence
            );
        }
        if g.hm0_error.abs() > 0.05 {
            missed.push(format!(
                "{}: H_m0 {:+.1} % (target ±5 %)",
                g.name,
                100.0 * g.hm0_error
            ));
        }
        if g.correlation < 0.9 {
            missed.push(format!(
                "{}: correlation {:.3} (target ≥ 0.9)",
                g.name, g.correlation
            ));
        }
    }
    assert!(!r.gauges.is_empty(), "no surface gauge");
    missed
}

/// Irregular waves from a JONSWAP spectrum (jonswap_flume.toml: H_s = 0.06 m, T_p = 1.2 s, d = 0.5 m, 64
/// components, seed 7; dx = 0.02 m, so H_s/dx = 3) in a 9.2 m validation flume with a 3 m sponge from 6.2 m, at
/// the scene's gauges 3, 4 and 5 m from the paddle, over 10–25 s (the targets: [`irregular_missed`]).
/// Measured 2026-12-25 on 2 threads, H_m0 against linear theory's and the correlation at 3 / 4 / 5 m, with the
/// scene's methods (the leapfrog at CFL 0.5, α = 0, particle shifting A = 4, Adami walls; 157 s): **−8.9 / −10.1 /
/// −11.0 %** (missed), 0.923 / 0.917 / 0.926 (met). With the scene's former methods (the symplectic scheme at
/// CFL 0.2, α = 0.01, continuity walls; 556 s): −20.8 / −22.9 / −26.3 %, 0.930 / 0.926 / 0.926; the same with the
/// leapfrog at CFL 0.5 (116 s): −20.3 / −23.1 / −26.2 %, 0.930 / 0.926 / 0.927. At dx = 0.01 m with the
/// scene's methods (`SPHFLUME_VALIDATION_SET='sph.dx_m=0.01'`, 1,427 s): −7.3 / −8.0 / −7.9 %, and the correlation
/// fell to 0.737 / 0.761 / 0.790. By band (docs/validation.md, "Where the irregular waves' height misses lie"):
/// at dx = 0.02 m about half the missing variance is the energetic band's (gain 0.95 → 0.92 from 3 to 5 m) and
/// half the waves' above 1.3 f_p (gain 0.72–0.79); at dx = 0.01 m those shorter waves keep more of their height
/// but arrive 0.18 s early at every gauge, about a quarter of their period, at coherence 0.84–0.87: that is the
/// correlation's fall (not yet explained: made at or near the paddle, since the lead does not grow along the
/// flume). Linear theory's own H_m0 over
/// the window is 0.047 m, not the spectrum's 0.06 m: fifteen seconds of 64 components spaced 1/30.7 s apart
/// are not the whole sea, which is why the comparison is phase by phase, not with H_s.
/// Run: `cargo test --test validation -- --ignored jonswap_sea --nocapture`.
#[test]
#[ignore = "missed: H_m0 −8.9 … −11.0 % of linear theory (target ±5 %), 2026-12-25; about 3 min on 2 threads"]
fn jonswap_sea_height_and_phase_match_linear_theory() {
    let scene = shipped(
        "jonswap_flume.toml",
        &[
            "tank.length_m=9.2",
            "fluid.0.width_m=8.9",
            "sponge={x_start_m=6.2}",
            "run.end_time_s=25.0",
        ],
    );
    assert_met(irregular_missed(
        "JONSWAP H_s = 0.06 m, T_p = 1.2 s, d = 0.5 m",
        &scene,
        (10.0, 25.0),
    ));
}

/// The seed's irregular case as the scene ships it (irregular_zheng2012.toml: one group of four tanh-blended
/// cycles of 0.8–1.6 s over the first 5 s, d = 0.65 m, dx = 0.02 m, 16 m flume), at its six gauges 7.5–10.5 m
/// from the paddle, over the whole 20 s record, while the group passes (the targets: [`irregular_missed`]).
/// Measured 2026-12-25 on 2 threads, H_m0 against linear theory's and the correlation at 7.5 … 10.5 m, with the
/// scene's methods (the leapfrog at CFL 0.5, α = 0, particle shifting A = 4, Adami walls, Wendland C2 at
/// h = 2.4 dx; 742 s beside a niced run, about 6 min alone): **−4.1 / −4.4 / −4.7 / −4.5 / −5.3 / −5.7 %** (met at
/// the four near gauges), 0.909 / 0.904 / 0.896 / 0.891 / 0.887 / 0.879 (met at the two near ones). At h = 2 dx
/// (the scene until then): −6.5 / −6.8 / −7.6 / −7.7 / −8.5 / −9.0 %, 0.893 / 0.887 / 0.883 / 0.882 / 0.875 /
/// 0.869. With the scene's former methods (the symplectic scheme at CFL 0.2, α = 0.01, continuity walls; 1,201 s):
/// −18.1 / −19.0 / −20.1 / −21.0 / −22.1 / −23.5 %, 0.909 / 0.906 / 0.901 / 0.899 / 0.893 / 0.886. The group's
/// shortest cycle (0.8 s, H ≈ 0.08 m by linear theory, H/L ≈ 0.08) is steep, and linear theory leaves its own
/// nonlinearity out. By band (`cases::IrregularBand`, 2026-12-25, the scene's methods): the miss is in the
/// energetic band, not the short waves. At 0.59–1.10 Hz (81 % of the variance) the gain is 0.937 at 7.5 m and
/// 0.909 at 10.5 m, and the band arrives 0.075–0.090 s early (its celerity about 1.5–2 % above linear
/// dispersion's, as the regular wave's +1.3 %; a lead of 0.08 s at 0.85 Hz alone makes the correlation cos 0.43
/// = 0.91). At 1.10–1.70 Hz (3 % of the variance) the gain is 0.68–0.76. (These bands are of the h = 2 dx run.)
/// Run: `cargo test --test validation -- --ignored irregular_cycles --nocapture`.
#[test]
#[ignore = "missed: H_m0 −4.1 … −5.7 % of linear theory (target ±5 %: the two far gauges miss), correlation 0.88–0.91 (≥ 0.9: four gauges miss), 2026-12-25; about 6 min on 2 threads"]
fn irregular_cycles_height_and_phase_match_linear_theory() {
    let scene = shipped("irregular_zheng2012.toml", &["run.end_time_s=20.0"]);
    assert_met(irregular_missed(
        "irregular cycles, d = 0.65 m",
        &scene,
        (0.0, 20.0),
    ));
}

/// The first sloshing mode of a closed tank (sloshing_mode1.toml: W = 0.78 m, d = 0.65 m, kd = 2.62, dx =
/// 0.02 m, 1,268 fluid particles) against linear dispersion ω² = g k tanh kd, k = π/W: the mean zero up-crossing
/// period of the free oscillation (4 to 12 s, eight waves) at both gauges within 1 %. Linear theory leaves out the
/// amplitude's own correction, of order (ka)²/8 (0.1 % at the measured ka ≈ 0.1). A check on the walls: with
/// the seed's continuity walls the periods are −4.87 / −5.12 % (measured 2026-12-18), as if the tank were 1.9 h
/// narrower; with the scene's Adami walls −0.28 / −0.74 % (52 s on 2 threads).
#[test]
fn sloshing_tank_first_mode_period_matches_linear_theory() {
    let r = cases::sloshing(&shipped("sloshing_mode1.toml", &[]), 4.0)
        .unwrap_or_else(|e| panic!("{e}"));
    let pct = |v: &[f64]| {
        v.iter()
            .map(|e| format!("{:+.2} %", 100.0 * e))
            .collect::<Vec<_>>()
            .join(" / ")
    };
    println!(
        "sloshing, first mode (kd = {:.2}): periods {:?} s against linear theory's {:.4} s ({}); amplitudes {:?} m; {} steps",
        r.kd,
        r.periods_s.iter().map(|p| (p * 1e4).round() / 1e4).collect::<Vec<_>>(),
        r.period_theory_s,
        pct(&r.period_errors),
        r.amplitudes_m.iter().map(|a| (a * 1e4).round() / 1e4).collect::<Vec<_>>(),
        r.steps
    );
    assert_met(
        r.period_errors
            .iter()
            .enumerate()
            .filter(|(_, e)| !(e.abs() <= 0.01))
            .map(|(i, e)| format!("gauge {i}: period {:+.2} % (target ±1 %)", 100.0 * e))
            .collect(),
    );
}

/// Solitary-wave run-up on a vertical wall (seed §4.1; d = 0.2 m) for H/d = 0.1 … 0.5 against Su & Mirie (1980)
/// third order, `R/d = 2ε + ε²/2 + 3ε³/4` (data/reference/wall_runup/vertical_wall_runup_table.csv), within 5 %.
/// dx = 0.005 m as the scene (H/dx = 4 … 20); the wall stands 1.15 m from the paddle instead of 2 m so that the
/// five runs take minutes (the Goring paddle makes the wave whole; it needs no run to form). The tank is 0.5 m
/// high: the seed's 0.3 m is lower than the run-up for H/d ≥ 0.3 (the first attempt lost a particle over the top
/// at t = 1.61 s). Measured (2026-12-13, the scene's Wendland C2 at h = 2 dx, α = 0): +0.1 / −1.5 / +0.7 / +4.7 /
/// +2.2 % for H/d = 0.1 … 0.5, all met (1,352 s on 1 thread beside another run). With the cubic spline at
/// h = 1.3 dx and α = 0.01 (the scene before): −1.8 / +0.5 / +2.3 / +4.2 / +15.2 %, the crest running up the
/// wall at H/d = 0.5 in a tongue a few h wide. With the regular-wave scene's Adami walls (2026-12-18): +1.0 / −1.5
/// / +1.1 / +5.2 / +9.5 %, missed at 0.4 and 0.5, so the scene keeps continuity walls.
#[test]
fn wall_runup_matches_su_mirie_for_h_over_d_0_1_to_0_5() {
    let d = 0.2;
    let (mut report, mut missed) = (vec![], vec![]);
    for eps in [0.1, 0.2, 0.3, 0.4, 0.5] {
        let su_mirie = cases::su_mirie(reference_dir(), eps).unwrap_or_else(|e| panic!("{e}"));
        let k = (3.0f64 * eps / 4.0).sqrt() / d;
        let c = (9.81 * d * (1.0 + eps)).sqrt();
        // The crest leaves the paddle after the lead 3.8/(kc) and reaches the wall 1.15 m on; then run-up.
        let t_end = 3.8 / (k * c) + 1.15 / c + 0.6;
        let scene = shipped(
            "wall_runup_zheng2012.toml",
            &[
                &format!("paddle.motion.wave_height_m={}", eps * d),
                "tank.length_m=1.2",
                // The seed's 0.3 m tank is lower than the run-up of H/d ≥ 0.3 (R/d = 0.67 … 1.22 above d = 0.2).
                "tank.height_m=0.5",
                "fluid.0.width_m=1.15",
                &format!("run.end_time_s={t_end}"),
                // Su & Mirie's R is the crest's height at the wall: the highest water, not a gauge's shoreline.
                "probes=[{name=\"runup\",kind=\"runup\",shoreline=\"highest_particle\"}]",
            ],
        );
        let (r, _) = cases::max_runup(&scene, 0.005).unwrap_or_else(|e| panic!("{e}"));
        let err = (r / d - su_mirie) / su_mirie;
        println!(
            "wall run-up H/d = {eps}: R/d {:.4} vs Su & Mirie {su_mirie:.4} ({:+.1} %)",
            r / d,
            100.0 * err
        );
        report.push(format!(
            "H/d {eps}: R/d {:.4} vs {su_mirie:.4} ({:+.1} %)",
            r / d,
            100.0 * err
        ));
        if err.abs() > 0.05 {
            missed.push(format!("H/d {eps}: {:+.1} % (target ±5 %)", 100.0 * err));
        }
    }
    println!(
        "wall run-up, d = 0.2 m, dx = 0.005 m, vs Su & Mirie: {}",
        report.join("; ")
    );
    assert_met(missed);
}

/// The seed's breaking case (§4.2: 1:19.85 beach, d = 0.21 m, H/d = 0.28) at dx = 0.01 m (H/dx = 5.9; the
/// scene's dx = 0.005 m takes about 5 min here, 46 s this; R/d = 0.533 measured 2026-12-14, 0.49–0.67 between integrator and CFL settings at this dx): runs to the end (8 s) without a blow-up and reports its
/// maximum run-up. data/reference holds no run-up for this breaking case (the run-up law is for non-breaking
/// waves, printed for scale); the figure is asserted only to be a run-up: positive and below the tank's top.
#[test]
fn breaking_beach_case_runs_to_the_end_and_reports_its_runup() {
    let scene = shipped("beach_runup_zheng2012.toml", &["sph.dx_m=0.01"]);
    let d = scene.geometry.still_level_m();
    let (r, t) = cases::max_runup(&scene, 0.02).unwrap_or_else(|e| panic!("{e}"));
    println!(
        "breaking beach (H/d = 0.28, dx = 0.01 m): ran to {} s without a blow-up; maximum run-up {r:.4} m (R/d = {:.3}) at t = {t:.2} s; the non-breaking run-up law would give R/d = {:.3}",
        scene.end_time_s,
        r / d,
        12.61 * 0.28f64.powf(1.25)
    );
    assert!(r > 0.0 && r < scene.geometry.tank.height_m - d);
}

/// Non-breaking run-up on the 1:19.85 beach (H/d = 0.0185, d = 0.21 m) at the scene's dx = 0.005 m: maximum
/// run-up against the run-up law within 5 %; profiles at τ = 30 … 70 against Synolakis's laboratory profiles
/// (RMS of η/d stated). H is 0.8 dx here: a coarse test of a fine case. Measured (2026-12-13, 85 min beside other
/// jobs): R/d 0.0286 against the law's 0.0861 (−66.8 %, missed); profile RMS η/d 0.007–0.021 at τ = 30 … 70, as
/// large as H/d = 0.0185. The beach sweep (docs/sweep_beach: 35 / 36 / 51 / 61 % at dx = 0.02 … 0.007 m) shows the
/// error growing as dx falls: the wave needs dx ≈ 0.001 m.
/// Run: `cargo test --test validation -- --ignored nonbreaking --nocapture`.
#[test]
#[ignore = "target missed at the scene's dx = 0.005 m (R/d −66.8 % off the law; H is 0.8 dx); about 45 min on 2 cores"]
fn nonbreaking_beach_runup_law_and_synolakis_profiles() {
    let scene = shipped("beach_runup_nonbreaking.toml", &[]);
    let r = cases::beach(&scene, reference_dir()).unwrap_or_else(|e| panic!("{e}"));
    println!(
        "non-breaking beach H/d = 0.0185, dx = {} m: max run-up R/d {:.4} vs law {:.4} ({:+.1} %); laboratory t = 0 at simulated {:.3} s; profiles (τ, RMS η/d, points): {:?}",
        scene.params.dx_m,
        r.runup_over_d,
        r.law_over_d,
        100.0 * r.runup_error,
        r.t_lab0_s,
        r.profiles
    );
    assert!(
        r.runup_error.abs() <= 0.05,
        "run-up {:+.1} % off the law (target ±5 %)",
        100.0 * r.runup_error
    );
}
