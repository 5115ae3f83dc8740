//! MCAP recording and replay, without zenoh.
//!
//! A recording holds, on channels named by [`Topic`] and described by the JSON Schemas of [`crate::wire`]:
//! every paddle command received (`paddle/cmd`, at the simulated time it was applied), every command refused
//! before the component (`paddle/cmd/rejected`), every output (`gauges`, `wall/loads`), `status`, control
//! events that change the simulation (`ctl/events`), and, if asked, the particles (`particles`, as
//! `foxglove.PointCloud`). The scene (file text, overrides, fingerprint) is the metadata record
//! [`SCENE_METADATA`]. Log time is simulated time in ns (after a `ctl/reset` it starts again from 0: read in file
//! order, not log-time order). Chunks are zstd-compressed and finished at least every
//! [`FLUSH_INTERVAL`] of wall time, so a killed process leaves a file readable up to its last finished chunk.
//!
//! [`drive`] runs a new simulation with a recording's commands and control events, advancing to each recorded
//! output's time, and reports the largest difference from the recorded outputs: zero (bit-identical) when the
//! recording was made by the same version.

use crate::cosim::{Component, Outputs};
use crate::scene::Scene;
use crate::sph::Flume;
use crate::wire::{
    ControlEvent, GaugesMsg, PaddleCmdMsg, PointCloud, RejectedMsg, SceneInfo, StatusMsg, Topic,
    WallLoadsMsg,
};
use serde::Serialize;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Name of the metadata record that stores the scene.
pub const SCENE_METADATA: &str = "sphflume.scene";
/// Longest wall time between finished chunks.
pub const FLUSH_INTERVAL: Duration = Duration::from_millis(500);
/// Chunks are finished once they hold this many bytes (uncompressed).
pub const CHUNK_BYTES: u64 = 256 * 1024;

/// Simulated time (s) as MCAP log time (ns).
pub fn log_time_ns(t_s: f64) -> u64 {
    (t_s.max(0.0) * 1e9).round() as u64
}

/// An MCAP file being written.
pub struct Recorder {
    path: PathBuf,
    writer: Option<mcap::Writer<BufWriter<File>>>,
    channels: BTreeMap<Topic, u16>,
    sequence: u32,
    last_flush: Instant,
    /// Messages written since the last finished chunk.
    dirty: bool,
    /// Record the particles every this many seconds of simulated time (`None`: never).
    particles_every_s: Option<f64>,
    next_particles_s: f64,
}

fn mcap_err(path: &Path) -> impl Fn(mcap::McapError) -> String + '_ {
    move |e| format!("{}: MCAP: {e}", path.display())
}

