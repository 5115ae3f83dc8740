//! The real `sphflume` binary stopped and resumed: checkpoints give a run bit-identical to one never stopped,
//! and a checkpoint of another scene, version or a damaged one is refused with the reason.

mod common;

use common::{assert_nothing_finished, root, run_scene, seed_scene, tmp};
use std::path::Path;

/// `run --checkpoint/--stop-at/--resume` on a paddle scene: stopped after several rows and resumed (once, and
/// twice in a chain), every finished series.csv and final state is bit-identical to the run never stopped.
#[test]
fn a_run_stopped_at_any_row_and_resumed_from_its_checkpoint_is_bit_identical() {
    let out = tmp("resume");
    let scene = root()
        .join("examples/scenes/cosim_flume.toml")
        .display()
        .to_string();
    let set = [
        "--set",
        "run.end_time_s=0.06",
        "--set",
        "run.output_interval_s=0.01",
        "--set",
        "paddle.motion={method=\"solitary_goring1978\",wave_height_m=0.02}",
        "--quiet",
    ];
    let full = out.join("full");
    let ck_full = out.join("full.ck");
    let mut args = set.to_vec();
    args.extend(["--checkpoint", ck_full.to_str().unwrap()]);
    let o = run_scene(&scene, &full, &args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let series = std::fs::read(full.join("series.csv")).unwrap();
    let final_state = std::fs::read(&ck_full).unwrap();

    for (k, stop) in ["0", "0.02", "0.045", "0.05"].iter().enumerate() {
        let dir = out.join(format!("r{k}"));
        let ck = out.join(format!("r{k}.ck"));
        let mut a = set.to_vec();
        a.extend(["--checkpoint", ck.to_str().unwrap(), "--stop-at", stop]);
        let o = run_scene(&scene, &dir, &a);
        let so = String::from_utf8_lossy(&o.stdout);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert!(
            so.contains("stopped after the row") && so.contains("--resume"),
            "{so}"
        );
        assert_nothing_finished(&dir);
        let mut a = set.to_vec();
        a.extend(["--resume", ck.to_str().unwrap()]);
        if k == 1 {
            // A chain: resumed, stopped again, resumed again.
            a.extend(["--checkpoint", ck.to_str().unwrap(), "--stop-at", "0.04"]);
            let o = run_scene(&scene, &dir, &a);
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
            assert_nothing_finished(&dir);
            a = set.to_vec();
            a.extend(["--resume", ck.to_str().unwrap()]);
        }
        a.extend(["--checkpoint", ck.to_str().unwrap()]);
        let o = run_scene(&scene, &dir, &a);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert!(
            std::fs::read(dir.join("series.csv")).unwrap() == series,
            "stopped at {stop}: series.csv differs"
        );
        assert!(
            std::fs::read(&ck).unwrap() == final_state,
            "stopped at {stop}: final state differs"
        );
    }
}

/// A checkpoint of another scene, another version, a damaged one or not one at all is refused, exit code 2,
/// with the reason; nothing finished is written.
#[test]
fn a_checkpoint_of_another_scene_or_version_or_damaged_is_refused_with_the_reason() {
    use sphflume::run::Checkpoint;
    let out = tmp("refuse");
    let scene = seed_scene();
    let set = [
        "--set",
        "sph.dx_m=0.02",
        "--set",
        "run.end_time_s=0.02",
        "--quiet",
    ];
    let ck = out.join("a.ck");
    let mut a = set.to_vec();
    a.extend(["--checkpoint", ck.to_str().unwrap(), "--stop-at", "0.01"]);
    let o = run_scene(&scene, &out.join("a"), &a);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let good = std::fs::read(&ck).unwrap();

    let resume = |file: &Path, extra: &[&str]| {
        let mut a = set.to_vec();
        a.extend_from_slice(extra);
        a.extend(["--resume", file.to_str().unwrap()]);
        let dir = out.join("b");
        let o = run_scene(&scene, &dir, &a);
        assert_eq!(
            o.status.code(),
            Some(2),
            "{}",
            String::from_utf8_lossy(&o.stdout)
        );
        assert_nothing_finished(&dir);
        String::from_utf8_lossy(&o.stderr).to_string()
    };
    // Another scene (another particle spacing).
    let e = resume(&ck, &["--set", "sph.dx_m=0.025"]);
    assert!(e.contains("another scene") && e.contains("a.ck"), "{e}");
    // Another end time.
    let e = resume(&ck, &["--set", "run.end_time_s=0.03"]);
    assert!(e.contains("run.end_time_s"), "{e}");
    // One byte changed.
    let mut bad = good.clone();
    let i = bad.len() / 2;
    bad[i] ^= 0x01;
    let f = out.join("tampered.ck");
    std::fs::write(&f, &bad).unwrap();
    assert!(resume(&f, &[]).contains("checksum"));
    // Cut short.
    std::fs::write(&f, &good[..good.len() - 100]).unwrap();
    assert!(resume(&f, &[]).contains("checksum"));
    // Not a checkpoint.
    std::fs::write(&f, b"hello").unwrap();
    assert!(resume(&f, &[]).contains("not a sphflume checkpoint"));
    // Another version (re-encoded with a valid checksum).
    let mut c = Checkpoint::decode(&good).unwrap();
    c.version = "0.0.1-other".into();
    std::fs::write(&f, c.encode()).unwrap();
    let e = resume(&f, &[]);
    assert!(
        e.contains("0.0.1-other") && e.contains("version that wrote it"),
        "{e}"
    );
    // A valid checkpoint whose flume state is of another format.
    let mut c = Checkpoint::decode(&good).unwrap();
    c.flume.truncate(10);
    std::fs::write(&f, c.encode()).unwrap();
    assert!(resume(&f, &[]).contains("flume state is refused"));
    // And the good one resumes.
    let mut a = set.to_vec();
    a.extend(["--resume", ck.to_str().unwrap()]);
    let o = run_scene(&scene, &out.join("c"), &a);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}
