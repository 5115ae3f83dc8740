//! The zenoh node: one [`Component`] on a simulation thread, fed by one bounded queue.
//!
//! zenoh's callbacks (the `paddle/cmd` subscriber and the `ctl/*` queryable) do no work: they put what arrived on
//! a bounded queue ([`INBOUND_CAPACITY`]) and count what does not fit (`dropped_inbound` on `status`). The
//! simulation thread takes everything from the queue in arrival order, so a command put before a `ctl/step`
//! query is applied before the step. Every advance of the simulation publishes (and records) its outputs, so a
//! recording holds every time the simulation was advanced to and `replay --drive` can repeat it exactly.
//!
//! Modes: `lockstep` advances only on `ctl/step` (by `h_s`, default the publication interval) and replies with
//! the outputs; `free` advances one publication interval at a time as fast as it can; `realtime` does the same
//! paced to the wall clock and reports its lag. Free and real-time modes stop at the scene's end time
//! (`finished`), honour `ctl/pause` / `ctl/resume`, and start again on `ctl/reset`.

use super::config::{zenoh_config, NetOptions};
use super::keys::Keys;
use crate::cosim::Component;
use crate::record::Recorder;
use crate::scene::Scene;
use crate::vtk::{ParticleSeries, CLI_OPTIONS};
use crate::wire::{
    parse_command, ControlEvent, ControlReply, GaugesMsg, Mode, RejectedMsg, SceneInfo, StatusMsg,
    StepRequest, Topic, WallLoadsMsg, MAX_COMMAND_BYTES,
};
use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::{self, RecvTimeoutError, TrySendError};
use std::sync::Arc;
use std::time::{Duration, Instant};
use zenoh::Wait;

/// Most messages waiting for the simulation thread; more are dropped and counted.
pub const INBOUND_CAPACITY: usize = 1024;
/// Longest `ctl/step` (s of simulated time) one request may ask for.
pub const MAX_STEP_S: f64 = 60.0;

/// How to run a node.
#[derive(Clone, Debug)]
pub struct NodeOptions {
    pub id: String,
    pub mode: Mode,
    pub net: NetOptions,
    pub record: Option<PathBuf>,
    /// Record the particles every this many seconds of simulated time.
    pub record_particles_s: Option<f64>,
    /// Particles for ParaView (`serve --snapshots S --out DIR`): the folder and S.
    pub snapshots: Option<(PathBuf, f64)>,
    /// Free and real-time modes: wait for `ctl/resume` before advancing.
    pub start_paused: bool,
    /// Publish `status` at least this often (wall time) when idle.
    pub status_every: Duration,
}

enum Inbound {
    Command(Vec<u8>),
    Malformed(String),
    Control(String, zenoh::query::Query),
    Shutdown,
}

/// A running node; [`Node::stop`] ends it and finishes its recording.
pub struct Node {
    service: super::service::ServiceThread<Inbound>,
}

struct Sim {
    keys: Keys,
    mode: Mode,
    c: Component,
    info: SceneInfo,
    interval_s: f64,
    paused: bool,
    finished: bool,
    lag_s: f64,
    /// Resets so far (`status`'s `episode`).
    episode: u64,
    last_error: Option<String>,
    dropped: Arc<AtomicU64>,
    recorder: Option<Recorder>,
    snapshots: Option<ParticleSeries>,
    session: zenoh::Session,
    pub_gauges: zenoh::pubsub::Publisher<'static>,
    pub_loads: zenoh::pubsub::Publisher<'static>,
    pub_status: zenoh::pubsub::Publisher<'static>,
    /// Real-time mode: the wall instant and simulated time pacing is measured from.
    origin: Option<(Instant, f64)>,
    last_status: Instant,
    status_every: Duration,
}

fn zerr(what: &str) -> impl Fn(zenoh::Error) -> String + '_ {
    move |e| format!("zenoh: {what}: {e}")
}

