//! Driving a flume from a scene to its end time: rows of probe values to `series.csv`, a `summary.json`, and a
//! progress bar. Outputs appear under their final names only when the run has finished; a failed run leaves
//! `series.csv.partial` and `failure.json` instead.
//!
//! A run can write a [`Checkpoint`] at output rows (`run --checkpoint FILE --checkpoint-every S`), stop early
//! (`--stop-at T`) and be resumed from one (`--resume FILE`): the resumed run writes the same `series.csv`, bit
//! for bit, as a run never stopped. A checkpoint of another scene, version or output interval, or a damaged one,
//! is refused with the reason.

use crate::scene::Scene;
use crate::sph::{Flume, FlumeStats, SimError, Stage, StageObserver};
use serde::Serialize;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Wall-clock time per stage, for reports. This is the caller's clock, never the core's.
#[derive(Default, Debug, Clone)]
pub struct StageClock {
    started: Option<(Stage, Instant)>,
    pub totals: BTreeMap<&'static str, Duration>,
}

impl StageObserver for StageClock {
    fn begin(&mut self, stage: Stage) {
        self.started = Some((stage, Instant::now()));
    }
    fn end(&mut self, stage: Stage) {
        if let Some((s, t0)) = self.started.take() {
            debug_assert_eq!(s, stage);
            *self.totals.entry(stage.name()).or_default() += t0.elapsed();
        }
    }
}

impl StageClock {
    pub fn seconds(&self) -> BTreeMap<&'static str, f64> {
        self.totals
            .iter()
            .map(|(k, v)| (*k, v.as_secs_f64()))
            .collect()
    }
}

/// A probe as listed in the summary: its `series.csv` column, kind, unit and place.
#[derive(Debug, Serialize)]
pub struct ProbeInfo {
    pub name: String,
    pub kind: &'static str,
    pub unit: &'static str,
    pub x: Option<f64>,
    pub y: Option<f64>,
}

/// `summary.json`.
#[derive(Debug, Serialize)]
pub struct Summary {
    pub scene: PathBuf,
    /// `cosim::scene_fingerprint` in hex: the same physics, geometry, paddle and probes give the same value.
    pub scene_fingerprint: String,
    /// The sphflume version that ran it.
    pub version: &'static str,
    pub particles: usize,
    /// Fluid particles at the end: the scene's less those lost.
    pub fluid_particles: usize,
    /// Fluid particles removed because they left through the open top or end (splashes).
    pub lost_fluid_particles: usize,
    pub boundary_particles: usize,
    pub steps: u64,
    pub sim_time_s: f64,
    pub wall_time_s: f64,
    pub particle_steps_per_s: f64,
    pub threads: usize,
    pub dx_m: f64,
    pub h_m: f64,
    pub c0_m_s: f64,
    pub min_dt_s: f64,
    pub max_dt_s: f64,
    pub neighbour_rebuilds: u64,
    /// Wall time per stage of the step (s), plus `probes`: evaluating the scene's probes at the output times.
    pub stage_seconds: BTreeMap<&'static str, f64>,
    /// What the scene made the run compute, so that its cost can be read off.
    pub work: Work,
    pub probes: Vec<ProbeInfo>,
    pub series: &'static str,
}

/// The parts of the model a run pays for; each is there only when the scene names it (or takes its default).
#[derive(Debug, Serialize)]
pub struct Work {
    /// Mirror particles (walls of `mirror_particles`; none with `dynamic_boundary`).
    pub mirror_particles: usize,
    /// Whether the pair loop has viscosity terms (artificial α or laminar ν non-zero).
    pub viscosity_terms: bool,
    /// Whether the sponge stage runs.
    pub sponge: bool,
    /// Probes evaluated at each output time.
    pub probes: usize,
    /// Fluid particle-steps skipped ahead of the wave front (`sph.activity`), and their share of all.
    pub held_particle_steps: u64,
    pub held_fraction: f64,
}

/// Why a run did not finish.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{0}")]
    Sim(#[from] SimError),
    #[error("{0}")]
    Sink(String),
    #[error("{path}: {source}")]
    Checkpoint {
        path: PathBuf,
        source: CheckpointError,
    },
}

