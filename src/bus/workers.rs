//! Sweeps over more than one machine: `sphflume worker` serves runs over zenoh, and `sphflume sweep --workers`
//! spreads a sweep's points over every worker it finds ([`Spread`]), falling back to local runs.
//!
//! A worker declares the liveliness token `sphflume/@v1/worker/<id>` and the queryable
//! `sphflume/@v1/worker/<id>/run`, which takes a [`WorkRequest`] (the scene as text, with the files it names, so
//! that a worker needs no shared filesystem; only the reference data of the validation cases are the worker's
//! own, `--reference`) and answers a [`WorkReply`]. A sweep point runs through [`crate::studies::sweep::point_from_text`],
//! the code a local sweep runs, so its error, particle count and status are bit-identical to a local run (the
//! core is deterministic at any thread count); only the wall time differs.
//!
//! A worker runs one request at a time, on its own thread: a request that arrives while it is running one is
//! refused as busy. Malformed or invalid requests are refused with the reason (a zenoh error reply carrying a
//! [`WorkReply`]), counted, and the worker keeps serving.

use super::config::{zenoh_config, NetOptions};
use super::keys::WorkerKeys;
use crate::run::RunError;
use crate::scene::Scene;
use crate::studies::sweep::{
    point_from_text, Local, Point, Runner, SweepArgs, SweepCase, VARIANTS,
};
use crate::wire::{
    parse_work_request, PointResult, PointSpec, WorkReply, WorkRequest, WorkRequestSchema,
};
use std::collections::{BTreeMap, BTreeSet, VecDeque};
use std::path::{Component, Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use zenoh::Wait;

fn zerr(what: &str) -> impl Fn(zenoh::Error) -> String + '_ {
    move |e| format!("zenoh: {what}: {e}")
}

/// How to run a worker.
#[derive(Clone, Debug)]
pub struct WorkerOptions {
    pub id: String,
    pub net: NetOptions,
    /// Where the validation cases' reference data are (a sweep point's error is measured against them).
    pub reference_dir: PathBuf,
    /// Threads per run (all cores when `None`).
    pub threads: Option<usize>,
}

enum Inbound {
    Query(zenoh::query::Query),
    Shutdown,
}

/// A running worker; [`Worker::stop`] ends it.
pub struct Worker {
    service: super::service::ServiceThread<Inbound>,
}

/// What a worker has done so far.
#[derive(Default)]
struct Counters {
    served: AtomicU64,
    refused: AtomicU64,
}

