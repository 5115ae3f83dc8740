//! The scene tests: shipped scenes load, bad scenes are refused naming file, field and reason, overrides
//! reach nested fields, paddle signal files are read or refused naming the row.

use super::*;
use crate::sph::{BoundaryMethod, PaddleMotion};
use std::path::Path;

#[test]
fn committed_schema_is_current() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("schemas/scene.schema.json");
    let committed = std::fs::read_to_string(&path).expect("schemas/scene.schema.json exists");
    assert!(
        committed == schema_json(),
        "schemas/scene.schema.json is stale: run `sphflume schema > schemas/scene.schema.json`"
    );
}

#[test]
fn shipped_scenes_validate_and_name_the_probes() {
    for name in ["dam_break_martin_moyce.toml", "dam_break_zheng2012.toml"] {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("examples/scenes")
            .join(name);
        let s = Scene::load(&path, &[]).unwrap_or_else(|e| panic!("{e}"));
        let names: Vec<&str> = s.probes.iter().map(|p| p.name.as_str()).collect();
        assert!(
            names.contains(&"front") && names.contains(&"column_height"),
            "{name}: {names:?}"
        );
    }
    let seed = Scene::load(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenes/dam_break_zheng2012.toml"),
        &[],
    )
    .unwrap();
    assert_eq!(seed.params.dx_m, 0.005);
    assert_eq!(seed.geometry.fluid[0].width_m, 0.1);
    assert_eq!(seed.geometry.fluid[0].height_m, 0.2);
}

/// The built-in copy lists every shipped scene, and a name it lacks is refused naming it.
#[test]
fn every_shipped_scene_is_built_in() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenes");
    let mut on_disk: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".toml"))
        .collect();
    on_disk.sort();
    let built_in: Vec<&str> = SHIPPED.iter().map(|(n, _)| *n).collect();
    assert_eq!(on_disk, built_in);
    let built = ShippedScenes::default();
    let from_dir = ShippedScenes::new(Some(dir));
    let (a, b) = (
        built.read("dam_break_zheng2012.toml").unwrap(),
        from_dir.read("dam_break_zheng2012.toml").unwrap(),
    );
    assert_eq!(a.1, b.1);
    let e = built.load("no_such.toml", &[]).unwrap_err().to_string();
    assert!(
        e.contains("no_such.toml") && e.contains("not a scene built into"),
        "{e}"
    );
}

/// A JSON scene may name its schema for editors (`$schema`); it is ignored.
#[test]
fn a_json_scene_may_name_its_schema() {
    let json = r#"{"$schema": "../../schemas/scene.schema.json", "run": {"end_time_s": 0.1},
        "tank": {"length_m": 0.5, "height_m": 0.3}, "fluid": [{"width_m": 0.1, "height_m": 0.2}]}"#;
    Scene::from_text(Path::new("s.json"), json, &[]).unwrap_or_else(|e| panic!("{e}"));
}

fn minimal() -> String {
    "[run]\nend_time_s = 0.1\n[tank]\nlength_m = 0.5\nheight_m = 0.3\n[[fluid]]\nwidth_m = 0.1\nheight_m = 0.2\n".into()
}

fn err(text: &str, sets: &[&str]) -> String {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    Scene::from_text(Path::new("bad.toml"), text, &sets)
        .unwrap_err()
        .to_string()
}