/// What the state of a run holds beyond the flume: where its output rows are. Written at an output row (after
/// the row), so resuming continues with the next one.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Checkpoint {
    pub format: u32,
    /// The sphflume version that wrote it (a checkpoint is refused by any other).
    pub version: String,
    /// [`crate::cosim::scene_fingerprint`] of the scene it ran.
    pub scene_fingerprint: u64,
    pub end_time_s: f64,
    pub output_interval_s: f64,
    /// The next output row to write (rows `0..next_row` are in `csv`).
    pub next_row: u64,
    /// `series.csv` so far: the header and rows `0..next_row`.
    pub csv: String,
    /// [`Flume::save_state`].
    pub flume: Vec<u8>,
}

/// The first bytes of a checkpoint file.
pub const CHECKPOINT_MAGIC: &[u8; 20] = b"sphflume checkpoint\n";
/// Bumped whenever [`Checkpoint`]'s layout or meaning changes.
pub const CHECKPOINT_FORMAT: u32 = 1;

/// Why a checkpoint was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CheckpointError {
    #[error("not a sphflume checkpoint (no `sphflume checkpoint` header)")]
    NotACheckpoint,
    #[error("the checkpoint is damaged or was changed (checksum mismatch)")]
    Checksum,
    #[error("the checkpoint does not decode: {0}")]
    Decode(String),
    #[error("checkpoint from sphflume {found} (checkpoint format {format}); this is {expected} (format {CHECKPOINT_FORMAT}): a checkpoint is resumed by the version that wrote it")]
    Version {
        found: String,
        format: u32,
        expected: String,
    },
    #[error("checkpoint of another scene (fingerprint {found:016x}; this scene, with its --set overrides, is {expected:016x})")]
    Scene { found: u64, expected: u64 },
    #[error("checkpoint of a run with {what} {found} s; this scene has {expected} s")]
    Timing {
        what: &'static str,
        found: f64,
        expected: f64,
    },
    #[error("the checkpoint's rows do not fit this scene: {0}")]
    Rows(String),
    #[error("the checkpoint's flume state is refused: {0}")]
    State(#[from] crate::sph::StateError),
}

impl Checkpoint {
    /// The file's bytes: magic, postcard body, FNV-1a of the body (8 bytes, little-endian).
    pub fn encode(&self) -> Vec<u8> {
        let body = postcard::to_stdvec(self).expect("a checkpoint serialises");
        let mut out = CHECKPOINT_MAGIC.to_vec();
        out.extend_from_slice(&body);
        out.extend_from_slice(&crate::sph::fnv1a(&body).to_le_bytes());
        out
    }

    /// Decode a checkpoint file and check that it is one of this version; the scene is checked by
    /// [`Checkpoint::check_scene`].
    pub fn decode(bytes: &[u8]) -> Result<Checkpoint, CheckpointError> {
        let rest = bytes
            .strip_prefix(CHECKPOINT_MAGIC.as_slice())
            .ok_or(CheckpointError::NotACheckpoint)?;
        if rest.len() < 8 {
            return Err(CheckpointError::Checksum);
        }
        let (body, sum) = rest.split_at(rest.len() - 8);
        if crate::sph::fnv1a(body).to_le_bytes() != sum {
            return Err(CheckpointError::Checksum);
        }
        let c: Checkpoint =
            postcard::from_bytes(body).map_err(|e| CheckpointError::Decode(e.to_string()))?;
        if c.format != CHECKPOINT_FORMAT || c.version != env!("CARGO_PKG_VERSION") {
            return Err(CheckpointError::Version {
                found: c.version,
                format: c.format,
                expected: env!("CARGO_PKG_VERSION").into(),
            });
        }
        Ok(c)
    }