impl Worker {
    /// Open the session, declare the queryable and the liveliness token, and start the run thread.
    /// `log` gets a line per request answered.
    pub fn start(
        o: WorkerOptions,
        log: impl Fn(&str) + Send + Sync + 'static,
    ) -> Result<Worker, String> {
        let keys = WorkerKeys::new(&o.id)?;
        let pool = crate::run::thread_pool(o.threads)?;
        let session = zenoh::open(zenoh_config(&o.net)?)
            .wait()
            .map_err(zerr("open"))?;
        let (tx, rx) = mpsc::sync_channel::<Inbound>(1);
        let busy = Arc::new(AtomicBool::new(false));
        let counters = Arc::new(Counters::default());
        let log = Arc::new(log);

        let (tx_q, busy_q, counters_q, id_q, log_q) = (
            tx.clone(),
            busy.clone(),
            counters.clone(),
            keys.id().to_string(),
            log.clone(),
        );
        let queryable = session
            .declare_queryable(keys.run())
            .callback(move |query| {
                let refuse_busy = |q: zenoh::query::Query| {
                    let r = refusal(
                        &id_q,
                        "",
                        "busy: running another request",
                        true,
                        &counters_q,
                    );
                    let _ = q.reply_err(r).wait();
                };
                // Busy: refuse at once, from zenoh's thread, without reading the payload.
                if busy_q.swap(true, Ordering::AcqRel) {
                    log_q(&format!(
                        "refused (busy) a request from {}",
                        query.key_expr()
                    ));
                    refuse_busy(query);
                    return;
                }
                if let Err(e) = tx_q.try_send(Inbound::Query(query)) {
                    busy_q.store(false, Ordering::Release);
                    if let mpsc::TrySendError::Full(Inbound::Query(q))
                    | mpsc::TrySendError::Disconnected(Inbound::Query(q)) = e
                    {
                        refuse_busy(q);
                    }
                }
            })
            .wait()
            .map_err(zerr("declare the worker queryable"))?;
        let token = session
            .liveliness()
            .declare_token(keys.token())
            .wait()
            .map_err(zerr("declare the worker liveliness token"))?;

        let thread = std::thread::Builder::new()
            .name("sphflume-worker".into())
            .spawn(move || {
                let serving = Serving {
                    id: keys.id().to_string(),
                    reference_dir: o.reference_dir,
                    pool,
                    counters,
                    requests: AtomicU64::new(0),
                };
                while let Ok(Inbound::Query(query)) = rx.recv() {
                    let payload = query
                        .payload()
                        .map(|p| p.to_bytes().into_owned())
                        .unwrap_or_default();
                    let t0 = Instant::now();
                    let answer = serving.handle(&payload);
                    // Free before answering, so that the asker's next request, sent as soon as it has the
                    // answer, is taken (the queue holds one).
                    busy.store(false, Ordering::Release);
                    match answer {
                        Ok((reply, what)) => {
                            log(&format!(
                                "served {} (request {}) in {:.2} s",
                                what,
                                reply.id,
                                t0.elapsed().as_secs_f64()
                            ));
                            let bytes = serde_json::to_vec(&reply).expect("a reply serialises");
                            let _ = query.reply(keys.run(), bytes).wait();
                        }
                        Err((req_id, reason)) => {
                            log(&format!("refused request {req_id:?}: {reason}"));
                            let r =
                                refusal(&serving.id, &req_id, &reason, false, &serving.counters);
                            let _ = query.reply_err(r).wait();
                        }
                    }
                }
                drop(queryable);
                drop(token);
                session.close().wait().map_err(zerr("close"))
            })
            .map_err(|e| format!("cannot start the worker thread: {e}"))?;
        Ok(Worker {
            service: super::service::ServiceThread::new(tx, thread, || Inbound::Shutdown, "worker"),
        })
    }

    /// End the worker (after the request it is running, if any) and close its session.
    pub fn stop(self) -> Result<(), String> {
        self.service.stop()
    }
}

/// The JSON of a refusal, counted.
fn refusal(worker: &str, id: &str, reason: &str, busy: bool, c: &Counters) -> Vec<u8> {
    let refused = c.refused.fetch_add(1, Ordering::AcqRel) + 1;
    let r = WorkReply {
        schema: Default::default(),
        id: id.to_string(),
        worker: worker.to_string(),
        ok: false,
        error: Some(reason.to_string()),
        busy,
        served: c.served.load(Ordering::Acquire),
        refused,
        point: None,
        summary: None,
        series_csv: None,
    };
    serde_json::to_vec(&r).expect("a reply serialises")
}

struct Serving {
    id: String,
    reference_dir: PathBuf,
    pool: rayon::ThreadPool,
    counters: Arc<Counters>,
    requests: AtomicU64,
}

/// A name the request may use for a file: relative, plain components, no `..`.
fn relative_name(name: &str) -> Result<PathBuf, String> {
    let p = Path::new(name);
    let ok = !name.is_empty()
        && name.len() <= 255
        && p.components().all(|c| matches!(c, Component::Normal(_)));
    if ok {
        Ok(p.to_path_buf())
    } else {
        Err(format!(
            "file name {name:?}: a relative path of plain components (no '..', not absolute)"
        ))
    }
}

/// A temporary directory, removed on drop.
struct TempDir(PathBuf);

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

impl Serving {
    /// Run one request: the reply and what was run, or the request's id and why it was refused.
    fn handle(&self, payload: &[u8]) -> Result<(WorkReply, String), (String, String)> {
        let req = parse_work_request(payload).map_err(|e| (String::new(), e))?;
        let id = req.id.clone();
        self.run(req).map_err(|e| (id, e))
    }