impl Recorder {
    /// Create `path` and write the scene into it.
    pub fn create(
        path: &Path,
        scene: &SceneInfo,
        id: &str,
        mode: &str,
        particles_every_s: Option<f64>,
    ) -> Result<Recorder, String> {
        if let Some(p) = particles_every_s {
            if !(p.is_finite() && p > 0.0) {
                return Err(format!("--record-particles: {p} s is not a positive time"));
            }
        }
        let file = File::create(path).map_err(|e| format!("{}: {e}", path.display()))?;
        let mut w = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .chunk_size(Some(CHUNK_BYTES))
            .profile("")
            .library(concat!("sphflume ", env!("CARGO_PKG_VERSION")))
            .create(BufWriter::new(file))
            .map_err(mcap_err(path))?;
        let mut meta = BTreeMap::new();
        meta.insert("source".into(), scene.source.clone());
        meta.insert("text".into(), scene.text.clone());
        meta.insert(
            "overrides".into(),
            serde_json::to_string(&scene.overrides).expect("strings serialise"),
        );
        meta.insert("fingerprint".into(), scene.fingerprint.clone());
        meta.insert("interval_s".into(), format!("{}", scene.interval_s));
        meta.insert("id".into(), id.to_string());
        meta.insert("mode".into(), mode.to_string());
        meta.insert("version".into(), env!("CARGO_PKG_VERSION").to_string());
        w.write_metadata(&mcap::records::Metadata {
            name: SCENE_METADATA.into(),
            metadata: meta,
        })
        .map_err(mcap_err(path))?;
        let mut channels = BTreeMap::new();
        for t in Topic::ALL {
            if t == Topic::Particles && particles_every_s.is_none() {
                continue;
            }
            let schema = w
                .add_schema(t.schema_name(), "jsonschema", t.schema_json().as_bytes())
                .map_err(mcap_err(path))?;
            let ch = w
                .add_channel(schema, t.name(), "json", &BTreeMap::new())
                .map_err(mcap_err(path))?;
            channels.insert(t, ch);
        }
        w.flush().map_err(mcap_err(path))?;
        Ok(Recorder {
            path: path.to_path_buf(),
            writer: Some(w),
            channels,
            sequence: 0,
            last_flush: Instant::now(),
            dirty: false,
            particles_every_s,
            next_particles_s: 0.0,
        })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Record `msg` on `topic` at simulated time `t_s`.
    pub fn write<T: Serialize>(&mut self, topic: Topic, t_s: f64, msg: &T) -> Result<(), String> {
        let bytes = serde_json::to_vec(msg).expect("a message serialises");
        self.write_bytes(topic, t_s, &bytes)
    }

    /// Record a message already serialised (it must match the topic's schema).
    pub fn write_bytes(&mut self, topic: Topic, t_s: f64, bytes: &[u8]) -> Result<(), String> {
        let Some(&channel_id) = self.channels.get(&topic) else {
            return Ok(());
        };
        let Some(w) = self.writer.as_mut() else {
            return Err(format!(
                "{}: the recording is finished",
                self.path.display()
            ));
        };
        self.sequence = self.sequence.wrapping_add(1);
        let log_time = log_time_ns(t_s);
        w.write_to_known_channel(
            &mcap::records::MessageHeader {
                channel_id,
                sequence: self.sequence,
                log_time,
                publish_time: log_time,
            },
            bytes,
        )
        .map_err(mcap_err(&self.path))?;
        self.dirty = true;
        self.flush_if_due()
    }

    /// How long until [`Recorder::flush_if_due`] would finish the chunk (`None`: it holds nothing). An idle
    /// writer waits at most this long, so that a chunk is finished within [`FLUSH_INTERVAL`] of its first message
    /// even when nothing more is written.
    pub fn flush_due_in(&self) -> Option<Duration> {
        self.dirty
            .then(|| FLUSH_INTERVAL.saturating_sub(self.last_flush.elapsed()))
    }

    /// Finish the chunk if it holds messages and [`FLUSH_INTERVAL`] has passed since the last one.
    pub fn flush_if_due(&mut self) -> Result<(), String> {
        if self.dirty && self.last_flush.elapsed() >= FLUSH_INTERVAL {
            self.flush()?;
        }
        Ok(())
    }

    /// Record gauges and wall loads.
    pub fn outputs(&mut self, id: &str, o: &Outputs) -> Result<(), String> {
        self.write(Topic::Gauges, o.t_s, &GaugesMsg::from_outputs(id, o))?;
        self.write(Topic::WallLoads, o.t_s, &WallLoadsMsg::from_outputs(id, o))
    }

    /// Record the particles if one interval has passed since the last time.
    pub fn particles_if_due(&mut self, flume: &Flume) -> Result<(), String> {
        let Some(every) = self.particles_every_s else {
            return Ok(());
        };
        let t = flume.time();
        if t + 1e-12 < self.next_particles_s {
            return Ok(());
        }
        self.next_particles_s = (((t / every) + 1e-9).floor() + 1.0) * every;
        self.write(Topic::Particles, t, &PointCloud::of(t, flume.particles()))
    }

    /// Finish the current chunk and flush to the file.
    pub fn flush(&mut self) -> Result<(), String> {
        self.last_flush = Instant::now();
        self.dirty = false;
        match self.writer.as_mut() {
            Some(w) => w.flush().map_err(mcap_err(&self.path)),
            None => Ok(()),
        }
    }

    /// Write the summary and close the file.
    pub fn finish(&mut self) -> Result<(), String> {
        match self.writer.take() {
            Some(mut w) => w.finish().map(|_| ()).map_err(mcap_err(&self.path)),
            None => Ok(()),
        }
    }
}

impl Drop for Recorder {
    fn drop(&mut self) {
        let _ = self.finish();
    }
}

/// What `sphflume run --record` records: outputs and status at every row, particles at their interval.
pub struct RunRecorder {
    pub recorder: Recorder,
    pub id: String,
}

impl RunRecorder {
    fn status(&mut self, scene: &Scene, flume: &Flume) -> Result<(), String> {
        let st = flume.stats();
        let msg = StatusMsg {
            schema: Default::default(),
            id: self.id.clone(),
            mode: crate::wire::Mode::Batch,
            paused: false,
            finished: flume.time() >= scene.end_time_s,
            lag_s: 0.0,
            dropped_inbound: 0,
            last_error: flume.failure().map(|e| e.to_string()),
            sim: crate::cosim::Status {
                t_s: flume.time(),
                step: st.steps,
                dt_s: st.last_dt_s,
                particles: flume.particles().len(),
                accepted_commands: 0,
                rejected_commands: BTreeMap::new(),
                last_rejection: None,
                failure: flume.failure().cloned(),
            },
        };
        self.recorder.write(Topic::Status, flume.time(), &msg)
    }
}

impl crate::run::RowSink for RunRecorder {
    fn row(&mut self, scene: &Scene, flume: &Flume) -> Result<(), String> {
        let o = crate::cosim::outputs_of(scene, flume);
        self.recorder.outputs(&self.id, &o)?;
        self.status(scene, flume)?;
        self.recorder.particles_if_due(flume)
    }
    fn finish(&mut self, flume: &Flume) -> Result<(), String> {
        if flume.failure().is_some() {
            // The scene is not at hand here; a failed run's status says so through `last_error`.
            let st = StatusMsg {
                schema: Default::default(),
                id: self.id.clone(),
                mode: crate::wire::Mode::Batch,
                paused: false,
                finished: true,
                lag_s: 0.0,
                dropped_inbound: 0,
                last_error: flume.failure().map(|e| e.to_string()),
                sim: crate::cosim::Status {
                    t_s: flume.time(),
                    step: flume.stats().steps,
                    dt_s: flume.stats().last_dt_s,
                    particles: flume.particles().len(),
                    accepted_commands: 0,
                    rejected_commands: BTreeMap::new(),
                    last_rejection: None,
                    failure: flume.failure().cloned(),
                },
            };
            self.recorder.write(Topic::Status, flume.time(), &st)?;
        }
        self.recorder.finish()
    }
}

/// The scene as a recording stores it.
#[derive(Clone, Debug, Default)]
pub struct RecordedScene {
    pub source: String,
    pub text: String,
    pub overrides: Vec<String>,
    pub fingerprint: String,
    pub id: String,
    pub mode: String,
    pub version: String,
}

impl RecordedScene {
    /// Validate the stored scene again.
    pub fn scene(&self) -> Result<Scene, String> {
        Scene::from_text(Path::new(&self.source), &self.text, &self.overrides)
            .map_err(|e| format!("the recorded scene: {e}"))
    }
}

/// One recorded message.
#[derive(Clone, Debug)]
pub struct Recorded {
    pub topic: String,
    pub log_time_ns: u64,
    pub data: Vec<u8>,
}

/// A recording read back, in file order.
#[derive(Clone, Debug)]
pub struct Recording {
    pub scene: Option<RecordedScene>,
    pub messages: Vec<Recorded>,
    /// Why reading stopped before the end (a file cut short by a killed process), if it did.
    pub truncated: Option<String>,
}

/// Read every message of an MCAP file in file order; a file cut short is read up to its last whole chunk.
pub fn read(path: &Path) -> Result<Recording, String> {
    let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
    read_bytes(&bytes).map_err(|e| format!("{}: {e}", path.display()))
}

/// Largest uncompressed chunk a recording may declare: over 1024 × its compressed size, or over 1 GiB, it is
/// taken as damage (the MCAP reader would allocate what the chunk declares before decompressing).
pub const MAX_CHUNK_EXPANSION: u64 = 1024;
const MAX_CHUNK_BYTES: u64 = 1 << 30;

/// The longest prefix of `bytes` whose chunks declare plausible sizes, and why it stops short, if it does.
/// Records are walked as MCAP frames them (opcode u8, length u64 LE); a chunk's header is
/// start u64, end u64, uncompressed size u64, crc u32, compression (u32 length + text), records length u64.
fn plausible_prefix(bytes: &[u8]) -> (&[u8], Option<String>) {
    let u64_at = |b: &[u8], i: usize| -> Option<u64> {
        Some(u64::from_le_bytes(b.get(i..i + 8)?.try_into().ok()?))
    };
    let mut pos = 8usize.min(bytes.len());
    while let Some(len) = u64_at(bytes, pos + 1) {
        let Some(end) = usize::try_from(len)
            .ok()
            .and_then(|l| (pos + 9).checked_add(l))
            .filter(|&e| e <= bytes.len())
        else {
            break; // cut short: the reader reports it
        };
        if bytes[pos] == 0x06 {
            let body = &bytes[pos + 9..end];
            let uncompressed = u64_at(body, 16).unwrap_or(u64::MAX);
            let compressed = body.len() as u64;
            if uncompressed > MAX_CHUNK_BYTES
                || uncompressed > compressed.saturating_mul(MAX_CHUNK_EXPANSION).max(1 << 20)
            {
                return (
                    &bytes[..pos],
                    Some(format!(
                        "a chunk at byte {pos} declares {uncompressed} bytes uncompressed from {compressed}: damaged"
                    )),
                );
            }
        }
        pos = end;
    }
    (bytes, None)
}

/// The records of an MCAP file held in memory, chunks flattened (as `mcap::read::ChunkFlattener`, with a bound
/// on every record's length).
struct BoundedRecords<'a> {
    buf: &'a [u8],
    reader: mcap::sans_io::LinearReader,
}