#[test]
fn bad_scenes_are_rejected_naming_file_field_and_reason() {
    let m = minimal();
    let cases: Vec<(String, Vec<&str>, &str)> = vec![
        (m.clone(), vec!["sph.dx_m=-1"], "sph.dx_m"),
        (m.clone(), vec!["sph.h_over_dx=7"], "sph.h_over_dx"),
        (m.clone(), vec!["fluid.0.width_m=2"], "fluid[0].x_m"),
        (m.clone(), vec!["sph.boundary={method=\"dynamic_boundary\",layers=1}"], "sph.boundary.layers"),
        (m.clone(), vec!["sph.free_surface={method=\"koshizuka1996\",beta=1.5}"], "sph.free_surface.beta"),
        (m.clone(), vec!["sph.dx_m=1e-6"], "sph.dx_m"),
        (m.clone(), vec!["sph.activity={method=\"held_ahead_of_wave_front\"}"], "sph.activity"),
        (m.clone(), vec!["sph.density_bounds=[1.1, 1.2]"], "sph.density_bounds"),
        (m.clone(), vec!["sph.max_lost_fraction=1.0"], "sph.max_lost_fraction"),
        (m.clone(), vec!["sph.max_lost_fraction=-0.1"], "sph.max_lost_fraction"),
        (m.clone() + "[[probes]]\nname = \"a\"\nkind = \"surge_front\"\n[[probes]]\nname = \"a\"\nkind = \"column_height\"\n", vec![], "probes[1].name"),
        (m.clone() + "[[probes]]\nname = \"p\"\nkind = \"pressure\"\nx_m = 9\ny_m = 0\n", vec![], "probes[0].x_m"),
        (m.replace("[[fluid]]\nwidth_m = 0.1\nheight_m = 0.2\n", ""), vec![], "fluid"),
        (m.clone() + "bogus = 1\n", vec![], "bogus"),
        (m.clone() + "[[probes]]\nname = \"f\"\nkind = \"surge_front\"\n[[references]]\nprobe = \"g\"\nfile = \"wall_pressure/buchner2002_P1.csv\"\n", vec![], "references[0].probe"),
        (m.clone() + "[[probes]]\nname = \"f\"\nkind = \"surge_front\"\n[[references]]\nprobe = \"f\"\nfile = \"mine.csv\"\n", vec![], "references[0].file"),
        (m.clone() + "[[probes]]\nname = \"f\"\nkind = \"surge_front\"\n[[references]]\nprobe = \"f\"\nfile = \"wall_pressure/buchner2002_P1.csv\"\n", vec![], "drawn beside a `pressure` probe"),
        (m.replace("end_time_s = 0.1", "end_time_s = \"soon\""), vec![], "end_time_s"),
        (m.clone(), vec!["sph.kernel=\"gaussian\""], "gaussian"),
        (m.clone(), vec!["nodot"], "key.path=value"),
        (m.clone(), vec!["sponge={x_start_m=2.0}"], "sponge.x_start_m"),
        (m.clone(), vec!["sponge={x_start_m=0.2,strength_per_s=-1}"], "sponge.strength_per_s"),
        (m.clone(), vec!["paddle={x_rest_m=0.001}"], "paddle.x_rest_m"),
        (m.clone(), vec!["paddle={x_rest_m=0.2}"], "fluid[0].x_m"),
        (m.clone(), vec!["paddle={x_rest_m=0.05,motion={method=\"solitary_goring1978\",wave_height_m=0.5}}"], "paddle.motion.wave_height_m"),
        (m.clone(), vec!["fluid.0.x_m=0.1", "paddle={x_rest_m=0.1,kind=\"flap\",motion={method=\"solitary_goring1978\",wave_height_m=0.02}}"], "paddle.kind"),
        (m.clone(), vec!["fluid.0.x_m=0.1", "paddle={x_rest_m=0.1,motion={method=\"irregular_cycles\",blending=\"none\",cycles=[{amplitude_m=0.01,period_s=1.0}]}}"], "paddle.allow_discontinuous"),
        (m.clone(), vec!["fluid.0.x_m=0.1", "paddle={x_rest_m=0.1,motion={method=\"irregular_cycles\",cycles=[]}}"], "paddle.motion.cycles"),
        (m.clone(), vec!["run.end_time_s=5", "fluid.0.x_m=0.1", "paddle={x_rest_m=0.1,motion={method=\"regular_biesel\",wave_height_m=0.19,period_s=1.0}}"], "paddle.x_rest_m"),
        (m.clone(), vec!["fluid.0.x_m=0.1", "paddle={x_rest_m=0.1,motion={method=\"time_series\",file=\"missing.csv\"}}"], "paddle.motion.file"),
        (m.clone(), vec!["fluid.0.x_m=0.1", "paddle={x_rest_m=0.1,motion={method=\"spectrum\",spectrum={shape=\"jonswap\",gamma=50},significant_height_m=0.01,peak_period_s=1}}"], "paddle.motion.spectrum.gamma"),
        (m.clone() + "[[probes]]\nname = \"r\"\nkind = \"runup\"\nmin_depth_m = -0.01\n", vec![], "probes[0].min_depth_m"),
        (m.clone() + "[[probes]]\nname = \"r\"\nkind = \"runup\"\nmin_depth_m = nan\n", vec![], "probes[0].min_depth_m"),
        (m.clone() + "[[probes]]\nname = \"r\"\nkind = \"runup\"\nmin_depth_m = inf\n", vec![], "probes[0].min_depth_m"),
        (m.clone() + "[[probes]]\nname = \"r\"\nkind = \"runup\"\nshoreline = \"highest_particle\"\nmin_depth_m = 0.01\n", vec![], "probes[0].min_depth_m"),
        (m.clone() + "[beach]\nx_toe_m = 0.2\none_in = 3\nwall_shear = \"sticky\"\n", vec![], "sticky"),
    ];
    for (text, sets, field) in cases {
        let e = err(&text, &sets);
        assert!(
            e.contains("bad.toml") && e.contains(field),
            "{sets:?}: `{e}` should name bad.toml and {field}"
        );
    }
}