    fn run(&self, req: WorkRequest) -> Result<(WorkReply, String), String> {
        if req.scene_name.contains('/') || req.scene_name.contains('\\') {
            return Err(format!(
                "scene_name {:?}: a file name, without directories",
                req.scene_name
            ));
        }
        relative_name(&req.scene_name).map_err(|e| format!("scene_name: {e}"))?;
        let n = self.requests.fetch_add(1, Ordering::AcqRel);
        let dir = TempDir(std::env::temp_dir().join(format!(
            "sphflume-worker-{}-{}-{n}",
            self.id,
            std::process::id()
        )));
        let _ = std::fs::remove_dir_all(&dir.0);
        std::fs::create_dir_all(&dir.0).map_err(|e| format!("{}: {e}", dir.0.display()))?;
        for (name, text) in &req.files {
            let p = dir
                .0
                .join(relative_name(name).map_err(|e| format!("files: {e}"))?);
            if let Some(parent) = p.parent() {
                std::fs::create_dir_all(parent)
                    .map_err(|e| format!("{}: {e}", parent.display()))?;
            }
            std::fs::write(&p, text).map_err(|e| format!("{}: {e}", p.display()))?;
        }
        // Error messages name the scene as the sender did, not the worker's temporary copy.
        let path = dir.0.join(&req.scene_name);
        let unpath = |s: String| s.replace(&format!("{}/", dir.0.display()), "");
        let mut reply = WorkReply {
            schema: Default::default(),
            id: req.id.clone(),
            worker: self.id.clone(),
            ok: true,
            error: None,
            busy: false,
            served: 0,
            refused: self.counters.refused.load(Ordering::Acquire),
            point: None,
            summary: None,
            series_csv: None,
        };
        let what;
        if let Some(spec) = &req.point {
            let case = SweepCase::parse(&spec.case).ok_or_else(|| {
                format!(
                    "point.case {:?}: known cases are {}",
                    spec.case,
                    crate::studies::sweep::CASES.join(", ")
                )
            })?;
            let p = self
                .pool
                .install(|| {
                    point_from_text(
                        case,
                        &path,
                        &req.scene_text,
                        &req.overrides,
                        &self.reference_dir,
                        spec.dx_m,
                        &spec.variant,
                    )
                })
                .map_err(unpath)?;
            what = format!("{} {} dx = {}", p.case, p.variant, p.dx_m);
            reply.point = Some(PointResult {
                case: p.case.to_string(),
                variant: p.variant.to_string(),
                dx_m: p.dx_m,
                scale: p.scale.to_string(),
                per_scale: p.per_scale,
                particles: p.particles as u64,
                wall_s: p.wall_s,
                steps: p.steps,
                error: p.error.is_finite().then_some(p.error),
                status: p.status,
            });
        } else {
            let scene = Scene::from_text(&path, &req.scene_text, &req.overrides)
                .map_err(|e| unpath(e.to_string()))?;
            let out = dir.0.join("out");
            let r = self
                .pool
                .install(|| crate::run::run_scene(&scene, &out, false));
            what = format!("{} to t = {} s", req.scene_name, scene.end_time_s);
            match r {
                Ok(_) => {
                    let read = |name: &str| {
                        std::fs::read_to_string(out.join(name)).map_err(|e| format!("{name}: {e}"))
                    };
                    let mut summary: serde_json::Value =
                        serde_json::from_str(&read("summary.json")?)
                            .map_err(|e| format!("summary.json: {e}"))?;
                    summary["scene"] = serde_json::Value::String(req.scene_name.clone());
                    reply.summary = Some(summary);
                    reply.series_csv = Some(read("series.csv")?);
                }
                Err(RunError::Sim(e)) => {
                    // A blow-up is a result, not a bad request: the reply says so, with the rows before it.
                    reply.ok = false;
                    reply.error = Some(e.to_string());
                    reply.series_csv = std::fs::read_to_string(out.join("series.csv.partial")).ok();
                }
                Err(e) => return Err(unpath(e.to_string())),
            }
        }
        reply.served = self.counters.served.fetch_add(1, Ordering::AcqRel) + 1;
        Ok((reply, what))
    }
}

