//! What the command line accepts: clap's definitions of every subcommand and its options, and nothing else.
//! Their doc comments are the `--help` texts. Each subcommand's options are a struct of their own, handed whole
//! to the module of [`crate::cli`] that runs it; the zenoh options, shared by three subcommands, are [`NetArgs`].

use clap::{Parser, Subcommand};
use std::path::PathBuf;

#[derive(Parser)]
#[command(
    name = "sphflume",
    version,
    about = "2D weakly-compressible SPH numerical wave flume (after Zheng et al. 2012)"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand)]
pub enum Command {
    /// Run a scene to its end time. Writes DIR/series.csv (column t in s, then one column per probe, headed by
    /// its name) and DIR/summary.json. A failed run writes DIR/failure.json and DIR/series.csv.partial instead.
    Run(RunArgs),
    /// Serve a scene as a zenoh co-simulation node: subscribes sphflume/@v1/<id>/paddle/cmd, publishes gauges,
    /// wall/loads and status, answers ctl/step|pause|resume|reset|state. Ends on SIGINT or SIGTERM.
    Serve(ServeArgs),
    /// Republish an MCAP recording onto zenoh, or with --drive run a new simulation with its paddle commands and
    /// report the largest difference from its recorded outputs (JSON on stdout).
    Replay(ReplayArgs),
    /// Validate a scene and print what it resolves to (particle spacing, c0, time-step control, probes).
    Check(CheckArgs),
    /// Print the JSON Schema of scene files; with --all DIR, write every schema (scene and messages) into DIR.
    Schema(SchemaArgs),
    /// Speed against accuracy: run a validation case (dam-break, solitary, regular, beach) over resolutions and
    /// method variants; write DIR/sweep.csv, sweep.json and sweep.svg (error against wall time, Pareto front
    /// marked). The error is the case's validation metric against the reference data (data/reference/, built in).
    Sweep(SweepArgs),
    /// Serve runs to sweeps over zenoh: declares the liveliness token sphflume/@v1/worker/<id> and the
    /// queryable sphflume/@v1/worker/<id>/run, which takes a sphflume.work_request.v1 (a scene as text with its
    /// overrides and the files it names; optionally a sweep point: case, dx, variant) and answers a
    /// sphflume.work_reply.v1 (the run's summary and series, or the point). Runs one request at a time and
    /// refuses others as busy; malformed requests are refused with the reason and counted. Ends on SIGINT or
    /// SIGTERM. Example: `sphflume worker --id w1 --listen tcp/127.0.0.1:7460`, then
    /// `sphflume sweep dam-break --workers '*' --connect tcp/127.0.0.1:7460`.
    Worker(WorkerArgs),
    /// Where methods fail: vary one setting at a time (fixed time step with either integrator, sound speed,
    /// free-surface β, wall repulsion on the seed's dam break at dx = 0.01 m; the irregular paddle signal blended
    /// or not; still water run long with either kernel); classify each run as stable, degraded (front error over 10 %, paddle-force
    /// spike over 25 % of its range, drift over 0.1 dx in a second) or blew up (with the core's typed error);
    /// write OUT (SVG) and the same cells as JSON beside it. About 3 minutes on 2 idle cores.
    Stability(StabilityArgs),
    /// Measure throughput.
    #[command(subcommand)]
    Bench(BenchCommand),
    /// Draw charts (SVG).
    #[command(subcommand)]
    Chart(ChartCommand),
    /// Draw a run directory's probes against time, one chart per probe kind (the gauges' η, the loads, run-up,
    /// fronts), as DIR/plots/KIND.svg and .png, with the published curves the scene names in [[references]]
    /// (DIR/reference/, written by `run`) beside their probes. `run` does this at its end unless --no-plot.
    Plot(PlotArgs),
}