impl<'a> Iterator for BoundedRecords<'a> {
    type Item = Result<mcap::records::Record<'a>, mcap::McapError>;

    fn next(&mut self) -> Option<Self::Item> {
        use mcap::sans_io::LinearReadEvent;
        while let Some(event) = self.reader.next_event() {
            match event {
                Ok(LinearReadEvent::ReadRequest(need)) => {
                    let n = need.min(self.buf.len());
                    self.reader.insert(n).copy_from_slice(&self.buf[..n]);
                    self.reader.notify_read(n);
                    self.buf = &self.buf[n..];
                }
                Ok(LinearReadEvent::Record { data, opcode }) => {
                    return Some(mcap::parse_record(opcode, data).map(|r| r.into_owned()))
                }
                Err(e) => return Some(Err(e)),
            }
        }
        None
    }
}

/// As [`read`], from the file's bytes. Never panics, whatever the bytes.
pub fn read_bytes(bytes: &[u8]) -> Result<Recording, String> {
    let mut rec = Recording {
        scene: None,
        messages: Vec::new(),
        truncated: None,
    };
    let (bytes, damaged) = plausible_prefix(bytes);
    let mut topics: BTreeMap<u16, String> = BTreeMap::new();
    // The records of the file with those of its chunks, every record's declared length bounded (a damaged
    // length would otherwise be allocated before it is found to be short).
    let limit = bytes
        .len()
        .saturating_mul(64)
        .clamp(4 << 20, MAX_CHUNK_BYTES as usize);
    let reader = BoundedRecords {
        buf: bytes,
        reader: mcap::sans_io::LinearReader::new_with_options(
            mcap::sans_io::LinearReaderOptions::default()
                .with_skip_end_magic(true)
                .with_record_length_limit(limit),
        ),
    };
    for (k, r) in reader.enumerate() {
        match r {
            Err(e) if k == 0 => return Err(format!("not an MCAP file: {e}")),
            Ok(mcap::records::Record::Channel(c)) => {
                topics.insert(c.id, c.topic.clone());
            }
            Ok(mcap::records::Record::Message { header, data }) => {
                let topic = topics
                    .get(&header.channel_id)
                    .cloned()
                    .unwrap_or_else(|| format!("<channel {}>", header.channel_id));
                rec.messages.push(Recorded {
                    topic,
                    log_time_ns: header.log_time,
                    data: data.into_owned(),
                });
            }
            Ok(mcap::records::Record::Metadata(m)) if m.name == SCENE_METADATA => {
                let g = |k: &str| m.metadata.get(k).cloned().unwrap_or_default();
                rec.scene = Some(RecordedScene {
                    source: g("source"),
                    text: g("text"),
                    overrides: serde_json::from_str(&g("overrides")).unwrap_or_default(),
                    fingerprint: g("fingerprint"),
                    id: g("id"),
                    mode: g("mode"),
                    version: g("version"),
                });
            }
            Ok(mcap::records::Record::DataEnd(_)) => break,
            Ok(_) => {}
            Err(e) => {
                rec.truncated = Some(e.to_string());
                break;
            }
        }
    }
    if let Some(d) = damaged {
        rec.truncated.get_or_insert(d);
    }
    Ok(rec)
}