/// The files a validated scene refers to (its paddle time series), by the name the scene uses.
pub fn referenced_files(scene: &Scene) -> Vec<String> {
    match &scene.paddle_motion {
        crate::sph::PaddleMotion::TimeSeries { file, .. } => vec![file.clone()],
        _ => vec![],
    }
}

/// A request for `scene_path` with `overrides` (and `point`, if any), the files it names embedded.
pub fn request(
    id: &str,
    scene_path: &Path,
    overrides: &[String],
    point: Option<PointSpec>,
) -> Result<WorkRequest, String> {
    let text = std::fs::read_to_string(scene_path)
        .map_err(|e| format!("{}: cannot read: {e}", scene_path.display()))?;
    let scene = Scene::from_text(scene_path, &text, overrides).map_err(|e| e.to_string())?;
    let dir = scene_path.parent().unwrap_or(Path::new("."));
    let mut files = BTreeMap::new();
    for f in referenced_files(&scene) {
        let p = dir.join(&f);
        let t = std::fs::read_to_string(&p).map_err(|e| format!("{}: {e}", p.display()))?;
        files.insert(f, t);
    }
    let scene_name = scene_path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .ok_or_else(|| format!("{}: not a file", scene_path.display()))?;
    Ok(WorkRequest {
        schema: WorkRequestSchema::V1,
        id: id.to_string(),
        scene_name,
        scene_text: text,
        files,
        overrides: overrides.to_vec(),
        point,
    })
}

/// Why a worker did not answer with a result.
#[derive(Debug)]
pub enum AskError {
    /// The worker refused the request (busy, malformed, invalid): its reply says why.
    Refused(WorkReply),
    /// No usable answer (timeout, transport, an answer that does not parse).
    Failed(String),
}

impl std::fmt::Display for AskError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            AskError::Refused(r) => write!(
                f,
                "worker {} refused: {}",
                r.worker,
                r.error.as_deref().unwrap_or("(no reason)")
            ),
            AskError::Failed(e) => write!(f, "{e}"),
        }
    }
}

/// A session that finds workers and asks them.
pub struct WorkerClient {
    session: zenoh::Session,
}

impl WorkerClient {
    pub fn connect(net: &NetOptions) -> Result<WorkerClient, String> {
        let session = zenoh::open(zenoh_config(net)?)
            .wait()
            .map_err(zerr("open"))?;
        Ok(WorkerClient { session })
    }

    /// The ids of the workers whose liveliness tokens match `pattern` (see [`WorkerKeys::discovery`]), sorted.
    /// Looks for up to `window`, and stops early once what it finds has not changed for half a second.
    pub fn discover(&self, pattern: &str, window: Duration) -> Result<Vec<String>, String> {
        let key = WorkerKeys::discovery(pattern);
        let deadline = Instant::now() + window;
        let mut ids = BTreeSet::new();
        let mut stable_since = Instant::now();
        loop {
            let replies = self
                .session
                .liveliness()
                .get(&key)
                .timeout(Duration::from_millis(300))
                .wait()
                .map_err(|e| format!("--workers {pattern}: {key}: {e}"))?;
            let before = ids.len();
            while let Ok(r) = replies.recv() {
                if let Ok(s) = r.into_result() {
                    if let Some(id) = WorkerKeys::id_of(s.key_expr().as_str()) {
                        ids.insert(id.to_string());
                    }
                }
            }
            if ids.len() != before {
                stable_since = Instant::now();
            }
            let now = Instant::now();
            if now >= deadline
                || (!ids.is_empty()
                    && now.duration_since(stable_since) >= Duration::from_millis(500))
            {
                return Ok(ids.into_iter().collect());
            }
            std::thread::sleep(Duration::from_millis(100));
        }
    }