impl Node {
    /// Open the session, declare everything, and start the simulation thread.
    pub fn start(scene: Scene, info: SceneInfo, o: NodeOptions) -> Result<Node, String> {
        let keys = Keys::new(&o.id)?;
        if o.mode == Mode::Batch {
            return Err("--mode: a node runs lockstep, realtime or free".into());
        }
        let recorder = match &o.record {
            Some(p) => Some(Recorder::create(
                p,
                &info,
                keys.id(),
                o.mode.name(),
                o.record_particles_s,
            )?),
            None => None,
        };
        let snapshots = match &o.snapshots {
            Some((dir, every)) => Some(ParticleSeries::create(dir, *every, CLI_OPTIONS)?),
            None => None,
        };
        let config = zenoh_config(&o.net)?;
        let session = zenoh::open(config).wait().map_err(zerr("open"))?;
        let (tx, rx) = mpsc::sync_channel::<Inbound>(INBOUND_CAPACITY);
        let dropped = Arc::new(AtomicU64::new(0));

        let (tx_cmd, dropped_cmd) = (tx.clone(), dropped.clone());
        let subscriber = session
            .declare_subscriber(keys.topic(Topic::PaddleCmd))
            .callback(move |sample| {
                let p = sample.payload();
                let msg = if p.len() > MAX_COMMAND_BYTES {
                    Inbound::Malformed(format!(
                        "{}: payload of {} bytes is over the {MAX_COMMAND_BYTES}-byte limit",
                        crate::wire::PaddleCmdSchema::NAME,
                        p.len()
                    ))
                } else {
                    Inbound::Command(p.to_bytes().into_owned())
                };
                if tx_cmd.try_send(msg).is_err() {
                    dropped_cmd.fetch_add(1, Ordering::Relaxed);
                }
            })
            .wait()
            .map_err(zerr("declare the paddle/cmd subscriber"))?;

        let (tx_ctl, dropped_ctl, keys_ctl) = (tx.clone(), dropped.clone(), keys.clone());
        let queryable = session
            .declare_queryable(keys.control_all())
            .callback(move |query| {
                let key = query.key_expr().as_str().to_string();
                let Some(action) = keys_ctl.action_of(&key) else {
                    let _ = query
                        .reply_err(format!("{key}: not a control action of this node"))
                        .wait();
                    return;
                };
                match tx_ctl.try_send(Inbound::Control(action.to_string(), query)) {
                    Ok(()) => {}
                    Err(TrySendError::Full(Inbound::Control(_, q)))
                    | Err(TrySendError::Disconnected(Inbound::Control(_, q))) => {
                        dropped_ctl.fetch_add(1, Ordering::Relaxed);
                        let _ = q
                            .reply_err("the node's inbound queue is full; try again")
                            .wait();
                    }
                    Err(_) => {}
                }
            })
            .wait()
            .map_err(zerr("declare the ctl queryable"))?;

        let publisher = |t: Topic| {
            session
                .declare_publisher(keys.topic(t))
                .encoding(zenoh::bytes::Encoding::APPLICATION_JSON)
                .wait()
                .map_err(zerr("declare a publisher"))
        };
        let (pub_gauges, pub_loads, pub_status) = (
            publisher(Topic::Gauges)?,
            publisher(Topic::WallLoads)?,
            publisher(Topic::Status)?,
        );
        let token = session
            .liveliness()
            .declare_token(keys.node())
            .wait()
            .map_err(zerr("declare the liveliness token"))?;

        let interval_s = info.interval_s;
        let mut sim = Sim {
            keys,
            mode: o.mode,
            c: Component::new(scene),
            info,
            interval_s,
            paused: o.start_paused,
            finished: false,
            lag_s: 0.0,
            episode: 0,
            last_error: None,
            dropped,
            recorder,
            snapshots,
            session,
            pub_gauges,
            pub_loads,
            pub_status,
            origin: None,
            last_status: Instant::now(),
            status_every: o.status_every,
        };
        let thread = std::thread::Builder::new()
            .name("sphflume-sim".into())
            .spawn(move || {
                let r = sim.run(rx);
                drop(subscriber);
                drop(queryable);
                drop(token);
                let closed = sim.session.close().wait().map_err(zerr("close"));
                r.and(closed)
            })
            .map_err(|e| format!("cannot start the simulation thread: {e}"))?;
        Ok(Node {
            service: super::service::ServiceThread::new(
                tx,
                thread,
                || Inbound::Shutdown,
                "simulation",
            ),
        })
    }

    /// End the node: publish a last status, finish the recording, close the session.
    pub fn stop(self) -> Result<(), String> {
        self.service.stop()
    }
}