#[derive(clap::Args)]
pub struct PlotArgs {
    /// A run directory: summary.json and series.csv, as `sphflume run --out DIR` writes them.
    pub dir: PathBuf,
    /// Where the charts go (default: DIR/plots).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

// The option structs carry no doc comment of their own: the variant's above is the subcommand's help.

#[derive(clap::Args)]
pub struct RunArgs {
    /// Scene file (TOML, or JSON if it ends in .json). See schemas/scene.schema.json.
    pub scene: PathBuf,
    /// Output directory (created if missing).
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// Worker threads (default: all cores). Results are bit-identical at any count.
    #[arg(long)]
    pub threads: Option<usize>,
    /// Override a scene field, e.g. --set sph.dx_m=0.0025 --set sph.boundary.method=dynamic_boundary.
    /// Values are TOML; array elements by index (fluid.0.width_m=0.2). Repeatable.
    #[arg(long = "set", value_name = "KEY.PATH=VALUE")]
    pub set: Vec<String>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Do not draw DIR/plots/ at the end (`sphflume plot DIR` draws them later).
    #[arg(long)]
    pub no_plot: bool,
    /// Also record outputs and status (and particles with --record-particles) to this MCAP file.
    #[arg(long, value_name = "FILE.mcap")]
    pub record: Option<PathBuf>,
    /// With --record: the particles as foxglove.PointCloud every this many seconds of simulated time.
    #[arg(long, value_name = "SECONDS")]
    pub record_particles: Option<f64>,
    /// Pick the particle spacing for a target relative error instead of the scene's dx: the coarsest
    /// resolution of --sweep whose error met it, carried over as particles per wave height H (wave scenes)
    /// or per water-column height (dam breaks). E.g. --target-error 0.05 --sweep docs/sweep_dam_break/sweep.json.
    #[arg(long, value_name = "ERROR", requires = "sweep")]
    pub target_error: Option<f64>,
    /// The `sweep.json` written by `sphflume sweep` for a case of the scene's kind.
    #[arg(long, value_name = "SWEEP.json", requires = "target_error")]
    pub sweep: Option<PathBuf>,
    /// With --target-error: the method variant of the sweep whose points count (the scene's own methods
    /// are the sweep's `defaults`).
    #[arg(long, value_name = "NAME", default_value = "defaults")]
    pub sweep_variant: String,
    /// Write the run's state to FILE (atomically: FILE.tmp, then a rename) at output rows, as
    /// --checkpoint-every and --stop-at say; `--resume FILE` continues it bit-identically.
    #[arg(long, value_name = "FILE")]
    pub checkpoint: Option<PathBuf>,
    /// With --checkpoint: a checkpoint at the first output row at least SECONDS of simulated time after the
    /// last one.
    #[arg(long, value_name = "SECONDS", requires = "checkpoint")]
    pub checkpoint_every: Option<f64>,
    /// With --checkpoint: stop after the first output row at or after SECONDS of simulated time, writing
    /// the checkpoint (exit code 0; series.csv.partial holds the rows so far, no series.csv or summary.json).
    #[arg(long, value_name = "SECONDS", requires = "checkpoint")]
    pub stop_at: Option<f64>,
    /// Continue a run from a checkpoint written by --checkpoint: the same SCENE and --set overrides, the same
    /// sphflume version. The finished series.csv is bit-identical to a run never stopped. A checkpoint of
    /// another scene or version, or a damaged one, is refused with the reason (exit code 2).
    #[arg(long, value_name = "FILE", conflicts_with = "record")]
    pub resume: Option<PathBuf>,
    /// Particles for ParaView every SECONDS of simulated time (taken at the first output row at or after each
    /// multiple): DIR/particles/NNNNNN.vtu and the time series DIR/particles.pvd (open it in ParaView; z is the
    /// flume's vertical), the fixed walls and beach once in DIR/particles/boundary.vtu. See docs/paraview.md.
    #[arg(long, value_name = "SECONDS")]
    pub snapshots: Option<f64>,
}

// Read only by the bus build; the build without zenoh refuses `serve` before looking.
#[derive(clap::Args)]
#[cfg_attr(not(feature = "bus"), allow(dead_code))]
pub struct ServeArgs {
    pub scene: PathBuf,
    /// Node id: keys are sphflume/@v1/<id>/...
    #[arg(long, default_value = "flume")]
    pub id: String,
    /// lockstep (advance on ctl/step), realtime (paced to the wall clock) or free (as fast as it can).
    #[arg(long, default_value = "lockstep", value_parser = ["lockstep", "realtime", "free"])]
    pub mode: String,
    /// Record every command, output and status to this MCAP file.
    #[arg(long, value_name = "FILE.mcap")]
    pub record: Option<PathBuf>,
    /// With --record: the particles as foxglove.PointCloud every this many seconds of simulated time.
    #[arg(long, value_name = "SECONDS")]
    pub record_particles: Option<f64>,
    #[command(flatten)]
    pub net: NetArgs,
    /// Publication interval (s); default the scene's run.output_interval_s.
    #[arg(long, value_name = "SECONDS")]
    pub interval: Option<f64>,
    /// Free and real-time modes: wait for ctl/resume before advancing.
    #[arg(long)]
    pub start_paused: bool,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Particles for ParaView every SECONDS of simulated time (after the first advance at or after each
    /// multiple; a ctl/reset continues the series): DIR/particles/NNNNNN.vtu and DIR/particles.pvd, with DIR
    /// from --out. See docs/paraview.md.
    #[arg(long, value_name = "SECONDS")]
    pub snapshots: Option<f64>,
    /// Output directory of --snapshots (created if missing).
    #[arg(
        long,
        value_name = "DIR",
        default_value = "out",
        requires = "snapshots"
    )]
    pub out: PathBuf,
    #[arg(long = "set", value_name = "KEY.PATH=VALUE")]
    pub set: Vec<String>,
}