    /// Send `payload` to worker `id` and wait up to `timeout` for its answer.
    pub fn ask_raw(
        &self,
        id: &str,
        payload: Vec<u8>,
        timeout: Duration,
    ) -> Result<WorkReply, AskError> {
        let key = WorkerKeys::new(id).map_err(AskError::Failed)?.run();
        let replies = self
            .session
            .get(&key)
            .payload(payload)
            .timeout(timeout)
            .wait()
            .map_err(|e| AskError::Failed(format!("{key}: {e}")))?;
        let reply = replies
            .recv_timeout(timeout)
            .map_err(|e| {
                AskError::Failed(format!("{key}: no answer ({e}): the worker went away?"))
            })?
            .ok_or_else(|| AskError::Failed(format!("{key}: no answer within {timeout:?}")))?;
        let parse = |b: &[u8]| serde_json::from_slice::<WorkReply>(b);
        match reply.into_result() {
            Ok(s) => parse(&s.payload().to_bytes())
                .map_err(|e| AskError::Failed(format!("{key}: the answer does not parse: {e}"))),
            Err(e) => {
                let b = e.payload().to_bytes();
                Err(match parse(&b) {
                    Ok(r) => AskError::Refused(r),
                    Err(_) => AskError::Failed(format!("{key}: {}", String::from_utf8_lossy(&b))),
                })
            }
        }
    }

    pub fn ask(
        &self,
        id: &str,
        req: &WorkRequest,
        timeout: Duration,
    ) -> Result<WorkReply, AskError> {
        self.ask_raw(
            id,
            serde_json::to_vec(req).expect("a request serialises"),
            timeout,
        )
    }
}

/// `sphflume sweep --workers`: the points over every worker found, one point per worker at a time (each gets
/// the next point when it answers); a point whose worker fails, refuses or times out runs here, and so does
/// every point when no worker is found. Points come back in the order asked, as a local sweep's do.
pub struct Spread {
    /// `--workers`: an id pattern or a key expression (see [`WorkerKeys::discovery`]).
    pub pattern: String,
    pub net: NetOptions,
    /// How long to look for workers.
    pub discover: Duration,
    /// Longest wait for one point.
    pub timeout: Duration,
    /// Where messages go (workers found, fallbacks).
    pub note: Box<dyn FnMut(&str) + Send>,
}

enum Outcome {
    Done(usize, Point),
    Failed(usize, String),
}

