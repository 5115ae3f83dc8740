//! The MCAP writer: one channel per topic with its JSON Schema, the scene as metadata, zstd chunks finished at
//! least every [`FLUSH_INTERVAL`] of wall time so that a killed process leaves a readable file.

use super::scene::SCENE_METADATA;
use crate::cosim::Outputs;
use crate::sph::{Flume, Probe};
use crate::wire::{GaugesMsg, PointCloud, SceneInfo, Topic, WallLoadsMsg};
use serde::Serialize;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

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
    /// Log time (ns) of simulated time 0 in this episode: the last log time written before the reset.
    episode_start_ns: u64,
    /// The latest log time written (ns).
    last_log_ns: u64,
}

/// The scene file (by its file name) and the files it names (by the names it uses), so that `replay --drive`
/// needs nothing but the recording: (name, media type, bytes).
fn attachments(scene: &SceneInfo) -> Result<Vec<(String, &'static str, Vec<u8>)>, String> {
    let source = Path::new(&scene.source);
    let Some(name) = source.file_name().map(|n| n.to_string_lossy().into_owned()) else {
        return Ok(Vec::new());
    };
    let json = source.extension().is_some_and(|e| e == "json");
    let media = if json {
        "application/json"
    } else {
        "application/toml"
    };
    let mut v = vec![(name, media, scene.text.clone().into_bytes())];
    let parsed = crate::scene::Scene::from_text(source, &scene.text, &scene.overrides)
        .map_err(|e| e.to_string())?;
    for f in super::scene::referenced_files(&parsed) {
        let p = source.parent().unwrap_or(Path::new(".")).join(&f);
        let data = std::fs::read(&p).map_err(|e| format!("{}: {e}", p.display()))?;
        if super::scene::relative_name(&f).is_ok() {
            v.push((f, "text/csv", data));
        }
    }
    Ok(v)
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
        for (name, media_type, data) in attachments(scene)? {
            w.attach(&mcap::Attachment {
                log_time: 0,
                create_time: 0,
                name,
                media_type: media_type.into(),
                data: data.into(),
            })
            .map_err(mcap_err(path))?;
        }
        let mut channels = BTreeMap::new();
        for t in Topic::ALL {
            if t == Topic::Particles && particles_every_s.is_none() {
                continue;
            }
            let schema = w
                .add_schema(t.schema_name(), "jsonschema", t.schema_json().as_bytes())
                .map_err(mcap_err(path))?;
            let ch = w
                .add_channel(schema, t.mcap_topic(), "json", &BTreeMap::new())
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
            episode_start_ns: 0,
            last_log_ns: 0,
        })
    }

    /// A `ctl/reset`: simulated time starts again from 0, log time goes on from the last one written.
    pub fn new_episode(&mut self) {
        self.episode_start_ns = self.last_log_ns;
        self.next_particles_s = 0.0;
    }

    /// The log time (ns) of simulated time `t_s` in this episode.
    pub fn log_time(&self, t_s: f64) -> u64 {
        self.episode_start_ns + log_time_ns(t_s)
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
        let log_time = self.log_time(t_s);
        let Some(w) = self.writer.as_mut() else {
            return Err(format!(
                "{}: the recording is finished",
                self.path.display()
            ));
        };
        self.sequence = self.sequence.wrapping_add(1);
        self.last_log_ns = self.last_log_ns.max(log_time);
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

    /// Record gauges and wall loads: every probe, `o` being outputs of a scene whose probes are `probes`.
    pub fn outputs(&mut self, id: &str, probes: &[Probe], o: &Outputs) -> Result<(), String> {
        self.write(
            Topic::Gauges,
            o.t_s,
            &GaugesMsg::from_outputs(id, probes, o),
        )?;
        self.write(
            Topic::WallLoads,
            o.t_s,
            &WallLoadsMsg::from_outputs(id, probes, o),
        )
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
        let cloud = PointCloud::of(self.log_time(t), flume.particles());
        self.write(Topic::Particles, t, &cloud)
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
