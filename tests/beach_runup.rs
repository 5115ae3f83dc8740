//! The breaking beach in the 10.5 m flume (`beach_runup_breaking_long.toml`): its two run-up probes, the
//! shoreline a run-up wire sees and the highest particle, over a whole run. docs/runup.md has the figures at
//! three resolutions and with a no-slip beach.

use sphflume::cases;
use sphflume::scene::Scene;
use std::path::PathBuf;

/// At dx = 0.01 m (a quarter of the particles of the scene's 0.005 m): the run-up peaks inside the run, below the
/// top of the beach (so it is the beach's run-up, not water on the far wall), and the min-depth shoreline is
/// below the highest particle (a sheet thinner than 0.01 m does not count). Measured 2026-12-24: R/d 0.487
/// (min depth) and 0.533 (highest particle), both at 7.80 s, beside the beach's top at 1.039 (313 s on 2
/// threads beside another run). `sphflume run` at the same dx, which lands on every 0.01 s instead of 0.02 s and
/// so takes other steps, gives 0.476 and 0.524 (docs/runup.md).
/// Run: `cargo test --test beach_runup -- --ignored --nocapture`.
#[test]
#[ignore = "a whole 10 s run of the breaking beach at dx = 0.01 m: 313 s on 2 threads beside another run"]
fn breaking_beach_runup_peaks_on_the_long_beach_and_a_thin_sheet_does_not_count() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("examples/scenes/beach_runup_breaking_long.toml");
    let scene = Scene::load(&path, &["sph.dx_m=0.01".into()]).unwrap_or_else(|e| panic!("{e}"));
    let d = scene.geometry.still_level_m();
    let beach = scene.geometry.tank.beach.unwrap();
    let top = (scene.geometry.tank.length_m - beach.x_toe_m) * beach.tan_beta - d;
    let col = |name: &str| {
        scene
            .probes
            .iter()
            .position(|p| p.name == name)
            .unwrap_or_else(|| panic!("no probe {name}"))
    };
    let (wire, particle) = (col("runup"), col("runup_highest_particle"));
    let (t, cols, _) =
        cases::sample(&scene, 0.02, scene.end_time_s).unwrap_or_else(|e| panic!("{e}"));
    let peak = |c: &[f64]| {
        c.iter()
            .enumerate()
            .fold((0, f64::MIN), |m, (j, &r)| if r > m.1 { (j, r) } else { m })
    };
    let ((jw, rw), (jp, rp)) = (peak(&cols[wire]), peak(&cols[particle]));
    println!(
        "breaking beach, 10.5 m flume, dx = 0.01 m: max run-up R/d {:.3} at {:.2} s (water 0.01 m deep), {:.3} at \
         {:.2} s (highest particle); the beach's top R/d {:.3}",
        rw / d,
        t[jw],
        rp / d,
        t[jp],
        top / d
    );
    assert!(rw > 0.0 && rw <= rp, "{rw} {rp}");
    assert!(
        rp < top,
        "the run-up {rp} m reaches the beach's top {top} m"
    );
    assert!(t[jw] < scene.end_time_s - 0.5, "still rising at the end");
}
