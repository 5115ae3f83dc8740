use super::*;
use crate::scene::Scene;
use std::path::Path;

fn p(w: f64, e: f64) -> Point {
    Point {
        case: "dam-break",
        variant: "defaults",
        dx_m: 0.01,
        scale: "water column height",
        per_scale: 20.0,
        particles: 1,
        wall_s: w,
        steps: Some(1),
        error: e,
        status: "ok".into(),
        pareto: false,
        worker: "local".into(),
    }
}

#[test]
fn dynamic_boundary_variant_covers_the_scene_kernel_support() {
    let layers = |h_over_dx| {
        variant("dynamic_boundary", 0.02, 25.0, h_over_dx)
            .unwrap()
            .sets[0]
            .clone()
    };
    assert!(layers(1.3).contains("layers=3"), "{}", layers(1.3));
    assert!(layers(2.0).contains("layers=4"), "{}", layers(2.0));
    assert!(layers(2.2).contains("layers=5"), "{}", layers(2.2));
}

#[test]
fn pareto_front_keeps_only_unbeaten_points() {
    let mut pts = vec![
        p(1.0, 0.1),
        p(2.0, 0.05),
        p(3.0, 0.08),
        p(4.0, 0.01),
        p(0.5, f64::NAN),
    ];
    mark_pareto(&mut pts);
    let front: Vec<bool> = pts.iter().map(|p| p.pareto).collect();
    assert_eq!(front, vec![true, true, false, true, false]);
}

#[test]
fn every_default_spacing_of_every_case_is_a_valid_scene() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenes");
    for name in CASES {
        let case = SweepCase::parse(name).unwrap();
        let (file, sets) = case.scene();
        for dx in case.default_dx() {
            let mut sets = sets.clone();
            sets.push(format!("sph.dx_m={dx}"));
            Scene::load(&dir.join(file), &sets).unwrap_or_else(|e| panic!("{name} at {dx}: {e}"));
        }
    }
}

#[test]
fn every_variant_resolves_to_a_valid_scene() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenes");
    for name in VARIANTS {
        let (file, mut sets) = SweepCase::DamBreak.scene();
        sets.extend(variant(name, 0.005, 19.8, 1.3).unwrap().sets);
        Scene::load(&dir.join(file), &sets).unwrap_or_else(|e| panic!("{name}: {e}"));
    }
    assert!(variant("nonsense", 0.005, 19.8, 1.3).is_none());
}

/// A committed sweep's chart is drawn again from its JSON; a file naming an unknown variant is refused.
#[test]
fn a_chart_is_redrawn_from_its_json() {
    let dir = std::env::temp_dir().join(format!("sphflume-redraw-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let json = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/sweep_beach/sweep.json");
    let text = std::fs::read_to_string(json).unwrap();
    std::fs::write(dir.join("sweep.json"), &text).unwrap();
    let svg = super::redraw(&dir, 2).unwrap();
    let drawn = std::fs::read_to_string(svg).unwrap();
    assert!(drawn.contains("beach") && drawn.contains("(2 threads)"));
    std::fs::write(
        dir.join("sweep.json"),
        text.replace("\"defaults\"", "\"nonsense\""),
    )
    .unwrap();
    let e = super::redraw(&dir, 2).unwrap_err();
    assert!(e.contains("sweep.json") && e.contains("nonsense"), "{e}");
}