impl Sim {
    fn run(&mut self, rx: mpsc::Receiver<Inbound>) -> Result<(), String> {
        self.publish_outputs();
        self.snapshot_if_due();
        self.publish_status();
        loop {
            // Everything that has arrived, in order, before advancing.
            loop {
                match rx.try_recv() {
                    Ok(Inbound::Shutdown) => return self.shutdown(),
                    Ok(m) => self.handle(m),
                    Err(_) => break,
                }
            }
            let running = self.mode != Mode::Lockstep
                && !self.paused
                && !self.finished
                && self.c.status().failure.is_none();
            let mut wait = self.status_every;
            // An idle node still finishes its recording's chunk on time (a kill then loses at most FLUSH_INTERVAL).
            if let Some(d) = self.recorder.as_ref().and_then(|r| r.flush_due_in()) {
                wait = wait.min(d);
            }
            if running {
                let target = self.next_target();
                let now = Instant::now();
                let due = match (self.mode, self.origin) {
                    (Mode::Realtime, Some((w0, t0))) => {
                        Some(w0 + Duration::from_secs_f64((target - t0).max(0.0)))
                    }
                    _ => None,
                };
                match due {
                    Some(due) if due > now => wait = wait.min(due - now),
                    _ => {
                        if let Some(due) = due {
                            self.lag_s = now.duration_since(due).as_secs_f64();
                        }
                        self.advance(target);
                        if self.c.time() >= self.c.scene().end_time_s {
                            self.finished = true;
                        }
                        continue;
                    }
                }
            }
            match rx.recv_timeout(wait) {
                Ok(Inbound::Shutdown) => return self.shutdown(),
                Ok(m) => self.handle(m),
                Err(RecvTimeoutError::Timeout) => {}
                Err(RecvTimeoutError::Disconnected) => return self.shutdown(),
            }
            if self.last_status.elapsed() >= self.status_every {
                self.publish_status();
            }
            if let Some(r) = self.recorder.as_mut() {
                if let Err(e) = r.flush_if_due() {
                    self.last_error = Some(e);
                }
            }
        }
    }

    /// The next publication time: the next multiple of the interval, not past the end.
    fn next_target(&mut self) -> f64 {
        let t = self.c.time();
        let k = (t / self.interval_s + 1e-9).floor() + 1.0;
        if self.origin.is_none() {
            self.origin = Some((Instant::now(), t));
        }
        (k * self.interval_s).min(self.c.scene().end_time_s.max(t))
    }

    fn shutdown(&mut self) -> Result<(), String> {
        self.publish_status();
        match self.recorder.as_mut() {
            Some(r) => r.finish(),
            None => Ok(()),
        }
    }

    fn record<T: serde::Serialize>(&mut self, topic: Topic, t_s: f64, msg: &T) {
        if let Some(r) = self.recorder.as_mut() {
            if let Err(e) = r.write(topic, t_s, msg) {
                self.last_error = Some(e);
            }
        }
    }

    fn handle(&mut self, m: Inbound) {
        match m {
            Inbound::Command(bytes) => match parse_command(&bytes) {
                Ok(cmd) => {
                    let now = self.c.time();
                    self.record(Topic::PaddleCmd, now, &cmd);
                    if let Err(e) = self.c.command(cmd.command()) {
                        self.last_error = Some(format!("paddle/cmd rejected: {e}"));
                    }
                }
                Err(reason) => self.malformed(reason),
            },
            Inbound::Malformed(reason) => self.malformed(reason),
            Inbound::Control(action, query) => {
                let reply =
                    self.control(&action, query.payload().map(|p| p.to_bytes().into_owned()));
                let bytes = serde_json::to_vec(&reply).expect("a reply serialises");
                if let Err(e) = query
                    .reply(query.key_expr().clone(), bytes)
                    .encoding(zenoh::bytes::Encoding::APPLICATION_JSON)
                    .wait()
                {
                    self.last_error = Some(format!("zenoh: reply to ctl/{action}: {e}"));
                }
            }
            Inbound::Shutdown => {}
        }
    }

    fn malformed(&mut self, reason: String) {
        let t_s = self.c.time();
        self.c.count_rejection("malformed", reason.clone());
        self.last_error = Some(format!("paddle/cmd rejected: {reason}"));
        self.record(
            Topic::Rejected,
            t_s,
            &RejectedMsg {
                schema: Default::default(),
                t_s,
                code: "malformed".into(),
                message: reason,
            },
        );
    }

    fn event(&mut self, action: &str) {
        let t_s = self.c.time();
        self.record(
            Topic::ControlEvents,
            t_s,
            &ControlEvent {
                schema: Default::default(),
                t_s,
                action: action.into(),
            },
        );
    }