/// A recorded message decoded by its topic, as `replay --drive` reads it.
#[derive(Clone, Debug)]
pub enum Decoded {
    Command(PaddleCmdMsg),
    Rejected(RejectedMsg),
    Event(ControlEvent),
    Gauges(GaugesMsg),
    Loads(WallLoadsMsg),
    /// A topic `replay --drive` does not read (status, particles, another program's).
    Other,
}

/// Decode one recorded message by its topic.
pub fn decode(m: &Recorded) -> Result<Decoded, serde_json::Error> {
    let d = &m.data;
    Ok(match Topic::from_name(&m.topic) {
        Some(Topic::PaddleCmd) => Decoded::Command(serde_json::from_slice(d)?),
        Some(Topic::Rejected) => Decoded::Rejected(serde_json::from_slice(d)?),
        Some(Topic::ControlEvents) => Decoded::Event(serde_json::from_slice(d)?),
        Some(Topic::Gauges) => Decoded::Gauges(serde_json::from_slice(d)?),
        Some(Topic::WallLoads) => Decoded::Loads(serde_json::from_slice(d)?),
        _ => Decoded::Other,
    })
}

/// What `replay --drive` found.
#[derive(Clone, Debug, Serialize)]
pub struct DriveReport {
    pub recording: PathBuf,
    pub recorded_version: String,
    pub commands: u64,
    pub rejected_before_component: u64,
    pub resets: u64,
    /// Recorded output messages compared (`gauges` and `wall/loads`).
    pub outputs_compared: u64,
    pub values_compared: u64,
    /// Largest |recorded − replayed| over every compared value (paddle state, gauges, loads).
    pub max_abs_difference: f64,
    /// Where it was: topic, probe name, time.
    pub max_difference_at: Option<String>,
    /// Whether every compared value was bit-identical.
    pub bit_identical: bool,
    /// Compared messages whose step or probe list differed from the replay's.
    pub mismatched_messages: u64,
    pub truncated: Option<String>,
    /// The replay's own failure, if it blew up.
    pub failure: Option<String>,
}