// Without the bus, only --drive reads its fields; republishing is refused before looking.
#[derive(clap::Args)]
#[cfg_attr(not(feature = "bus"), allow(dead_code))]
pub struct ReplayArgs {
    pub file: PathBuf,
    /// Run a new simulation with the recorded commands and compare (needs no zenoh). Exit code 4 if the
    /// outputs are not bit-identical.
    #[arg(long)]
    pub drive: bool,
    /// Pace: recorded simulated time per wall second (1: recorded pace; 0: as fast as possible).
    #[arg(long, default_value_t = 1.0)]
    pub speed: f64,
    /// Publish under this node id (default: the recorded one).
    #[arg(long)]
    pub id: Option<String>,
    #[command(flatten)]
    pub net: NetArgs,
    /// Wait this long (s) for a subscriber of gauges before publishing.
    #[arg(long, default_value_t = 5.0)]
    pub wait: f64,
    /// Worker threads for --drive (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
}

#[derive(clap::Args)]
pub struct CheckArgs {
    pub scene: PathBuf,
    #[arg(long = "set", value_name = "KEY.PATH=VALUE")]
    pub set: Vec<String>,
}

#[derive(clap::Args)]
pub struct SchemaArgs {
    #[arg(long, value_name = "DIR")]
    pub all: Option<PathBuf>,
}