    /// Refuse a checkpoint of another scene, end time or output interval.
    pub fn check_scene(&self, scene: &Scene) -> Result<(), CheckpointError> {
        let expected = crate::cosim::scene_fingerprint(scene);
        if self.scene_fingerprint != expected {
            return Err(CheckpointError::Scene {
                found: self.scene_fingerprint,
                expected,
            });
        }
        for (what, found, expected) in [
            ("run.end_time_s", self.end_time_s, scene.end_time_s),
            (
                "run.output_interval_s",
                self.output_interval_s,
                scene.output_interval_s,
            ),
        ] {
            if found.to_bits() != expected.to_bits() {
                return Err(CheckpointError::Timing {
                    what,
                    found,
                    expected,
                });
            }
        }
        let rows = self.csv.lines().count() as u64;
        if rows != self.next_row + 1 {
            return Err(CheckpointError::Rows(format!(
                "{rows} lines for {} rows and a header",
                self.next_row
            )));
        }
        Ok(())
    }

    /// Read and check a checkpoint file for `scene`.
    pub fn load(path: &Path, scene: &Scene) -> Result<Checkpoint, RunError> {
        let bytes = std::fs::read(path).map_err(io(path))?;
        let err = |source| RunError::Checkpoint {
            path: path.to_path_buf(),
            source,
        };
        let c = Checkpoint::decode(&bytes).map_err(err)?;
        c.check_scene(scene).map_err(err)?;
        Ok(c)
    }
}

/// How a run is checkpointed, stopped and resumed (all off by default).
#[derive(Debug, Default)]
pub struct RunControl {
    /// Write checkpoints here (atomically: a temporary file, then a rename), and the final state at the end.
    pub checkpoint: Option<PathBuf>,
    /// A checkpoint at the first output row at least this much simulated time (s) after the last one.
    pub checkpoint_every_s: Option<f64>,
    /// Stop after the first output row at or after this simulated time (s), writing a checkpoint.
    pub stop_at_s: Option<f64>,
    /// Continue from this checkpoint, read from this file (already checked against the scene).
    pub resume: Option<(PathBuf, Checkpoint)>,
}

/// How a run ended without an error.
#[derive(Debug)]
pub enum RunEnd {
    Finished(Summary),
    /// Stopped by [`RunControl::stop_at_s`] after the row at `t_s`, with its checkpoint written.
    Stopped {
        t_s: f64,
        checkpoint: PathBuf,
    },
}

/// Something that sees the flume at every output row, e.g. the MCAP recorder of `run --record`. `()` sees
/// nothing.
pub trait RowSink {
    fn row(&mut self, scene: &Scene, flume: &Flume) -> Result<(), String>;
    /// The run is over (finished or failed).
    fn finish(&mut self, _flume: &Flume) -> Result<(), String> {
        Ok(())
    }
}

impl RowSink for () {
    fn row(&mut self, _: &Scene, _: &Flume) -> Result<(), String> {
        Ok(())
    }
}

/// Several sinks, shown every row in turn (e.g. `--record` and `--snapshots`); each is finished.
impl RowSink for Vec<&mut dyn RowSink> {
    fn row(&mut self, scene: &Scene, flume: &Flume) -> Result<(), String> {
        self.iter_mut().try_for_each(|s| s.row(scene, flume))
    }
    fn finish(&mut self, flume: &Flume) -> Result<(), String> {
        let results: Vec<_> = self.iter_mut().map(|s| s.finish(flume)).collect();
        results.into_iter().collect()
    }
}

fn io(path: &Path) -> impl Fn(std::io::Error) -> RunError + '_ {
    move |source| RunError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Write `bytes` to `path` through a temporary file and a rename, so a reader never sees half a file.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), RunError> {
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(".tmp");
    let tmp = path.with_file_name(name);
    std::fs::write(&tmp, bytes).map_err(io(&tmp))?;
    std::fs::rename(&tmp, path).map_err(io(path))
}

/// Run `scene` to its end time in the current rayon pool, writing into `out`.
pub fn run_scene(scene: &Scene, out: &Path, progress: bool) -> Result<Summary, RunError> {
    run_scene_with(scene, out, progress, &mut ())
}

/// As [`run_scene`], showing every output row to `sink` too.
pub fn run_scene_with(
    scene: &Scene,
    out: &Path,
    progress: bool,
    sink: &mut dyn RowSink,
) -> Result<Summary, RunError> {
    match run_scene_controlled(scene, out, progress, sink, RunControl::default())? {
        RunEnd::Finished(s) => Ok(s),
        RunEnd::Stopped { .. } => unreachable!("no stop time was given"),
    }
}