impl Runner for Spread {
    fn run(
        &mut self,
        case: SweepCase,
        a: &SweepArgs,
        jobs: &[(f64, String)],
        done: &mut dyn FnMut(&Point),
    ) -> Result<Vec<Point>, String> {
        let key = WorkerKeys::discovery(&self.pattern);
        let found = WorkerClient::connect(&self.net)
            .and_then(|c| Ok((c.discover(&self.pattern, self.discover)?, c)));
        let (ids, client) = match found {
            Ok((ids, c)) if !ids.is_empty() => (ids, c),
            Ok(_) => {
                (self.note)(&format!(
                    "no worker found on {key} within {:?}: running every point here",
                    self.discover
                ));
                return Local.run(case, a, jobs, done);
            }
            Err(e) => {
                (self.note)(&format!("{e}: running every point here"));
                return Local.run(case, a, jobs, done);
            }
        };
        let (file, sets) = case.scene();
        let path = a.scenes_dir.join(file);
        // What a local run would say about a scene that does not load (and the same error).
        let base = match request("", &path, &sets, None) {
            Ok(r) => r,
            Err(_) => return Local.run(case, a, jobs, done),
        };
        (self.note)(&format!(
            "{} points over {} worker{} ({}); what fails there runs here",
            jobs.len(),
            ids.len(),
            if ids.len() == 1 { "" } else { "s" },
            ids.join(", ")
        ));
        let queue = Mutex::new((0..jobs.len()).collect::<VecDeque<usize>>());
        let mut points: Vec<Option<Point>> = vec![None; jobs.len()];
        let tag = format!(
            "{}-{}",
            std::process::id(),
            std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map(|d| d.as_millis())
                .unwrap_or(0)
        );
        let (timeout, client, queue, base) = (self.timeout, &client, &queue, &base);
        let note = &mut self.note;
        let result = std::thread::scope(|s| -> Result<(), String> {
            let (tx, rx) = mpsc::channel::<Outcome>();
            for id in &ids {
                let (tx, tag) = (tx.clone(), &tag);
                s.spawn(move || {
                    let busy_until = Instant::now() + timeout;
                    loop {
                        let Some(i) = queue.lock().expect("queue").pop_front() else {
                            return;
                        };
                        let (dx, variant) = &jobs[i];
                        let mut req = base.clone();
                        req.id = format!("{tag}-{i}");
                        req.point = Some(PointSpec {
                            case: case.name().into(),
                            dx_m: *dx,
                            variant: variant.clone(),
                        });
                        match client.ask(id, &req, timeout) {
                            Ok(r) => match point_of(case, &r, *dx, variant) {
                                Ok(p) => {
                                    let _ = tx.send(Outcome::Done(i, p));
                                }
                                Err(e) => {
                                    let _ =
                                        tx.send(Outcome::Failed(i, format!("worker {id}: {e}")));
                                    return;
                                }
                            },
                            Err(AskError::Refused(r)) if r.busy && Instant::now() < busy_until => {
                                queue.lock().expect("queue").push_back(i);
                                std::thread::sleep(Duration::from_millis(200));
                            }
                            Err(e) => {
                                // This worker is not used again; the point runs here.
                                let _ = tx.send(Outcome::Failed(i, format!("worker {id}: {e}")));
                                return;
                            }
                        }
                    }
                });
            }
            drop(tx);
            for o in rx {
                let (i, p) = match o {
                    Outcome::Done(i, p) => (i, p),
                    Outcome::Failed(i, why) => {
                        note(&format!("{why}; running the point here"));
                        let (dx, v) = &jobs[i];
                        match crate::studies::sweep::run_point(
                            case,
                            &a.scenes_dir,
                            &a.reference_dir,
                            *dx,
                            v,
                        ) {
                            Ok(p) => (i, p),
                            Err(e) => {
                                queue.lock().expect("queue").clear();
                                return Err(e);
                            }
                        }
                    }
                };
                done(&p);
                points[i] = Some(p);
            }
            Ok(())
        });
        result?;
        // Points no worker took (every worker gone): here, in order.
        for (i, slot) in points.iter_mut().enumerate() {
            if slot.is_none() {
                let (dx, v) = &jobs[i];
                let p = crate::studies::sweep::run_point(
                    case,
                    &a.scenes_dir,
                    &a.reference_dir,
                    *dx,
                    v,
                )?;
                done(&p);
                *slot = Some(p);
            }
        }
        Ok(points
            .into_iter()
            .map(|p| p.expect("every point ran"))
            .collect())
    }
}

/// The point a worker answered, checked against what was asked.
fn point_of(case: SweepCase, r: &WorkReply, dx: f64, variant: &str) -> Result<Point, String> {
    let p = r.point.as_ref().filter(|_| r.ok).ok_or_else(|| {
        format!(
            "no point in the answer ({})",
            r.error.as_deref().unwrap_or("")
        )
    })?;
    let v = VARIANTS.iter().find(|v| **v == variant).copied();
    if p.case != case.name() || Some(p.variant.as_str()) != v || p.dx_m.to_bits() != dx.to_bits() {
        return Err(format!(
            "answered {} {} dx = {} for {} {variant} dx = {dx}",
            p.case,
            p.variant,
            p.dx_m,
            case.name()
        ));
    }
    let scale = crate::studies::accuracy::SCALES
        .iter()
        .find(|s| **s == p.scale)
        .copied()
        .ok_or_else(|| format!("unknown resolution scale {:?}", p.scale))?;
    Ok(Point {
        case: case.name(),
        variant: v.expect("checked"),
        dx_m: dx,
        scale,
        per_scale: p.per_scale,
        particles: p.particles as usize,
        wall_s: p.wall_s,
        steps: p.steps,
        error: p.error.unwrap_or(f64::NAN),
        status: p.status.clone(),
        pareto: false,
        worker: r.worker.clone(),
    })
}