#[derive(clap::Args)]
pub struct SweepArgs {
    /// dam-break, solitary, regular or beach.
    pub case: String,
    /// Particle spacings (m), comma-separated (default: four per case, the particle count spanning 8× or more).
    #[arg(long, value_delimiter = ',')]
    pub dx: Option<Vec<f64>>,
    /// Method variants, comma-separated (default all: defaults (the case's scene), cubic_spline, wendland_c2,
    /// dynamic_boundary,
    /// free_surface_off, no_density_diffusion, antuono_density_diffusion, leapfrog, particle_shifting,
    /// fixed_dt,
    /// verlet_skin_0.05,
    /// no_artificial_viscosity).
    #[arg(long, value_delimiter = ',')]
    pub variants: Option<Vec<String>>,
    #[arg(long, default_value = "out/sweep")]
    pub out: PathBuf,
    /// No progress line (each point is still printed as it finishes).
    #[arg(long)]
    pub quiet: bool,
    /// Worker threads per run (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// A directory laid out as examples/scenes/ to read the case's scene from (default: the shipped scenes,
    /// built into sphflume, so the sweep runs from any directory).
    #[arg(long, value_name = "DIR")]
    pub scenes: Option<PathBuf>,
    /// A directory to read the reference data from, laid out as the repository's data/reference/ (default: the
    /// copy built into sphflume).
    #[arg(long)]
    pub reference: Option<PathBuf>,
    /// Spread the points over the `sphflume worker`s found on zenoh whose ids match PATTERN (`*`: every
    /// worker; `gpu-*`; or a key expression such as sphflume/@v1/worker/*). Each worker gets the next point
    /// when it answers; a point whose worker fails, refuses or times out runs here, and every point runs here
    /// when no worker is found. Results are bit-identical to a local sweep (only wall_s differs); the
    /// `worker` column says where each point ran. Needs --connect to reach the workers.
    #[arg(long, value_name = "PATTERN")]
    pub workers: Option<String>,
    /// With --workers: endpoint of a worker (or of a zenoh peer that knows them) to connect to, e.g.
    /// tcp/127.0.0.1:7460. Repeatable.
    #[arg(long, value_name = "ENDPOINT")]
    pub connect: Vec<String>,
    /// With --workers: how long to look for workers (s).
    #[arg(long, value_name = "SECONDS", default_value_t = 2.0)]
    pub discover: f64,
    /// With --workers: longest wait for one point (s) before it runs here instead.
    #[arg(long, value_name = "SECONDS", default_value_t = 3600.0)]
    pub worker_timeout: f64,
}

// Read only by the bus build; the build without zenoh refuses `worker` before looking.
#[derive(clap::Args)]
#[cfg_attr(not(feature = "bus"), allow(dead_code))]
pub struct WorkerArgs {
    /// Worker id (letters, digits, '_', '-'): keys are sphflume/@v1/worker/<id>/...
    #[arg(long, default_value = "worker")]
    pub id: String,
    /// Threads per run (default: all cores). Results are bit-identical at any count.
    #[arg(long)]
    pub threads: Option<usize>,
    #[command(flatten)]
    pub net: NetArgs,
    /// A directory with the validation cases' reference data on this machine, laid out as data/reference/ (a
    /// sweep point's error is measured against them; scenes arrive with the request). Default: the copy built
    /// into sphflume.
    #[arg(long)]
    pub reference: Option<PathBuf>,
}

#[derive(clap::Args)]
pub struct StabilityArgs {
    /// The chart (SVG); its cells go beside it as JSON.
    #[arg(long, default_value = "docs/stability_map.svg")]
    pub out: PathBuf,
    /// No progress line (each cell is still printed as it finishes).
    #[arg(long)]
    pub quiet: bool,
    /// Worker threads per run (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// A directory laid out as examples/scenes/ to read the scenes from (default: the shipped scenes, built
    /// into sphflume).
    #[arg(long, value_name = "DIR")]
    pub scenes: Option<PathBuf>,
    /// A directory laid out as data/reference/ (default: the copy built into sphflume).
    #[arg(long, value_name = "DIR")]
    pub reference: Option<PathBuf>,
}

#[derive(Subcommand)]
pub enum BenchCommand {
    /// Particle-steps per second of a scene rescaled to several particle counts, with time per stage.
    Sph(BenchSphArgs),
    /// Median time of one neighbour search (after a warm-up) by one method on a synthetic layout.
    Nnps(BenchNnpsArgs),
}