#[test]
fn a_command_horizon_must_be_positive_and_finite_and_defaults_to_10_s() {
    let m = minimal();
    let external = |h: &str| format!("paddle={{x_rest_m=0.1,motion={{method=\"external\"{h}}}}}");
    for h in ["0", "-1", "inf", "nan"] {
        let e = err(
            &m,
            &["fluid.0.x_m=0.1", &external(&format!(",horizon_s={h}"))],
        );
        assert!(
            e.contains("bad.toml")
                && e.contains("paddle.motion.horizon_s")
                && e.contains("positive"),
            "horizon_s = {h}: {e}"
        );
    }
    let s = Scene::from_text(
        Path::new("ok.toml"),
        &m,
        &["fluid.0.x_m=0.1".into(), external("")],
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let limits = s.paddle_motion.command_limits(0.0).unwrap();
    assert_eq!(
        limits.horizon_s,
        crate::sph::paddle::DEFAULT_COMMAND_HORIZON_S
    );
    assert_eq!(limits.horizon_s, 10.0);
}

#[test]
fn paddle_series_files_are_read_or_refused_naming_the_row() {
    let dir = std::env::temp_dir().join(format!("sphflume-series-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let scene = dir.join("s.toml");
    let with = |csv: &str, extra: &str| {
        std::fs::write(dir.join("p.csv"), csv).unwrap();
        let text = minimal()
            + &format!("[paddle]\nx_rest_m = 0.1\nmotion = {{ method = \"time_series\", file = \"p.csv\"{extra} }}\n");
        Scene::from_text(&scene, &text, &["fluid.0.x_m=0.1".into()]).map_err(|e| e.to_string())
    };
    let ok = with("t_s,x_m\n0,0\n0.05,0.001\n0.1,0.002\n", "").unwrap();
    match &ok.paddle_motion {
        PaddleMotion::TimeSeries { samples, .. } => assert_eq!(samples.len(), 3),
        m => panic!("{m:?}"),
    }
    let e = with("0,0.01\n0.1,0.01\n", ", on_discontinuity = \"reject\"").unwrap_err();
    assert!(e.contains("row 1") && e.contains("not at rest"), "{e}");
    // The same signal is accepted when it may be ramped in.
    with("0,0.01\n0.1,0.01\n", "").unwrap();
    let e = with("0,0\n0.1,0.001\n0.05,0.002\n", "").unwrap_err();
    assert!(e.contains("line 3") && e.contains("not after"), "{e}");
    let e = with("0,0\n0.1,abc\n", "").unwrap_err();
    assert!(e.contains("line 2"), "{e}");
    let e = with("0,0\n0.1,-0.3\n", "").unwrap_err();
    assert!(
        e.contains("paddle.x_rest_m"),
        "travel past the room behind/ahead: {e}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn overrides_reach_nested_fields_and_array_elements() {
    let s = Scene::from_text(
        Path::new("ok.toml"),
        &minimal(),
        &[
            "sph.dx_m=0.01".into(),
            "fluid.0.width_m=0.2".into(),
            "sph.boundary.method=\"dynamic_boundary\"".into(),
        ],
    )
    .unwrap();
    assert_eq!(s.params.dx_m, 0.01);
    assert_eq!(s.geometry.fluid[0].width_m, 0.2);
    assert!(matches!(
        s.params.boundary,
        BoundaryMethod::DynamicBoundary { layers: 3 }
    ));
    // Defaults resolved: c0 = 10 √(2 g H).
    assert!((s.params.c0_m_s - 10.0 * (2.0f64 * 9.81 * 0.2).sqrt()).abs() < 1e-12);
}

/// A `runup` probe reads the shoreline a run-up wire sees unless told otherwise; a beach is at rest unless told.
#[test]
fn a_runup_probe_defaults_to_a_min_depth_shoreline_and_a_beach_to_at_rest() {
    use crate::sph::{ProbeKind, Shoreline, WallShear};
    let text = minimal()
        + "[beach]\nx_toe_m = 0.2\none_in = 3\n[[probes]]\nname = \"r\"\nkind = \"runup\"\n\
           [[probes]]\nname = \"s\"\nkind = \"runup\"\nmin_depth_m = 0.002\n\
           [[probes]]\nname = \"u\"\nkind = \"runup\"\nshoreline = \"highest_particle\"\n";
    let s = Scene::from_text(Path::new("r.toml"), &text, &[]).unwrap_or_else(|e| panic!("{e}"));
    let kinds: Vec<&ProbeKind> = s.probes.iter().map(|p| &p.kind).collect();
    assert_eq!(
        kinds,
        [
            &ProbeKind::Runup {
                shoreline: Shoreline::MinDepth { min_depth_m: 0.01 }
            },
            &ProbeKind::Runup {
                shoreline: Shoreline::MinDepth { min_depth_m: 0.002 }
            },
            &ProbeKind::Runup {
                shoreline: Shoreline::HighestParticle
            },
        ]
    );
    assert_eq!(s.geometry.tank.beach.unwrap().wall_shear, WallShear::AtRest);
    let sets = ["beach.wall_shear=\"no_slip_adami2012\"".to_string()];
    let s = Scene::from_text(Path::new("r.toml"), &text, &sets).unwrap();
    assert_eq!(
        s.geometry.tank.beach.unwrap().wall_shear,
        WallShear::NoSlipAdami2012
    );
}