    fn control(&mut self, action: &str, payload: Option<Vec<u8>>) -> ControlReply {
        let mut reply = ControlReply {
            schema: Default::default(),
            id: self.keys.id().to_string(),
            action: action.to_string(),
            ok: true,
            error: None,
            mode: self.mode,
            paused: self.paused,
            t_s: self.c.time(),
            outputs: None,
            scene: None,
        };
        let result: Result<(), String> = match action {
            "step" => self.step(payload.as_deref()).map(|()| {
                reply.outputs = Some(self.c.outputs().clone());
            }),
            "pause" => {
                self.paused = true;
                self.event("pause");
                Ok(())
            }
            "resume" => {
                self.paused = false;
                self.origin = None;
                self.event("resume");
                Ok(())
            }
            "reset" => {
                self.event("reset");
                self.c.reset();
                self.episode += 1;
                if let Some(r) = self.recorder.as_mut() {
                    r.new_episode();
                }
                if let Some(s) = self.snapshots.as_mut() {
                    s.new_episode();
                }
                self.snapshot_if_due();
                self.finished = false;
                self.origin = None;
                self.lag_s = 0.0;
                self.publish_outputs();
                Ok(())
            }
            "state" => {
                reply.scene = Some(self.info.clone());
                Ok(())
            }
            other => Err(format!("ctl/{other}: not a control action")),
        };
        if let Err(e) = result {
            reply.ok = false;
            self.last_error = Some(e.clone());
            reply.error = Some(e);
        }
        reply.paused = self.paused;
        reply.t_s = self.c.time();
        self.publish_status();
        reply
    }

    fn step(&mut self, payload: Option<&[u8]>) -> Result<(), String> {
        if self.mode != Mode::Lockstep {
            return Err(format!(
                "ctl/step: this node runs in {} mode; stepping is for lockstep",
                self.mode.name()
            ));
        }
        let h = match payload {
            None | Some([]) => self.interval_s,
            Some(bytes) => {
                let r: StepRequest = serde_json::from_slice(bytes).map_err(|e| {
                    format!("ctl/step: {}: {e}", crate::wire::StepRequestSchema::NAME)
                })?;
                r.h_s.unwrap_or(self.interval_s)
            }
        };
        if !(h.is_finite() && h > 0.0 && h <= MAX_STEP_S) {
            return Err(format!(
                "ctl/step: h_s = {} is not a time in (0, {MAX_STEP_S}] s",
                crate::sph::Short(h)
            ));
        }
        if let Some(f) = &self.c.status().failure {
            return Err(format!("ctl/step: the simulation has failed: {f}"));
        }
        self.advance(self.c.time() + h);
        match &self.c.status().failure {
            Some(f) => Err(format!("ctl/step: {f}")),
            None => Ok(()),
        }
    }

    /// Advance to `t_s`, then publish and record the outputs (every advance does both).
    fn advance(&mut self, t_s: f64) {
        if let Err(e) = self.c.advance_to(t_s) {
            self.last_error = Some(e.to_string());
        }
        self.publish_outputs();
        if let Some(r) = self.recorder.as_mut() {
            if let Err(e) = r.particles_if_due(self.c.flume()) {
                self.last_error = Some(e);
            }
        }
        self.snapshot_if_due();
        if self.mode != Mode::Lockstep || self.last_status.elapsed() >= self.status_every {
            self.publish_status();
        }
    }

    /// A particle snapshot if one is due (a write failure is the node's last error; it keeps serving).
    fn snapshot_if_due(&mut self) {
        if let Some(s) = self.snapshots.as_mut() {
            if let Err(e) = s.if_due(self.c.flume()) {
                self.last_error = Some(format!("--snapshots: {e}"));
            }
        }
    }

    fn publish_outputs(&mut self) {
        let o = self.c.outputs().clone();
        let id = self.keys.id().to_string();
        let probes = &self.c.scene().probes;
        let g = GaugesMsg::from_outputs(&id, probes, &o);
        let w = WallLoadsMsg::from_outputs(&id, probes, &o);
        self.record(Topic::Gauges, o.t_s, &g);
        self.record(Topic::WallLoads, o.t_s, &w);
        for (p, bytes, what) in [
            (&self.pub_gauges, serde_json::to_vec(&g), "gauges"),
            (&self.pub_loads, serde_json::to_vec(&w), "wall/loads"),
        ] {
            if let Err(e) = p.put(bytes.expect("a message serialises")).wait() {
                self.last_error = Some(format!("zenoh: publish {what}: {e}"));
            }
        }
    }

    fn status_msg(&self) -> StatusMsg {
        StatusMsg {
            schema: Default::default(),
            id: self.keys.id().to_string(),
            mode: self.mode,
            paused: self.paused,
            finished: self.finished,
            lag_s: self.lag_s,
            dropped_inbound: self.dropped.load(Ordering::Relaxed),
            last_error: self.last_error.clone(),
            episode: self.episode,
            sim: self.c.status(),
        }
    }

    fn publish_status(&mut self) {
        self.last_status = Instant::now();
        let s = self.status_msg();
        self.record(Topic::Status, s.sim.t_s, &s);
        if let Err(e) = self
            .pub_status
            .put(serde_json::to_vec(&s).expect("a status serialises"))
            .wait()
        {
            self.last_error = Some(format!("zenoh: publish status: {e}"));
        }
    }
}
