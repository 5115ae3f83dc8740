//! The real `sphflume` binary: outputs, overrides, bad input, failures, and bit-identical results across
//! thread counts.

mod common;

use common::{assert_nothing_finished, bin, root, run, run_scene, seed_scene, tmp};
use std::path::Path;

#[test]
fn run_writes_series_and_summary() {
    let out = tmp("run");
    let o = run_scene(
        &seed_scene(),
        &out,
        &[
            "--set",
            "run.end_time_s=0.02",
            "--set",
            "run.output_interval_s=0.005",
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("series.csv") && stdout.contains("summary.json"),
        "{stdout}"
    );
    let csv = std::fs::read_to_string(out.join("series.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next(),
        Some("t,front,column_height,p_bed_back,force_left")
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 5);
    assert_eq!(
        rows.iter().map(|r| r[0]).collect::<Vec<_>>(),
        vec![0.0, 0.005, 0.01, 0.015, 0.02]
    );
    assert_eq!(rows[0][1], 0.1, "front starts at the column's width");
    assert!(rows[4][1] > 0.1, "the front advances");
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    for key in [
        "particles",
        "fluid_particles",
        "steps",
        "sim_time_s",
        "wall_time_s",
        "particle_steps_per_s",
        "threads",
        "probes",
    ] {
        assert!(s.get(key).is_some(), "summary lacks {key}");
    }
    assert_eq!(s["fluid_particles"], 800);
    assert_eq!(s["sim_time_s"], 0.02);
    assert_eq!(s["probes"][0]["name"], "front");
    assert_eq!(s["probes"][0]["kind"], "surge_front");
    assert_eq!(s["probes"][2]["unit"], "Pa");
    assert_eq!(s["version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(s["scene_fingerprint"].as_str().map(str::len), Some(16));
    assert!(!out.join("series.csv.partial").exists());
    // The charts and the laboratory curve the scene names beside its front.
    assert!(stdout.contains("charts: "), "{stdout}");
    for chart in ["surge_front", "column_height", "pressure", "wall_force"] {
        for ext in ["svg", "png"] {
            let f = out.join(format!("plots/{chart}.{ext}"));
            assert!(
                std::fs::metadata(&f)
                    .map(|m| m.len() > 1000)
                    .unwrap_or(false),
                "{f:?}"
            );
        }
    }
    let lab = std::fs::read_to_string(out.join("reference/front.csv")).unwrap();
    assert!(
        lab.contains("Martin & Moyce (1952), n² = 2") && lab.contains("t_s,value_m"),
        "{lab}"
    );
    // `plot` redraws them from the directory alone; a directory that is not a run is refused naming the file.
    let o = run(&[
        "plot",
        out.to_str().unwrap(),
        "--out",
        out.join("again").to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.join("again/surge_front.svg").exists());
    let o = run(&["plot", out.join("again").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("summary.json"));
}

#[test]
fn same_scene_gives_bit_identical_series_on_one_and_two_threads_and_run_to_run() {
    let mut series = vec![];
    for (k, threads) in ["1", "2", "2"].iter().enumerate() {
        let out = tmp(&format!("det{k}"));
        let o = run_scene(
            &seed_scene(),
            &out,
            &["--threads", threads, "--set", "run.end_time_s=0.05"],
        );
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        series.push(std::fs::read(out.join("series.csv")).unwrap());
    }
    assert!(series[0].len() > 1000);
    assert!(series[0] == series[1], "1 and 2 threads differ");
    assert!(series[1] == series[2], "two runs on 2 threads differ");
}

/// Runs shipped scene `name` with `sets` on 1 and on 2 threads; asserts that the series are bit-identical and
/// that the paddle (the series' last column) moved the water, its force changing from the hydrostatic start.
/// Returns the series. Each call's outputs go to folders of their own (two tests may run the same scene at once).
fn paddle_series_on_one_and_two_threads(name: &str, sets: &[&str]) -> String {
    static CALLS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let call = CALLS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let scene = root()
        .join("examples/scenes")
        .join(name)
        .display()
        .to_string();
    let mut series = vec![];
    for threads in ["1", "2"] {
        let out = tmp(&format!("{name}-{call}-{threads}"));
        let mut args = vec!["--threads", threads];
        for s in sets {
            args.extend(["--set", s]);
        }
        let o = run_scene(&scene, &out, &args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        series.push(std::fs::read_to_string(out.join("series.csv")).unwrap());
    }
    assert!(series[0] == series[1], "{name}: 1 and 2 threads differ");
    let force: Vec<f64> = series[0]
        .lines()
        .skip(1)
        .map(|l| l.rsplit(',').next().unwrap().parse().unwrap())
        .collect();
    assert!(
        force
            .iter()
            .any(|&f| (f - force[0]).abs() > 0.05 * force[0].abs()),
        "{force:?}"
    );
    series.swap_remove(0)
}

/// The paddle and the surface gauges too: a coarse solitary wave, 1 thread against 2.
#[test]
fn paddle_run_is_bit_identical_on_one_and_two_threads() {
    let series = paddle_series_on_one_and_two_threads(
        "solitary_zheng2012.toml",
        &[
            "sph.dx_m=0.01",
            "sph.h_over_dx=1.3",
            "sph.kernel=\"cubic_spline\"",
            "sph.boundary={method=\"mirror_particles\",layers=3}",
            "run.end_time_s=1.0",
            "run.output_interval_s=0.02",
        ],
    );
    assert_eq!(
        series.lines().next(),
        Some("t,eta_1.5m,eta_2.5m,eta_3.5m,paddle_force")
    );
}

/// The leapfrog, with its rates carried from step to step, and still water held ahead of the wave: the breaking
/// beach scene (which uses both) at dx = 0.01 m, 1 thread against 2.
#[test]
fn leapfrog_beach_run_is_bit_identical_on_one_and_two_threads() {
    let series = paddle_series_on_one_and_two_threads(
        "beach_runup_zheng2012.toml",
        &[
            "sph.dx_m=0.01",
            "run.end_time_s=0.6",
            "run.output_interval_s=0.02",
        ],
    );
    assert_eq!(series.lines().count(), 32, "a header and 31 rows");
}

/// Particle shifting folded into the leapfrog's force pass (the regular-wave scene's): 1 thread against 2,
/// coarse, with the surface moving.
#[test]
fn folded_shift_regular_wave_run_is_bit_identical_on_one_and_two_threads() {
    coarse_regular_wave_on_one_and_two_threads(&[]);
}

/// Particle shifting with the Taylor correction (a gather over neighbour rows of its own, like the forces): 1
/// thread against 2, coarse, with the surface moving.
#[test]
fn shifted_regular_wave_run_is_bit_identical_on_one_and_two_threads() {
    coarse_regular_wave_on_one_and_two_threads(&[
        "sph.particle_shifting={method=\"lind2012\",taylor_correction=true}",
    ]);
}

/// The regular-wave scene at dx = 0.04 m for 1.5 s, with `extra` settings, bit-identical on 1 and 2 threads.
fn coarse_regular_wave_on_one_and_two_threads(extra: &[&str]) {
    let mut sets = vec![
        "sph.dx_m=0.04",
        "paddle.x_rest_m=0.4",
        "fluid.0.x_m=0.4",
        "fluid.0.width_m=15.8",
        "run.end_time_s=1.5",
        "run.output_interval_s=0.05",
    ];
    sets.extend(extra);
    let series = paddle_series_on_one_and_two_threads("regular_zheng2012.toml", &sets);
    assert_eq!(series.lines().count(), 32, "a header and 31 rows");
}

#[test]
fn bad_scene_exits_nonzero_naming_file_and_field_and_writes_nothing_finished() {
    let out = tmp("bad");
    let scene = out.join("bad.toml");
    let text = std::fs::read_to_string(seed_scene())
        .unwrap()
        .replace("dx_m = 0.005", "dx_m = -0.005");
    std::fs::write(&scene, text).unwrap();
    let o = run_scene(scene.to_str().unwrap(), &out.join("o"), &[]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("bad.toml") && err.contains("sph.dx_m") && err.contains("positive"),
        "{err}"
    );
    assert_nothing_finished(&out.join("o"));

    std::fs::write(&scene, "[run]\nend_time_s = 1\n[tank]\nlength_m = 1\n").unwrap();
    let o = run_scene(scene.to_str().unwrap(), &out.join("o"), &[]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("bad.toml") && err.contains("height_m"),
        "{err}"
    );

    let o = run(&["run", out.join("missing.toml").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("missing.toml"));
}

#[test]
fn a_blow_up_exits_nonzero_with_failure_json_and_partial_series() {
    let out = tmp("blowup");
    // The old finished outputs of an earlier run must not survive a failed one.
    std::fs::write(out.join("summary.json"), "{}").unwrap();
    let o = run_scene(
        &seed_scene(),
        &out,
        &["--set", "sph.time_step={method=\"fixed\",dt_s=0.01}"],
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(3), "{err}");
    assert!(err.contains("simulation failed at t ="), "{err}");
    assert_nothing_finished(&out);
    let f: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("failure.json")).unwrap()).unwrap();
    assert!(
        f["time_s"].is_number() && f["stage"].is_string() && f["failure"]["kind"].is_string(),
        "{f}"
    );
    assert!(out.join("series.csv.partial").exists());
}

#[test]
fn set_overrides_change_the_run() {
    let out = tmp("set");
    let o = run_scene(
        &seed_scene(),
        &out,
        &[
            "--set",
            "run.end_time_s=0.005",
            "--set",
            "sph.dx_m=0.01",
            "--set",
            "sph.boundary.method=\"dynamic_boundary\"",
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["fluid_particles"], 200);
    assert_eq!(s["dx_m"], 0.01);
}

#[test]
fn help_explains_the_commands() {
    let o = run(&["run", "--help"]);
    let h = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success());
    for word in ["--out", "--threads", "--set", "series.csv", "summary.json"] {
        assert!(h.contains(word), "run --help lacks {word}");
    }
    let o = run(&["check", &seed_scene()]);
    assert!(o.status.success());
    // In the scene's words and units: no float noise, no Rust debug structures.
    let c = String::from_utf8_lossy(&o.stdout);
    for words in [
        "valid",
        "h = 0.006 m (1.2 dx)",
        "walls: mirror_particles, layers = 3",
        "probe front: surge_front (m)",
        "reference beside front: Martin & Moyce (1952), n² = 2",
    ] {
        assert!(c.contains(words), "check lacks {words:?}:\n{c}");
    }
    assert!(!c.contains('{') && !c.contains("00000000"), "{c}");
    let o = run(&["plot", "--help"]);
    assert!(o.status.success() && String::from_utf8_lossy(&o.stdout).contains("DIR/plots"));
}

#[test]
fn a_closed_stdout_is_not_a_panic() {
    // `sphflume schema | head -1`: the reader goes away before the writer is done.
    let mut child = bin()
        .arg("schema")
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// `--target-error` reads the committed dam-break sweep: 5 % is first met at 20 particles per column height
/// (dx = 0.01 m, error 4.19 % on the laboratory's clock; 0.02 m gives 12.9 %), so the seed's 0.2 m column runs at
/// dx = 0.01 m and a 0.4 m column at 0.02 m.
#[test]
fn target_error_picks_the_coarsest_spacing_of_the_sweep_that_meets_it() {
    let sweep = root().join("docs/sweep_dam_break/sweep.json");
    let sweep = sweep.to_str().unwrap();
    let summary_dx = |out: &Path| -> f64 {
        let s: serde_json::Value =
            serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
        s["dx_m"].as_f64().unwrap()
    };
    let short = ["--set", "run.end_time_s=0.01", "--quiet"];
    let out = tmp("target-error");
    let o = run_scene(
        &seed_scene(),
        &out,
        &[&short[..], &["--target-error", "0.05", "--sweep", sweep]].concat(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(summary_dx(&out), 0.01);
    let o = run_scene(
        &seed_scene(),
        &out,
        &[
            &short[..],
            &[
                "--set",
                "fluid.0.height_m=0.4",
                "--set",
                "fluid.0.width_m=0.2",
                "--set",
                "tank.height_m=0.6",
            ],
            &["--target-error", "0.05", "--sweep", sweep],
        ]
        .concat(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(summary_dx(&out), 0.02);
    // Unmet: exit 2 with the best the sweep reached; a sweep is required.
    let o = run_scene(
        &seed_scene(),
        &tmp("target-error-unmet"),
        &[&short[..], &["--target-error", "0.001", "--sweep", sweep]].concat(),
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no resolution of the sweep meets it"));
    let o = run_scene(
        &seed_scene(),
        &tmp("target-error-nosweep"),
        &["--target-error", "0.02"],
    );
    assert_eq!(o.status.code(), Some(2));
}

/// A run pays only for what its scene names: the summary's `work` and `stage_seconds` show no sponge stage, no
/// mirror particles, no viscosity terms and no probes unless the scene has them.
#[test]
fn a_run_costs_only_what_its_scene_names() {
    let summary = |extra: &[&str]| -> serde_json::Value {
        let out = tmp("work");
        let mut args = vec!["--quiet", "--set", "run.end_time_s=0.02"];
        args.extend_from_slice(extra);
        let o = run_scene(&seed_scene(), &out, &args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap()
    };
    let bare = summary(&[
        "--set",
        "probes=[]",
        "--set",
        "references=[]",
        "--set",
        "sph.boundary={method=\"dynamic_boundary\",layers=3}",
        "--set",
        "sph.artificial_viscosity_alpha=0",
        "--set",
        "sph.kinematic_viscosity_m2_s=0",
    ]);
    let w = &bare["work"];
    assert_eq!(w["mirror_particles"], 0);
    assert_eq!(w["viscosity_terms"], false);
    assert_eq!(w["sponge"], false);
    assert_eq!(w["probes"], 0);
    assert_eq!(w["held_particle_steps"], 0);
    assert!(bare["stage_seconds"].get("sponge").is_none());
    let named = summary(&["--set", "sponge={x_start_m=0.4,strength_per_s=5.0}"]);
    let w = &named["work"];
    assert!(w["mirror_particles"].as_u64().unwrap() > 0);
    assert_eq!(w["viscosity_terms"], true);
    assert_eq!(w["sponge"], true);
    assert_eq!(w["probes"], 4);
    assert!(named["stage_seconds"]["sponge"].as_f64().unwrap() > 0.0);
    assert!(named["stage_seconds"]["probes"].as_f64().unwrap() > 0.0);
}

/// The seed's dam break in a tank 0.22 m high and 0.25 m long: the surge climbs the far wall and over the top.
/// Each particle that leaves is removed and counted (summary.json, every recorded `status`), and the run ends.
#[test]
fn splashes_over_the_top_are_counted_in_the_summary_and_the_recording() {
    let out = tmp("splash");
    let rec = out.join("run.mcap");
    let sets = "sph.dx_m=0.01 tank.length_m=0.25 tank.height_m=0.22 run.end_time_s=0.4 \
                run.output_interval_s=0.02 sph.max_lost_fraction=0.5";
    let mut args = vec!["--quiet", "--record", rec.to_str().unwrap()];
    args.extend(sets.split(' ').flat_map(|s| ["--set", s]));
    let o = run_scene(&seed_scene(), &out, &args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    let lost = s["lost_fluid_particles"].as_u64().unwrap();
    assert!(lost > 0, "{s}");
    assert_eq!(s["fluid_particles"].as_u64().unwrap() + lost, 200, "{s}");
    assert!(String::from_utf8_lossy(&o.stdout).contains(&format!("{lost} fluid particles left")));
    let statuses: Vec<u64> = sphflume::record::read(&rec)
        .unwrap()
        .messages
        .iter()
        .filter(|m| m.topic == "/status")
        .map(|m| {
            serde_json::from_slice::<serde_json::Value>(&m.data).unwrap()["lost_particles"]
                .as_u64()
                .unwrap()
        })
        .collect();
    assert_eq!(
        (statuses[0], statuses.last().copied()),
        (0, Some(lost)),
        "{statuses:?}"
    );
    assert!(statuses.windows(2).all(|w| w[0] <= w[1]), "{statuses:?}");
}