#[derive(clap::Args)]
pub struct BenchSphArgs {
    /// Scene to rescale (default: the seed's dam break, examples/scenes/dam_break_zheng2012.toml, built in).
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// Particle counts (fluid plus boundary), comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "2000,20000,200000")]
    pub particles: Vec<usize>,
    /// Thread counts, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "1,2")]
    pub threads: Vec<usize>,
    /// Timed steps per measurement.
    #[arg(long, default_value_t = 100)]
    pub steps: usize,
    /// Untimed steps first.
    #[arg(long, default_value_t = 20)]
    pub warmup: usize,
    /// One JSON object per line instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Override a scene field before rescaling, e.g. --set 'sph.integrator="leapfrog"'. Repeatable.
    #[arg(long = "set", value_name = "KEY.PATH=VALUE")]
    pub set: Vec<String>,
}

#[derive(clap::Args)]
pub struct BenchNnpsArgs {
    /// Number of points.
    #[arg(long)]
    pub n: usize,
    /// Search method (cell-list, link-list, tree, iops-direct, iops, direct, brute-force).
    #[arg(long)]
    pub method: String,
    /// Point layout: uniform or dambreak.
    #[arg(long, default_value = "uniform")]
    pub layout: String,
    /// Print one JSON object instead of a line.
    #[arg(long)]
    pub json: bool,
    /// Timed searches (the median is reported).
    #[arg(long, default_value_t = 5)]
    pub repeats: usize,
}

#[derive(Subcommand)]
pub enum ChartCommand {
    /// Time of one neighbour search against N, log-log, every method (after the seed's Figure 2).
    Nnps(ChartNnpsArgs),
    /// Draw DIR/sweep.svg again from DIR/sweep.json (e.g. after the chart's drawing changed), without running.
    Sweep(ChartSweepArgs),
}

#[derive(clap::Args)]
pub struct ChartSweepArgs {
    /// A sweep's output directory (sweep.json in it).
    pub dir: PathBuf,
    /// The threads the sweep ran on, for the title.
    #[arg(long, default_value_t = 1)]
    pub threads: usize,
}

#[derive(clap::Args)]
pub struct ChartNnpsArgs {
    #[arg(long, default_value = "docs/nnps_search_time.svg")]
    pub out: PathBuf,
}

/// The zenoh options of `serve`, `replay` and `worker` (one definition, so that they read and default alike).
#[derive(clap::Args, Clone, Debug)]
#[cfg_attr(not(feature = "bus"), allow(dead_code))]
pub struct NetArgs {
    /// Endpoint to listen on (repeatable). Default: serve tcp/127.0.0.1:7447, worker tcp/127.0.0.1:7460,
    /// replay none (and none when --zenoh-config is given). Off loopback needs --allow-remote.
    #[arg(long, value_name = "ENDPOINT")]
    pub listen: Vec<String>,
    /// Endpoint to connect to (repeatable), e.g. tcp/127.0.0.1:7448.
    #[arg(long, value_name = "ENDPOINT")]
    pub connect: Vec<String>,
    /// Allow --listen on a non-loopback address (also one named in --zenoh-config).
    #[arg(long)]
    pub allow_remote: bool,
    /// A zenoh configuration file (JSON5) for a networked deployment: TLS, access control (README).
    /// --listen / --connect replace its endpoints when given; its listen endpoints off loopback need
    /// --allow-remote too.
    #[arg(long, value_name = "FILE.json5")]
    pub zenoh_config: Option<PathBuf>,
    /// Join zenoh's UDP multicast scouting (off by default).
    #[arg(long)]
    pub multicast: bool,
}

#[cfg(feature = "bus")]
impl NetArgs {
    /// The session's options; `default_listen` applies when neither --listen nor --zenoh-config is given.
    pub fn options(&self, default_listen: Option<&str>) -> sphflume::bus::NetOptions {
        let listen = match default_listen {
            Some(d) if self.listen.is_empty() && self.zenoh_config.is_none() => {
                vec![d.to_string()]
            }
            _ => self.listen.clone(),
        };
        sphflume::bus::NetOptions {
            listen,
            connect: self.connect.clone(),
            multicast: self.multicast,
            allow_remote: self.allow_remote,
            config_file: self.zenoh_config.clone(),
        }
    }
}