/// Run a new simulation from a recording's scene, commands and control events, and compare its outputs with
/// the recorded ones.
pub fn drive(path: &Path) -> Result<DriveReport, String> {
    let rec = read(path)?;
    let Some(rs) = rec.scene.clone() else {
        return Err(format!(
            "{}: no `{SCENE_METADATA}` metadata: not a sphflume recording",
            path.display()
        ));
    };
    let scene = rs.scene()?;
    let mut c = Component::new(scene);
    let mut report = DriveReport {
        recording: path.to_path_buf(),
        recorded_version: rs.version.clone(),
        commands: 0,
        rejected_before_component: 0,
        resets: 0,
        outputs_compared: 0,
        values_compared: 0,
        max_abs_difference: 0.0,
        max_difference_at: None,
        bit_identical: true,
        mismatched_messages: 0,
        truncated: rec.truncated.clone(),
        failure: None,
    };
    let note = |report: &mut DriveReport, what: String, a: f64, b: f64| {
        report.values_compared += 1;
        if a.to_bits() != b.to_bits() {
            report.bit_identical = false;
            let d = (a - b).abs();
            let d = if d.is_nan() { f64::INFINITY } else { d };
            if d >= report.max_abs_difference {
                report.max_abs_difference = d;
                report.max_difference_at = Some(what);
            }
        }
    };
    let bad = |m: &Recorded, e: serde_json::Error| {
        format!(
            "{}: a `{}` message at log time {} ns does not parse: {e}",
            path.display(),
            m.topic,
            m.log_time_ns
        )
    };
    for m in &rec.messages {
        match decode(m).map_err(|e| bad(m, e))? {
            Decoded::Command(cmd) => {
                report.commands += 1;
                let _ = c.command(cmd.command());
            }
            Decoded::Rejected(r) => {
                report.rejected_before_component += 1;
                c.count_rejection(&r.code, r.message);
            }
            Decoded::Event(e) => {
                if e.action == "reset" {
                    report.resets += 1;
                    c.reset();
                }
            }
            Decoded::Gauges(g) => {
                let o = advance(&mut c, g.t_s, &mut report);
                report.outputs_compared += 1;
                let mine = GaugesMsg::from_outputs(&g.id, &o);
                if mine.step != g.step || mine.gauges.len() != g.gauges.len() {
                    report.mismatched_messages += 1;
                }
                let at = |what: &str| format!("gauges {what} at t = {} s", g.t_s);
                note(&mut report, at("paddle_x_m"), g.paddle_x_m, mine.paddle_x_m);
                note(
                    &mut report,
                    at("paddle_u_m_s"),
                    g.paddle_u_m_s,
                    mine.paddle_u_m_s,
                );
                for (a, b) in g.gauges.iter().zip(&mine.gauges) {
                    note(&mut report, at(&a.name), a.value, b.value);
                }
            }
            Decoded::Loads(w) => {
                let o = advance(&mut c, w.t_s, &mut report);
                report.outputs_compared += 1;
                let mine = WallLoadsMsg::from_outputs(&w.id, &o);
                if mine.step != w.step || mine.loads.len() != w.loads.len() {
                    report.mismatched_messages += 1;
                }
                for (a, b) in w.loads.iter().zip(&mine.loads) {
                    note(
                        &mut report,
                        format!("wall/loads {} at t = {} s", a.name, w.t_s),
                        a.value,
                        b.value,
                    );
                }
            }
            Decoded::Other => {}
        }
    }
    if report.mismatched_messages > 0 {
        report.bit_identical = false;
    }
    Ok(report)
}