/// As [`run_scene_with`], with checkpoints, an early stop or a resume as `control` says.
pub fn run_scene_controlled(
    scene: &Scene,
    out: &Path,
    progress: bool,
    sink: &mut dyn RowSink,
    control: RunControl,
) -> Result<RunEnd, RunError> {
    for (name, v) in [
        ("--checkpoint-every", control.checkpoint_every_s),
        ("--stop-at", control.stop_at_s),
    ] {
        if let Some(v) = v {
            if !(v.is_finite() && v >= 0.0) {
                return Err(RunError::Sink(format!("{name}: {v} s is not a time ≥ 0")));
            }
        }
    }
    if control.checkpoint.is_none()
        && (control.checkpoint_every_s.is_some() || control.stop_at_s.is_some())
    {
        return Err(RunError::Sink(
            "--checkpoint-every and --stop-at need --checkpoint FILE".into(),
        ));
    }
    std::fs::create_dir_all(out).map_err(io(out))?;
    let series = out.join("series.csv");
    let partial = out.join("series.csv.partial");
    let summary_path = out.join("summary.json");
    let failure_path = out.join("failure.json");
    for stale in [&series, &summary_path, &failure_path] {
        if stale.exists() {
            std::fs::remove_file(stale).map_err(io(stale))?;
        }
    }

    let t_wall = Instant::now();
    let mut flume = scene.flume();
    let mut csv = BufWriter::new(File::create(&partial).map_err(io(&partial))?);
    let first_row = match &control.resume {
        Some((path, c)) => {
            flume
                .restore_state(&c.flume)
                .map_err(|e| RunError::Checkpoint {
                    path: path.clone(),
                    source: e.into(),
                })?;
            csv.write_all(c.csv.as_bytes()).map_err(io(&partial))?;
            c.next_row
        }
        None => {
            write!(csv, "t").map_err(io(&partial))?;
            for p in &scene.probes {
                write!(csv, ",{}", p.name).map_err(io(&partial))?;
            }
            writeln!(csv).map_err(io(&partial))?;
            0
        }
    };
    let mut last_checkpoint_s = flume.time();

    let bar = if progress {
        let b = indicatif::ProgressBar::new(1000);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{bar:40} {percent:>3}% t = {msg} [{elapsed} < {eta}]",
            )
            .expect("a valid template"),
        );
        b
    } else {
        indicatif::ProgressBar::hidden()
    };

    let mut clock = StageClock::default();
    let n_rows = (scene.end_time_s / scene.output_interval_s)
        .round()
        .max(1.0) as u64;
    if first_row > n_rows + 1 {
        return Err(RunError::Checkpoint {
            path: control.resume.map(|(p, _)| p).unwrap_or_default(),
            source: CheckpointError::Rows(format!(
                "it resumes at row {first_row}; this run has {} rows",
                n_rows + 1
            )),
        });
    }
    let mut result = Ok(());
    let mut stopped = None;
    for row in first_row..=n_rows {
        // Output times are computed, not accumulated, so row k is at exactly k × interval (the last at end).
        let t = if row == n_rows {
            scene.end_time_s
        } else {
            row as f64 * scene.output_interval_s
        };
        if let Err(e) = flume.advance_to_observed(t, &mut clock) {
            result = Err(e);
            break;
        }
        sink.row(scene, &flume).map_err(RunError::Sink)?;
        let t_probes = Instant::now();
        let obs = flume.observe(&scene.probes);
        *clock.totals.entry("probes").or_default() += t_probes.elapsed();
        write!(csv, "{}", obs.t_s).map_err(io(&partial))?;
        for v in &obs.values {
            write!(csv, ",{v}").map_err(io(&partial))?;
        }
        writeln!(csv).map_err(io(&partial))?;
        bar.set_position((1000.0 * t / scene.end_time_s) as u64);
        bar.set_message(format!("{t:.4} s, {} steps", flume.stats().steps));
        let last = row == n_rows;
        let stop = !last && control.stop_at_s.is_some_and(|s| t >= s);
        let due = control
            .checkpoint_every_s
            .is_some_and(|e| t >= last_checkpoint_s + e);
        if let (Some(path), true) = (&control.checkpoint, stop || due || last) {
            // The last row's checkpoint is the final state (resuming it only writes the outputs).
            csv.flush().map_err(io(&partial))?;
            let c = Checkpoint {
                format: CHECKPOINT_FORMAT,
                version: env!("CARGO_PKG_VERSION").into(),
                scene_fingerprint: crate::cosim::scene_fingerprint(scene),
                end_time_s: scene.end_time_s,
                output_interval_s: scene.output_interval_s,
                next_row: row + 1,
                csv: std::fs::read_to_string(&partial).map_err(io(&partial))?,
                flume: flume.save_state(),
            };
            write_atomic(path, &c.encode())?;
            last_checkpoint_s = t;
            if stop {
                stopped = Some((t, path.clone()));
                break;
            }
        }
    }
    csv.flush().map_err(io(&partial))?;
    drop(csv);
    bar.finish_and_clear();
    sink.finish(&flume).map_err(RunError::Sink)?;

    if let Err(e) = result {
        let json = serde_json::to_vec_pretty(&e).expect("an error serialises");
        write_atomic(&failure_path, &json)?;
        return Err(e.into());
    }
    if let Some((t_s, checkpoint)) = stopped {
        return Ok(RunEnd::Stopped { t_s, checkpoint });
    }
    std::fs::rename(&partial, &series).map_err(io(&series))?;

    let wall = t_wall.elapsed().as_secs_f64();
    let ps = flume.particles();
    let FlumeStats {
        steps,
        neighbour_rebuilds,
        min_dt_s,
        max_dt_s,
        held_particle_steps,
        ..
    } = flume.stats();
    let p = &scene.params;
    let summary = Summary {
        scene: scene.source.clone(),
        scene_fingerprint: format!("{:016x}", crate::cosim::scene_fingerprint(scene)),
        version: env!("CARGO_PKG_VERSION"),
        particles: ps.len(),
        fluid_particles: ps.n_fluid(),
        lost_fluid_particles: flume.lost_particles(),
        boundary_particles: ps.n_boundary,
        steps,
        sim_time_s: flume.time(),
        wall_time_s: wall,
        particle_steps_per_s: ps.len() as f64 * steps as f64 / wall,
        threads: rayon::current_num_threads(),
        dx_m: scene.params.dx_m,
        h_m: scene.params.h_m,
        c0_m_s: scene.params.c0_m_s,
        min_dt_s,
        max_dt_s,
        neighbour_rebuilds,
        stage_seconds: clock.seconds(),
        work: Work {
            mirror_particles: ps.n_boundary - ps.n_evolving,
            viscosity_terms: p.artificial_viscosity_alpha != 0.0
                || p.kinematic_viscosity_m2_s != 0.0,
            sponge: scene.geometry.sponge.is_some(),
            probes: scene.probes.len(),
            held_particle_steps,
            held_fraction: held_particle_steps as f64 / (ps.n_fluid() as f64 * steps.max(1) as f64),
        },
        probes: scene
            .probes
            .iter()
            .map(|p| {
                let (x, y) = p.location();
                ProbeInfo {
                    name: p.name.clone(),
                    kind: p.kind.name(),
                    unit: p.unit().symbol(),
                    x,
                    y,
                }
            })
            .collect(),
        series: "series.csv",
    };
    write_atomic(
        &summary_path,
        &serde_json::to_vec_pretty(&summary).expect("a summary serialises"),
    )?;
    Ok(RunEnd::Finished(summary))
}

/// The builder of a rayon pool of `threads` (all cores when `None`; 0 is refused): the one reading of
/// `--threads`, for [`thread_pool`] and for a global pool (`sphflume serve`).
pub fn thread_pool_builder(threads: Option<usize>) -> Result<rayon::ThreadPoolBuilder, String> {
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        if n == 0 {
            return Err("--threads must be at least 1".into());
        }
        b = b.num_threads(n);
    }
    Ok(b)
}

/// A rayon pool of `threads` (all cores when `None`).
pub fn thread_pool(threads: Option<usize>) -> Result<rayon::ThreadPool, String> {
    thread_pool_builder(threads)?
        .build()
        .map_err(|e| e.to_string())
}
