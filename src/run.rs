//! Driving a flume from a scene to its end time: rows of probe values to `series.csv`, a `summary.json`, and a
//! progress bar. Outputs appear under their final names only when the run has finished; a failed run leaves
//! `series.csv.partial` and `failure.json` instead.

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

/// A probe as listed in the summary.
#[derive(Debug, Serialize)]
pub struct ProbeInfo {
    pub name: String,
    pub kind: &'static str,
    pub x: Option<f64>,
    pub y: Option<f64>,
}

/// `summary.json`.
#[derive(Debug, Serialize)]
pub struct Summary {
    pub scene: PathBuf,
    pub particles: usize,
    pub fluid_particles: usize,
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

fn io(path: &Path) -> impl Fn(std::io::Error) -> RunError + '_ {
    move |source| RunError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Write `bytes` to `path` through a temporary file and a rename, so a reader never sees half a file.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), RunError> {
    let tmp = path.with_extension("tmp");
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
    write!(csv, "t").map_err(io(&partial))?;
    for p in &scene.probes {
        write!(csv, ",{}", p.name).map_err(io(&partial))?;
    }
    writeln!(csv).map_err(io(&partial))?;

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
    let mut result = Ok(());
    for row in 0..=n_rows {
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
        particles: ps.len(),
        fluid_particles: ps.n_fluid(),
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
                    kind: p.kind_name(),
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
    Ok(summary)
}

/// A rayon pool of `threads` (all cores when `None`).
pub fn thread_pool(threads: Option<usize>) -> Result<rayon::ThreadPool, String> {
    let mut b = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        if n == 0 {
            return Err("--threads must be at least 1".into());
        }
        b = b.num_threads(n);
    }
    b.build().map_err(|e| e.to_string())
}
