//! The zenoh node in process: a node and a controller session on loopback, each test on its own port.
//! (The one test binary that uses zenoh; the Python tests drive the real `sphflume serve`.)

use sphflume::bus::{Client, NetOptions, Node, NodeOptions};
use sphflume::cosim::ProbeValue;
use sphflume::wire::{GaugesMsg, Mode, PaddleCmdMsg, StatusMsg, Topic, WallLoadsMsg};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

const T: Duration = Duration::from_secs(10);

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .map(|a| a.port())
        .expect("a free loopback port")
}

fn scene_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenes/cosim_flume.toml")
}

fn tmp(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join("bus");
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

/// A node of the co-simulation scene and a client connected to it.
fn node(id: &str, mode: Mode, record: Option<PathBuf>, paused: bool) -> (Node, Client) {
    node_of(&scene_path(), id, mode, record, paused)
}

/// A node of the scene at `path` and a client connected to it.
fn node_of(
    path: &Path,
    id: &str,
    mode: Mode,
    record: Option<PathBuf>,
    paused: bool,
) -> (Node, Client) {
    let (scene, info) =
        sphflume::record::load_scene(path, &[], None).unwrap_or_else(|e| panic!("{e}"));
    let port = free_port();
    let endpoint = format!("tcp/127.0.0.1:{port}");
    let node = Node::start(
        scene,
        info,
        NodeOptions {
            id: id.into(),
            mode,
            net: NetOptions {
                listen: vec![endpoint.clone()],
                ..Default::default()
            },
            record,
            record_particles_s: Some(0.1),
            snapshots: None,
            start_paused: paused,
            status_every: Duration::from_millis(200),
        },
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let client = Client::connect(
        id,
        &NetOptions {
            connect: vec![endpoint],
            ..Default::default()
        },
    )
    .unwrap_or_else(|e| panic!("{e}"));
    client.wait_for_node(T).unwrap_or_else(|e| panic!("{e}"));
    (node, client)
}

/// The first `status` published from now on that `pred` accepts.
fn status_where(c: &Client, pred: impl Fn(&StatusMsg) -> bool) -> StatusMsg {
    let status_rx = c.subscribe(Topic::Status, 64).unwrap();
    let deadline = Instant::now() + T;
    loop {
        let bytes = status_rx
            .rx
            .recv_timeout(deadline.saturating_duration_since(Instant::now()))
            .expect("a status within the timeout");
        let st: StatusMsg = serde_json::from_slice(&bytes).unwrap();
        if pred(&st) {
            return st;
        }
    }
}

#[test]
fn lockstep_applies_commands_counts_rejections_and_replays_bit_identically() {
    let rec = tmp("lockstep.mcap");
    let (node, c) = node("lock", Mode::Lockstep, Some(rec.clone()), false);

    let state = c.control("state", None, T).unwrap();
    assert!(state.ok);
    let scene = state.scene.unwrap();
    assert!(scene.takes_commands);
    assert_eq!(scene.interval_s, 0.02);

    // A smooth stroke, commanded one interval ahead of each step.
    let mut t = 0.0;
    let mut last = None;
    for k in 1..=15 {
        let tc = 0.02 * k as f64;
        let w = 2.0 * std::f64::consts::PI;
        c.command(&PaddleCmdMsg::new(
            tc,
            0.01 * (w * tc).sin(),
            0.01 * w * (w * tc).cos(),
        ))
        .unwrap();
        let r = c.step(None, T).unwrap();
        assert!(r.ok, "{:?}", r.error);
        let o = r.outputs.unwrap();
        assert!(o.t_s > t);
        t = o.t_s;
        last = Some(o);
    }
    let o = last.unwrap();
    assert!((o.t_s - 0.3).abs() < 1e-9, "{}", o.t_s);
    // The paddle reached the last command exactly (it was for this time).
    assert!((o.paddle_x_m - 0.01 * (2.0 * std::f64::consts::PI * 0.3).sin()).abs() < 1e-9);
    let kinds: Vec<(&str, &str)> = o
        .probes
        .iter()
        .map(|p| (p.kind.as_str(), p.unit.as_str()))
        .collect();
    assert_eq!(
        kinds,
        [
            ("surface_elevation", "m"),
            ("surface_elevation", "m"),
            ("surface_elevation", "m"),
            ("pressure", "Pa"),
            ("wall_force", "N/m"),
            ("paddle_force", "N/m")
        ]
    );

    // Bad input: malformed, mistyped, late, over-travel, non-finite cannot be sent as JSON (it is malformed).
    c.put_raw(b"{not json").unwrap();
    c.put_raw(br#"{"schema":"sphflume.paddle_cmd.v1","t_s":"later","x_m":0,"u_m_s":0}"#)
        .unwrap();
    c.command(&PaddleCmdMsg::new(0.1, 0.0, 0.0)).unwrap(); // in the past
    c.command(&PaddleCmdMsg::new(0.5, 0.5, 0.0)).unwrap(); // over the 0.1 m travel
    let r = c.step(Some(0.04), T).unwrap();
    assert!(r.ok);
    // Bad control requests are refused with a reason and the node keeps serving.
    for payload in [
        br#"{"schema":"sphflume.step_request.v1","h_s":-1}"#.to_vec(),
        br#"{"schema":"sphflume.step_request.v1","h_s":1e9}"#.to_vec(),
        b"nonsense".to_vec(),
    ] {
        let r = c.control("step", Some(payload), T).unwrap();
        assert!(!r.ok);
        assert!(r.error.unwrap().starts_with("ctl/step"));
    }
    let r = c.step(None, T).unwrap();
    assert!(r.ok);
    let status = status_where(&c, |_| true);
    assert_eq!(status.mode, Mode::Lockstep);
    assert_eq!(status.sim.accepted_commands, 15);
    let rej = &status.sim.rejected_commands;
    assert_eq!(rej.get("malformed"), Some(&2), "{rej:?}");
    assert_eq!(rej.get("not_after"), Some(&1), "{rej:?}");
    assert_eq!(rej.get("travel"), Some(&1), "{rej:?}");
    assert_eq!(rej.values().sum::<u64>(), 4);
    assert!(status.last_error.is_some());
    assert_eq!(status.dropped_inbound, 0);

    // Reset goes back to t = 0 and is recorded, so that replay repeats it.
    let r = c.control("reset", None, T).unwrap();
    assert!(r.ok && r.t_s == 0.0);
    c.command(&PaddleCmdMsg::new(0.04, 0.002, 0.05)).unwrap();
    for _ in 0..3 {
        assert!(c.step(None, T).unwrap().ok);
    }
    drop(c);
    node.stop().unwrap();

    let recording = sphflume::record::read(&rec).unwrap();
    assert!(recording.truncated.is_none(), "{:?}", recording.truncated);
    let count = |t: Topic| {
        recording
            .messages
            .iter()
            .filter(|m| m.topic == t.mcap_topic())
            .count()
    };
    assert_eq!(count(Topic::PaddleCmd), 18);
    assert_eq!(count(Topic::Rejected), 2);
    assert_eq!(count(Topic::ControlEvents), 1);
    assert!(count(Topic::Particles) >= 4);
    let report = sphflume::record::drive(&rec).unwrap();
    assert_eq!(report.commands, 18);
    assert_eq!(report.resets, 1);
    assert!(report.outputs_compared >= 2 * 20, "{report:?}");
    assert!(report.bit_identical, "{report:?}");
    assert_eq!(report.max_abs_difference, 0.0);
}

/// Issue 25: a finite but absurd time (1e308) used to be accepted and then hold every later command back as
/// `not_after`, in a message of 309 digits. Now it is refused beyond the scene's horizon (10 s by default), the
/// next good command is taken and met, and replay refuses it the same way.
#[test]
fn an_absurd_command_time_is_refused_beyond_the_horizon_and_does_not_lock_the_paddle() {
    let rec = tmp("horizon.mcap");
    let (node, c) = node("horizon", Mode::Lockstep, Some(rec.clone()), false);
    assert!(c.step(None, T).unwrap().ok);
    c.command(&PaddleCmdMsg::new(1e308, 0.0, 0.0)).unwrap();
    c.command(&PaddleCmdMsg::new(0.06, 0.002, 0.0)).unwrap();
    let mut last = None;
    for _ in 0..2 {
        let r = c.step(None, T).unwrap();
        assert!(r.ok, "{:?}", r.error);
        last = r.outputs;
    }
    let o = last.unwrap();
    assert!((o.t_s - 0.06).abs() < 1e-9, "{}", o.t_s);
    assert!((o.paddle_x_m - 0.002).abs() < 1e-12, "{}", o.paddle_x_m);
    let st = status_where(&c, |s| s.sim.accepted_commands == 1);
    assert_eq!(
        st.sim.rejected_commands.get("beyond_horizon"),
        Some(&1),
        "{:?}",
        st.sim.rejected_commands
    );
    assert_eq!(st.sim.rejected_commands.values().sum::<u64>(), 1);
    let m = st.sim.last_rejection.unwrap();
    assert_eq!(
        m,
        "command time 1e308 s is beyond the horizon: more than 10 s ahead of the present, 0.02 s"
    );
    assert!(st.last_error.unwrap().contains("1e308 s"));
    drop(c);
    node.stop().unwrap();
    let report = sphflume::record::drive(&rec).unwrap();
    assert_eq!(report.commands, 2);
    assert!(report.bit_identical, "{report:?}");
}

#[test]
fn free_mode_runs_pauses_and_resumes() {
    let (node, c) = node("free", Mode::Free, None, true);
    let gauges = c.subscribe(Topic::Gauges, 4096).unwrap();
    let r = c.control("state", None, T).unwrap();
    assert!(r.paused && r.t_s == 0.0);
    // Stepping is for lockstep.
    let r = c.step(None, T).unwrap();
    assert!(!r.ok && r.error.unwrap().contains("lockstep"));
    assert!(c.control("resume", None, T).unwrap().ok);
    let deadline = Instant::now() + T;
    let mut seen = 0;
    while seen < 5 {
        let left = deadline.saturating_duration_since(Instant::now());
        let bytes = gauges.rx.recv_timeout(left).expect("gauges while running");
        let g: sphflume::wire::GaugesMsg = serde_json::from_slice(&bytes).unwrap();
        assert_eq!(g.gauges.len(), 3);
        seen += 1;
    }
    let paused = c.control("pause", None, T).unwrap();
    assert!(paused.ok && paused.paused && paused.t_s > 0.0);
    std::thread::sleep(Duration::from_millis(300));
    let later = c.control("state", None, T).unwrap();
    assert_eq!(later.t_s, paused.t_s, "time moved while paused");
    drop(c);
    node.stop().unwrap();
}

/// Every probe of a scene with every kind (the one `src/record/tests.rs` records with `run`) is published, in
/// `gauges` or `wall/loads`, with its kind and unit, and recorded so that replay compares each.
#[test]
fn every_probe_kind_is_published_with_its_unit_and_recorded() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/scenes/every_probe_kind.toml");
    let scene = sphflume::scene::Scene::load(&path, &[]).unwrap();
    let rec = tmp("every_probe.mcap");
    let (node, c) = node_of(&path, "every", Mode::Lockstep, Some(rec.clone()), false);
    let gauges = c.subscribe(Topic::Gauges, 64).unwrap();
    let loads = c.subscribe(Topic::WallLoads, 64).unwrap();
    assert!(c.control("state", None, T).unwrap().ok);
    let deadline = Instant::now() + T;
    let next = |rx: &std::sync::mpsc::Receiver<Vec<u8>>| {
        let left = deadline.saturating_duration_since(Instant::now());
        rx.recv_timeout(left).expect("a message within the timeout")
    };
    let mut published = Vec::new();
    for _ in 0..2 {
        assert!(c.step(None, T).unwrap().ok);
        let g: GaugesMsg = serde_json::from_slice(&next(&gauges.rx)).unwrap();
        let w: WallLoadsMsg = serde_json::from_slice(&next(&loads.rx)).unwrap();
        assert_eq!((g.t_s, g.step), (w.t_s, w.step));
        published = g.gauges.into_iter().chain(w.loads).collect::<Vec<_>>();
    }
    let mut got: Vec<ProbeValue> = published;
    got.sort_by_key(|v| scene.probes.iter().position(|p| p.name == v.name));
    assert_eq!(got.len(), scene.probes.len());
    for (v, p) in got.iter().zip(&scene.probes) {
        let want = ProbeValue::of(p, v.value);
        assert_eq!(v, &want);
        assert!(v.value.is_finite() && !v.unit.is_empty(), "{v:?}");
    }
    drop(c);
    node.stop().unwrap();
    let report = sphflume::record::drive(&rec).unwrap();
    assert!(report.bit_identical, "{report:?}");
    assert!(report.outputs_compared >= 4, "{report:?}");
    // Per row: the paddle's position and velocity, and every probe.
    assert_eq!(
        report.values_compared,
        report.outputs_compared / 2 * (2 + scene.probes.len() as u64),
        "{report:?}"
    );
}

// ---- Sweep workers: the real `sphflume worker` and `sphflume sweep --workers` on loopback. ----

/// A `sphflume worker` process, killed (by its PID) when dropped.
struct WorkerProc {
    child: std::process::Child,
    endpoint: String,
    /// Its stdout lines, as they come.
    lines: std::sync::mpsc::Receiver<String>,
}

impl Drop for WorkerProc {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn sphflume() -> std::process::Command {
    let mut c = std::process::Command::new(env!("CARGO_BIN_EXE_sphflume"));
    c.current_dir(env!("CARGO_MANIFEST_DIR"));
    c
}

/// Start worker `id` on a free loopback port, one thread, and wait for it to say it is ready.
fn worker(id: &str) -> WorkerProc {
    use std::io::BufRead;
    let endpoint = format!("tcp/127.0.0.1:{}", free_port());
    let mut child = sphflume()
        .args([
            "worker",
            "--id",
            id,
            "--threads",
            "1",
            "--listen",
            &endpoint,
        ])
        .stdout(std::process::Stdio::piped())
        .spawn()
        .expect("sphflume worker starts");
    let out = child.stdout.take().unwrap();
    let (tx, lines) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        for l in std::io::BufReader::new(out).lines().map_while(Result::ok) {
            let _ = tx.send(l);
        }
    });
    let w = WorkerProc {
        child,
        endpoint,
        lines,
    };
    let ready = w
        .lines
        .recv_timeout(T)
        .expect("the worker says it is ready");
    assert!(ready.starts_with("sphflume worker: ready"), "{ready}");
    w
}

/// Run `sphflume sweep dam-break` on a coarse grid with `extra` arguments; its stdout and CSV rows.
fn sweep(out: &str, extra: &[&str]) -> (String, Vec<Vec<String>>) {
    let dir = tmp(out);
    let o = sphflume()
        .args([
            "sweep",
            "dam-break",
            "--dx",
            "0.02,0.01",
            "--variants",
            "defaults,fixed_dt,dynamic_boundary",
            "--threads",
            "1",
            "--out",
        ])
        .arg(&dir)
        .args(extra)
        .output()
        .expect("sphflume sweep runs");
    let stdout = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        o.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let csv = std::fs::read_to_string(dir.join("sweep.csv")).unwrap();
    let mut rows = csv
        .lines()
        .map(|l| l.split(',').map(String::from).collect::<Vec<_>>());
    let head = rows.next().unwrap();
    assert_eq!(
        head.join(","),
        "case,variant,dx_m,scale,per_scale,particles,wall_s,steps,error,pareto,status,worker"
    );
    (stdout, rows.collect())
}

/// The columns that must not depend on where a point ran (steps included): all but wall_s, pareto (from wall_s)
/// and worker.
fn results(rows: &[Vec<String>]) -> Vec<Vec<String>> {
    rows.iter()
        .map(|r| {
            [0, 1, 2, 3, 4, 5, 7, 8, 10]
                .iter()
                .map(|&k| r[k].clone())
                .collect()
        })
        .collect()
}

#[test]
fn sweep_over_two_workers_is_bit_identical_to_a_local_sweep_and_falls_back_without_workers() {
    let (w1, w2) = (worker("w1"), worker("w2"));
    let (_, local) = sweep("sweep-local", &[]);
    assert_eq!(local.len(), 6);
    assert!(local.iter().all(|r| r[11] == "local"), "{local:?}");

    let (said, spread) = sweep(
        "sweep-workers",
        &[
            "--workers",
            "*",
            "--connect",
            &w1.endpoint,
            "--connect",
            &w2.endpoint,
        ],
    );
    assert!(said.contains("6 points over 2 workers (w1, w2)"), "{said}");
    assert_eq!(results(&spread), results(&local), "{said}");
    for w in ["w1", "w2"] {
        assert!(
            spread.iter().any(|r| r[11] == w),
            "{w} ran no point: {said}"
        );
    }
    assert!(
        spread.iter().all(|r| r[11] == "w1" || r[11] == "w2"),
        "{said}"
    );
    drop((w1, w2));

    // Nobody there: every point runs here, with the same results, and the sweep says so.
    let nobody = format!("tcp/127.0.0.1:{}", free_port());
    let (said, fallback) = sweep(
        "sweep-fallback",
        &["--workers", "*", "--connect", &nobody, "--discover", "0.5"],
    );
    assert!(said.contains("no worker found"), "{said}");
    assert_eq!(results(&fallback), results(&local));
    assert!(fallback.iter().all(|r| r[11] == "local"));
}

#[test]
fn a_worker_refuses_bad_and_concurrent_requests_and_keeps_serving() {
    use sphflume::bus::workers::{request, AskError};
    let w = worker("solo");
    let client = sphflume::bus::WorkerClient::connect(&NetOptions {
        connect: vec![w.endpoint.clone()],
        ..Default::default()
    })
    .unwrap();
    assert_eq!(client.discover("so*", T).unwrap(), vec!["solo".to_string()]);
    let scene =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenes/dam_break_zheng2012.toml");
    let sets = vec![
        "sph.dx_m=0.02".to_string(),
        "run.end_time_s=0.1".to_string(),
    ];

    // Malformed, wrong schema, and a scene that does not validate: refused with the reason, counted.
    let mut bad_scene = request("bad", &scene, &sets, None).unwrap();
    bad_scene.overrides.push("sph.dx_m=-1".into());
    for (payload, why) in [
        (b"{not json".to_vec(), "sphflume.work_request.v1"),
        (
            br#"{"schema":"sphflume.work_request.v2","id":"x","scene_name":"a.toml","scene_text":""}"#
                .to_vec(),
            "unknown variant",
        ),
        (serde_json::to_vec(&bad_scene).unwrap(), "sph.dx_m"),
    ] {
        match client.ask_raw("solo", payload, T) {
            Err(AskError::Refused(r)) => {
                assert!(!r.ok && !r.busy);
                let e = r.error.unwrap();
                assert!(e.contains(why), "{e}");
                assert!(!e.contains("sphflume-worker-"), "names the worker's temp dir: {e}");
            }
            other => panic!("{other:?}"),
        }
    }

    // Still serving: the run's summary and series, identical to `sphflume run` here.
    let req = request("good", &scene, &sets, None).unwrap();
    let r = client.ask("solo", &req, T).unwrap();
    assert!(r.ok, "{:?}", r.error);
    assert_eq!((r.id.as_str(), r.worker.as_str()), ("good", "solo"));
    assert_eq!((r.served, r.refused), (1, 3));
    let out = tmp("worker-run-local");
    let o = sphflume()
        .arg("run")
        .arg(&scene)
        .args([
            "--set",
            &sets[0],
            "--set",
            &sets[1],
            "--threads",
            "1",
            "--quiet",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let series = std::fs::read_to_string(out.join("series.csv")).unwrap();
    assert_eq!(r.series_csv.as_deref(), Some(series.as_str()));
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    let remote = r.summary.unwrap();
    for k in [
        "particles",
        "steps",
        "sim_time_s",
        "min_dt_s",
        "max_dt_s",
        "neighbour_rebuilds",
    ] {
        assert_eq!(remote[k], summary[k], "{k}");
    }
    assert_eq!(remote["scene"], "dam_break_zheng2012.toml");

    // One request at a time: a second one while the first runs is refused as busy.
    let long = request(
        "long",
        &scene,
        &[
            "sph.dx_m=0.01".to_string(),
            "run.end_time_s=0.25".to_string(),
        ],
        None,
    )
    .unwrap();
    // Poll with quick (malformed) requests while the long one runs: they are refused as busy. The long one is
    // asked again if a poll happened to hold the worker when it arrived.
    let done = std::sync::atomic::AtomicBool::new(false);
    let busy_seen = std::thread::scope(|s| {
        let first = s.spawn(|| loop {
            match client.ask("solo", &long, T) {
                Err(AskError::Refused(r)) if r.busy => continue,
                r => {
                    done.store(true, std::sync::atomic::Ordering::Release);
                    break r;
                }
            }
        });
        let mut busy_seen = 0;
        while !done.load(std::sync::atomic::Ordering::Acquire) {
            match client.ask_raw("solo", b"poll".to_vec(), T) {
                Err(AskError::Refused(r)) if r.busy => busy_seen += 1,
                Err(AskError::Refused(r)) => assert!(r.error.unwrap().contains("work_request")),
                other => panic!("{other:?}"),
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        assert!(first.join().unwrap().unwrap().ok);
        busy_seen
    });
    assert!(
        busy_seen > 0,
        "no request was refused as busy while one ran"
    );
    let lines: Vec<String> = w.lines.try_iter().collect();
    assert!(
        lines.iter().filter(|l| l.contains("refused")).count() >= 4,
        "{lines:?}"
    );
}