fn advance(c: &mut Component, t_s: f64, report: &mut DriveReport) -> Outputs {
    match c.advance_to(t_s) {
        Ok(o) => o,
        Err(e) => {
            report.failure.get_or_insert_with(|| e.to_string());
            c.outputs().clone()
        }
    }
}

/// Read and validate a scene file, keeping its text for recordings and `ctl/state`.
pub fn load_scene(
    path: &Path,
    overrides: &[String],
    interval_s: Option<f64>,
) -> Result<(Scene, SceneInfo), String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
    let scene = Scene::from_text(path, &text, overrides).map_err(|e| e.to_string())?;
    let interval_s = match interval_s {
        Some(i) if !(i.is_finite() && i > 0.0) => {
            return Err(format!("--interval: {i} s is not a positive time"))
        }
        Some(i) => i,
        None => scene.output_interval_s,
    };
    let info = SceneInfo {
        source: path.display().to_string(),
        text,
        overrides: overrides.to_vec(),
        fingerprint: format!("{:016x}", crate::cosim::scene_fingerprint(&scene)),
        end_time_s: scene.end_time_s,
        interval_s,
        takes_commands: scene.geometry.tank.paddle.is_some()
            && matches!(
                scene.paddle_motion,
                crate::sph::PaddleMotion::External { .. }
            ),
    };
    Ok((scene, info))
}
