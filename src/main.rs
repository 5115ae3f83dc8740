//! The `sphflume` command line.

use clap::{Parser, Subcommand};

/// `println!` that ignores a closed stdout (e.g. `sphflume check … | head -1`) instead of panicking.
macro_rules! outln {
    ($($t:tt)*) => {{
        use std::io::Write;
        let _ = writeln!(std::io::stdout(), $($t)*);
    }};
}
use sphflume::scene::Scene;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(
    name = "sphflume",
    version,
    about = "2D weakly-compressible SPH numerical wave flume (after Zheng et al. 2012)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scene to its end time. Writes DIR/series.csv (column t in s, then one column per probe, headed by
    /// its name) and DIR/summary.json. A failed run writes DIR/failure.json and DIR/series.csv.partial instead.
    Run {
        /// Scene file (TOML, or JSON if it ends in .json). See schemas/scene.schema.json.
        scene: PathBuf,
        /// Output directory (created if missing).
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Worker threads (default: all cores). Results are bit-identical at any count.
        #[arg(long)]
        threads: Option<usize>,
        /// Override a scene field, e.g. --set sph.dx_m=0.0025 --set sph.boundary.method=dynamic_boundary.
        /// Values are TOML; array elements by index (fluid.0.width_m=0.2). Repeatable.
        #[arg(long = "set", value_name = "KEY.PATH=VALUE")]
        set: Vec<String>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
        /// Also record outputs and status (and particles with --record-particles) to this MCAP file.
        #[arg(long, value_name = "FILE.mcap")]
        record: Option<PathBuf>,
        /// With --record: the particles as foxglove.PointCloud every this many seconds of simulated time.
        #[arg(long, value_name = "SECONDS")]
        record_particles: Option<f64>,
        /// Pick the particle spacing for a target relative error instead of the scene's dx: the coarsest
        /// resolution of --sweep whose error met it, carried over as particles per wave height H (wave scenes)
        /// or per water-column height (dam breaks). E.g. --target-error 0.05 --sweep docs/sweep_dam_break/sweep.json.
        #[arg(long, value_name = "ERROR", requires = "sweep")]
        target_error: Option<f64>,
        /// The `sweep.json` written by `sphflume sweep` for a case of the scene's kind.
        #[arg(long, value_name = "SWEEP.json", requires = "target_error")]
        sweep: Option<PathBuf>,
        /// With --target-error: the method variant of the sweep whose points count (the scene's own methods
        /// are the sweep's `defaults`).
        #[arg(long, value_name = "NAME", default_value = "defaults")]
        sweep_variant: String,
        /// Write the run's state to FILE (atomically: FILE.tmp, then a rename) at output rows, as
        /// --checkpoint-every and --stop-at say; `--resume FILE` continues it bit-identically.
        #[arg(long, value_name = "FILE")]
        checkpoint: Option<PathBuf>,
        /// With --checkpoint: a checkpoint at the first output row at least SECONDS of simulated time after the
        /// last one.
        #[arg(long, value_name = "SECONDS", requires = "checkpoint")]
        checkpoint_every: Option<f64>,
        /// With --checkpoint: stop after the first output row at or after SECONDS of simulated time, writing
        /// the checkpoint (exit code 0; series.csv.partial holds the rows so far, no series.csv or summary.json).
        #[arg(long, value_name = "SECONDS", requires = "checkpoint")]
        stop_at: Option<f64>,
        /// Continue a run from a checkpoint written by --checkpoint: the same SCENE and --set overrides, the same
        /// sphflume version. The finished series.csv is bit-identical to a run never stopped. A checkpoint of
        /// another scene or version, or a damaged one, is refused with the reason (exit code 2).
        #[arg(long, value_name = "FILE", conflicts_with = "record")]
        resume: Option<PathBuf>,
    },
    /// Serve a scene as a zenoh co-simulation node: subscribes sphflume/@v1/<id>/paddle/cmd, publishes gauges,
    /// wall/loads and status, answers ctl/step|pause|resume|reset|state. Ends on SIGINT or SIGTERM.
    Serve {
        scene: PathBuf,
        /// Node id: keys are sphflume/@v1/<id>/...
        #[arg(long, default_value = "flume")]
        id: String,
        /// lockstep (advance on ctl/step), realtime (paced to the wall clock) or free (as fast as it can).
        #[arg(long, default_value = "lockstep", value_parser = ["lockstep", "realtime", "free"])]
        mode: String,
        /// Record every command, output and status to this MCAP file.
        #[arg(long, value_name = "FILE.mcap")]
        record: Option<PathBuf>,
        /// With --record: the particles as foxglove.PointCloud every this many seconds of simulated time.
        #[arg(long, value_name = "SECONDS")]
        record_particles: Option<f64>,
        #[command(flatten)]
        net: NetArgs,
        /// Publication interval (s); default the scene's run.output_interval_s.
        #[arg(long, value_name = "SECONDS")]
        interval: Option<f64>,
        /// Free and real-time modes: wait for ctl/resume before advancing.
        #[arg(long)]
        start_paused: bool,
        /// Worker threads (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        #[arg(long = "set", value_name = "KEY.PATH=VALUE")]
        set: Vec<String>,
    },
    /// Republish an MCAP recording onto zenoh, or with --drive run a new simulation with its paddle commands and
    /// report the largest difference from its recorded outputs (JSON on stdout).
    Replay {
        file: PathBuf,
        /// Run a new simulation with the recorded commands and compare (needs no zenoh). Exit code 4 if the
        /// outputs are not bit-identical.
        #[arg(long)]
        drive: bool,
        /// Pace: recorded simulated time per wall second (1: recorded pace; 0: as fast as possible).
        #[arg(long, default_value_t = 1.0)]
        speed: f64,
        /// Publish under this node id (default: the recorded one).
        #[arg(long)]
        id: Option<String>,
        #[command(flatten)]
        net: NetArgs,
        /// Wait this long (s) for a subscriber of gauges before publishing.
        #[arg(long, default_value_t = 5.0)]
        wait: f64,
        /// Worker threads for --drive (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
    },
    /// Validate a scene and print what it resolves to (particle spacing, c0, time-step control, probes).
    Check {
        scene: PathBuf,
        #[arg(long = "set", value_name = "KEY.PATH=VALUE")]
        set: Vec<String>,
    },
    /// Print the JSON Schema of scene files; with --all DIR, write every schema (scene and messages) into DIR.
    Schema {
        #[arg(long, value_name = "DIR")]
        all: Option<PathBuf>,
    },
    /// Speed against accuracy: run a validation case (dam-break, solitary, regular, beach) over resolutions and
    /// method variants; write DIR/sweep.csv, sweep.json and sweep.svg (error against wall time, Pareto front
    /// marked). The error is the case's validation metric against ../shared/reference.
    Sweep {
        /// dam-break, solitary, regular or beach.
        case: String,
        /// Particle spacings (m), comma-separated (default: four per case, the particle count spanning 8× or more).
        #[arg(long, value_delimiter = ',')]
        dx: Option<Vec<f64>>,
        /// Method variants, comma-separated (default all: defaults (the case's scene), cubic_spline, wendland_c2,
        /// dynamic_boundary,
        /// free_surface_off, no_density_diffusion, antuono_density_diffusion, leapfrog, particle_shifting,
        /// fixed_dt,
        /// verlet_skin_0.05,
        /// no_artificial_viscosity).
        #[arg(long, value_delimiter = ',')]
        variants: Option<Vec<String>>,
        #[arg(long, default_value = "out/sweep")]
        out: PathBuf,
        /// Worker threads per run (default: all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// Where the shipped scenes are.
        #[arg(long, default_value = "examples/scenes")]
        scenes: PathBuf,
        /// The reference data.
        #[arg(long, default_value = "../shared/reference")]
        reference: PathBuf,
        /// Spread the points over the `sphflume worker`s found on zenoh whose ids match PATTERN (`*`: every
        /// worker; `gpu-*`; or a key expression such as sphflume/@v1/worker/*). Each worker gets the next point
        /// when it answers; a point whose worker fails, refuses or times out runs here, and every point runs here
        /// when no worker is found. Results are bit-identical to a local sweep (only wall_s differs); the
        /// `worker` column says where each point ran. Needs --connect to reach the workers.
        #[arg(long, value_name = "PATTERN")]
        workers: Option<String>,
        /// With --workers: endpoint of a worker (or of a zenoh peer that knows them) to connect to, e.g.
        /// tcp/127.0.0.1:7460. Repeatable.
        #[arg(long, value_name = "ENDPOINT")]
        connect: Vec<String>,
        /// With --workers: how long to look for workers (s).
        #[arg(long, value_name = "SECONDS", default_value_t = 2.0)]
        discover: f64,
        /// With --workers: longest wait for one point (s) before it runs here instead.
        #[arg(long, value_name = "SECONDS", default_value_t = 3600.0)]
        worker_timeout: f64,
    },
    /// Serve runs to sweeps over zenoh: declares the liveliness token sphflume/@v1/worker/<id> and the
    /// queryable sphflume/@v1/worker/<id>/run, which takes a sphflume.work_request.v1 (a scene as text with its
    /// overrides and the files it names; optionally a sweep point: case, dx, variant) and answers a
    /// sphflume.work_reply.v1 (the run's summary and series, or the point). Runs one request at a time and
    /// refuses others as busy; malformed requests are refused with the reason and counted. Ends on SIGINT or
    /// SIGTERM. Example: `sphflume worker --id w1 --listen tcp/127.0.0.1:7460`, then
    /// `sphflume sweep dam-break --workers '*' --connect tcp/127.0.0.1:7460`.
    Worker {
        /// Worker id (letters, digits, '_', '-'): keys are sphflume/@v1/worker/<id>/...
        #[arg(long, default_value = "worker")]
        id: String,
        /// Threads per run (default: all cores). Results are bit-identical at any count.
        #[arg(long)]
        threads: Option<usize>,
        #[command(flatten)]
        net: NetArgs,
        /// The validation cases' reference data on this machine (a sweep point's error is measured against
        /// them; scenes arrive with the request).
        #[arg(long, default_value = "../shared/reference")]
        reference: PathBuf,
    },
    /// Where methods fail: vary one setting at a time (fixed time step with either integrator, sound speed,
    /// free-surface β, wall repulsion on the seed's dam break at dx = 0.01 m; the irregular paddle signal blended
    /// or not; still water run long with either kernel); classify each run as stable, degraded (front error over 10 %, paddle-force
    /// spike over 25 % of its range, drift over 0.1 dx in a second) or blew up (with the core's typed error);
    /// write OUT (SVG) and the same cells as JSON beside it. About 3 minutes on 2 idle cores.
    Stability {
        #[arg(long, default_value = "docs/stability_map.svg")]
        out: PathBuf,
        #[arg(long)]
        threads: Option<usize>,
        #[arg(long, default_value = "examples/scenes")]
        scenes: PathBuf,
        #[arg(long, default_value = "../shared/reference")]
        reference: PathBuf,
    },
    /// Measure throughput.
    #[command(subcommand)]
    Bench(BenchCommand),
    /// Draw charts (SVG).
    #[command(subcommand)]
    Chart(ChartCommand),
}

#[derive(Subcommand)]
enum BenchCommand {
    /// Particle-steps per second of a scene rescaled to several particle counts, with time per stage.
    Sph {
        /// Scene to rescale (default: the seed's dam break).
        #[arg(long, default_value = "examples/scenes/dam_break_zheng2012.toml")]
        scene: PathBuf,
        /// Particle counts (fluid plus boundary), comma-separated.
        #[arg(long, value_delimiter = ',', default_value = "2000,20000,200000")]
        particles: Vec<usize>,
        /// Thread counts, comma-separated.
        #[arg(long, value_delimiter = ',', default_value = "1,2")]
        threads: Vec<usize>,
        /// Timed steps per measurement.
        #[arg(long, default_value_t = 100)]
        steps: usize,
        /// Untimed steps first.
        #[arg(long, default_value_t = 20)]
        warmup: usize,
        /// One JSON object per line instead of a table.
        #[arg(long)]
        json: bool,
        /// Override a scene field before rescaling, e.g. --set 'sph.integrator="leapfrog"'. Repeatable.
        #[arg(long = "set", value_name = "KEY.PATH=VALUE")]
        set: Vec<String>,
    },
    /// Median time of one neighbour search (after a warm-up) by one method on a synthetic layout.
    Nnps {
        /// Number of points.
        #[arg(long)]
        n: usize,
        /// Search method (cell-list, link-list, tree, iops-direct, iops, direct, brute-force).
        #[arg(long)]
        method: String,
        /// Point layout: uniform or dambreak.
        #[arg(long, default_value = "uniform")]
        layout: String,
        /// Print one JSON object instead of a line.
        #[arg(long)]
        json: bool,
        /// Timed searches (the median is reported).
        #[arg(long, default_value_t = 5)]
        repeats: usize,
    },
}

#[derive(Subcommand)]
enum ChartCommand {
    /// Time of one neighbour search against N, log-log, every method (after the seed's Figure 2).
    Nnps {
        #[arg(long, default_value = "docs/nnps_search_time.svg")]
        out: PathBuf,
    },
}

/// The zenoh options of `serve`, `replay` and `worker` (one definition, so that they read and default alike).
#[derive(clap::Args, Clone, Debug)]
#[cfg_attr(not(feature = "bus"), allow(dead_code))]
struct NetArgs {
    /// Endpoint to listen on (repeatable). Default: serve tcp/127.0.0.1:7447, worker tcp/127.0.0.1:7460,
    /// replay none (and none when --zenoh-config is given). Off loopback needs --allow-remote.
    #[arg(long, value_name = "ENDPOINT")]
    listen: Vec<String>,
    /// Endpoint to connect to (repeatable), e.g. tcp/127.0.0.1:7448.
    #[arg(long, value_name = "ENDPOINT")]
    connect: Vec<String>,
    /// Allow --listen on a non-loopback address (also one named in --zenoh-config).
    #[arg(long)]
    allow_remote: bool,
    /// A zenoh configuration file (JSON5) for a networked deployment: TLS, access control (README).
    /// --listen / --connect replace its endpoints when given; its listen endpoints off loopback need
    /// --allow-remote too.
    #[arg(long, value_name = "FILE.json5")]
    zenoh_config: Option<PathBuf>,
    /// Join zenoh's UDP multicast scouting (off by default).
    #[arg(long)]
    multicast: bool,
}

/// `serve` and `replay` onto the bus: only with the `bus` feature.
mod serve {
    use super::*;

    // Read only by the bus build; the build without zenoh refuses `serve` before looking.
    #[cfg_attr(not(feature = "bus"), allow(dead_code))]
    pub struct ServeArgs {
        pub scene: PathBuf,
        pub id: String,
        pub mode: String,
        pub record: Option<PathBuf>,
        pub record_particles: Option<f64>,
        pub net: NetArgs,
        pub interval: Option<f64>,
        pub start_paused: bool,
        pub threads: Option<usize>,
        pub set: Vec<String>,
    }

    #[cfg(feature = "bus")]
    pub fn serve(a: ServeArgs) -> ExitCode {
        use sphflume::bus::{Node, NodeOptions, DEFAULT_LISTEN};
        use sphflume::wire::Mode;
        let (scene, info) = match sphflume::record::load_scene(&a.scene, &a.set, a.interval) {
            Ok(s) => s,
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::from(2);
            }
        };
        if let Err(e) = rayon_threads(a.threads) {
            eprintln!("error: {e}");
            return ExitCode::from(2);
        }
        let mode = match a.mode.as_str() {
            "realtime" => Mode::Realtime,
            "free" => Mode::Free,
            _ => Mode::Lockstep,
        };
        let net = a.net.options(Some(DEFAULT_LISTEN));
        let listen = net.listen.clone();
        let opts = NodeOptions {
            id: a.id.clone(),
            mode,
            net,
            record: a.record.clone(),
            record_particles_s: a.record_particles,
            start_paused: a.start_paused,
            status_every: std::time::Duration::from_secs(1),
        };
        let node = match Node::start(scene, info, opts) {
            Ok(n) => n,
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::from(2);
            }
        };
        outln!(
            "sphflume serve: node {} ({}) on {}, keys sphflume/@v1/{}/...{}",
            a.id,
            mode.name(),
            match (listen.is_empty(), &a.net.zenoh_config) {
                (true, Some(f)) => format!("the endpoints of {}", f.display()),
                _ => listen.join(", "),
            },
            a.id,
            a.record
                .as_ref()
                .map(|p| format!(", recording {}", p.display()))
                .unwrap_or_default()
        );
        if let Err(e) = sphflume::bus::wait_for_signal() {
            eprintln!("error: {e}");
        }
        match node.stop() {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::from(3)
            }
        }
    }

    #[cfg(feature = "bus")]
    impl NetArgs {
        /// The session's options; `default_listen` applies when neither --listen nor --zenoh-config is given.
        fn options(&self, default_listen: Option<&str>) -> sphflume::bus::NetOptions {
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

    #[cfg(feature = "bus")]
    pub fn republish(
        file: PathBuf,
        speed: f64,
        id: Option<String>,
        net: NetArgs,
        wait: f64,
    ) -> ExitCode {
        let net = net.options(None);
        let wait = std::time::Duration::from_secs_f64(if wait.is_finite() {
            wait.clamp(0.0, 3600.0)
        } else {
            0.0
        });
        match sphflume::bus::replay::republish(&file, id.as_deref(), speed, &net, wait) {
            Ok(s) => {
                outln!(
                    "{}",
                    serde_json::to_string_pretty(&s).expect("a summary serialises")
                );
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::from(2)
            }
        }
    }

    #[cfg(feature = "bus")]
    fn rayon_threads(n: Option<usize>) -> Result<(), String> {
        let mut b = rayon::ThreadPoolBuilder::new();
        if let Some(n) = n {
            if n == 0 {
                return Err("--threads must be at least 1".into());
            }
            b = b.num_threads(n);
        }
        b.build_global().map_err(|e| e.to_string())
    }

    /// `sphflume worker`.
    #[cfg_attr(not(feature = "bus"), allow(dead_code))]
    pub struct WorkerArgs {
        pub id: String,
        pub threads: Option<usize>,
        pub net: NetArgs,
        pub reference: PathBuf,
    }

    /// The default endpoint of `sphflume worker`.
    #[cfg(feature = "bus")]
    const WORKER_LISTEN: &str = "tcp/127.0.0.1:7460";

    #[cfg(feature = "bus")]
    pub fn worker(a: WorkerArgs) -> ExitCode {
        use sphflume::bus::{Worker, WorkerOptions};
        let net = a.net.options(Some(WORKER_LISTEN));
        let listen = net.listen.clone();
        let (id, id_log) = (a.id.clone(), a.id.clone());
        let w = Worker::start(
            WorkerOptions {
                id: a.id,
                net,
                reference_dir: a.reference,
                threads: a.threads,
            },
            move |line| outln!("worker {id_log}: {line}"),
        );
        let w = match w {
            Ok(w) => w,
            Err(e) => {
                eprintln!("error: {e}");
                return ExitCode::from(2);
            }
        };
        outln!(
            "sphflume worker: ready on {}, keys sphflume/@v1/worker/{}/run",
            listen.join(", "),
            id
        );
        if let Err(e) = sphflume::bus::wait_for_signal() {
            eprintln!("error: {e}");
        }
        match w.stop() {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::from(3)
            }
        }
    }

    /// The runner of `sweep --workers`.
    #[cfg(feature = "bus")]
    pub fn spread(
        pattern: String,
        connect: Vec<String>,
        discover: f64,
        timeout: f64,
    ) -> Result<Box<dyn sphflume::studies::sweep::Runner + Send>, String> {
        let secs = |what: &str, s: f64| {
            if s.is_finite() && s > 0.0 && s <= 86400.0 * 7.0 {
                Ok(std::time::Duration::from_secs_f64(s))
            } else {
                Err(format!("--{what}: {s} s is not a positive time"))
            }
        };
        Ok(Box::new(sphflume::bus::Spread {
            pattern,
            net: sphflume::bus::NetOptions {
                connect,
                ..Default::default()
            },
            discover: secs("discover", discover)?,
            timeout: secs("worker-timeout", timeout)?,
            note: Box::new(|l| outln!("{l}")),
        }))
    }

    #[cfg(not(feature = "bus"))]
    pub fn worker(_: WorkerArgs) -> ExitCode {
        eprintln!("error: worker: this sphflume was built without the `bus` feature (zenoh)");
        ExitCode::from(2)
    }

    #[cfg(not(feature = "bus"))]
    pub fn spread(
        _: String,
        _: Vec<String>,
        _: f64,
        _: f64,
    ) -> Result<Box<dyn sphflume::studies::sweep::Runner + Send>, String> {
        Err("--workers: this sphflume was built without the `bus` feature (zenoh)".into())
    }

    #[cfg(not(feature = "bus"))]
    pub fn serve(_: ServeArgs) -> ExitCode {
        eprintln!("error: serve: this sphflume was built without the `bus` feature (zenoh)");
        ExitCode::from(2)
    }

    #[cfg(not(feature = "bus"))]
    pub fn republish(_: PathBuf, _: f64, _: Option<String>, _: NetArgs, _: f64) -> ExitCode {
        eprintln!("error: replay onto the bus: this sphflume was built without the `bus` feature (zenoh); --drive works without it");
        ExitCode::from(2)
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Run {
            scene,
            out,
            threads,
            set,
            quiet,
            record,
            record_particles,
            target_error,
            sweep,
            sweep_variant,
            checkpoint,
            checkpoint_every,
            stop_at,
            resume,
        } => {
            let mut set = set;
            let loaded = sphflume::record::load_scene(&scene, &set, None);
            let (scene, info) = match (loaded, target_error.zip(sweep)) {
                (Err(e), _) => {
                    eprintln!("error: {e}");
                    return ExitCode::from(2);
                }
                (Ok(s), None) => s,
                (Ok((s, _)), Some((target, sweep))) => {
                    let c = match sphflume::studies::accuracy::choose(
                        &sweep,
                        &sweep_variant,
                        target,
                        &s,
                    ) {
                        Ok(c) => c,
                        Err(e) => {
                            eprintln!("error: {e}");
                            return ExitCode::from(2);
                        }
                    };
                    outln!(
                        "--target-error {target}: {} gave error {:.4} at {:.3} particles per {} (dx = {} m); this scene: dx = {:.6} m",
                        c.case, c.error, c.per_scale, c.scale, c.sweep_dx_m, c.dx_m
                    );
                    set.push(format!("sph.dx_m={:e}", c.dx_m));
                    match sphflume::record::load_scene(&scene, &set, None) {
                        Ok(s) => s,
                        Err(e) => {
                            eprintln!("error: {e}");
                            return ExitCode::from(2);
                        }
                    }
                }
            };
            let resume = match resume {
                None => None,
                Some(p) => match sphflume::run::Checkpoint::load(&p, &scene) {
                    Ok(c) => Some((p, c)),
                    Err(e) => {
                        eprintln!("error: --resume {e}");
                        return ExitCode::from(2);
                    }
                },
            };
            for (name, v) in [
                ("--checkpoint-every", checkpoint_every),
                ("--stop-at", stop_at),
            ] {
                if let Some(v) = v.filter(|v| !(v.is_finite() && *v >= 0.0)) {
                    eprintln!("error: {name}: {v} s is not a time ≥ 0");
                    return ExitCode::from(2);
                }
            }
            let control = sphflume::run::RunControl {
                checkpoint,
                checkpoint_every_s: checkpoint_every,
                stop_at_s: stop_at,
                resume,
            };
            let mut recorder = match record.as_deref().map(|p| {
                sphflume::record::Recorder::create(p, &info, "run", "batch", record_particles)
            }) {
                None => None,
                Some(Ok(r)) => Some(sphflume::record::RunRecorder {
                    recorder: r,
                    id: "run".into(),
                }),
                Some(Err(e)) => {
                    eprintln!("error: {e}");
                    return ExitCode::from(2);
                }
            };
            let pool = match pool(threads) {
                Ok(p) => p,
                Err(code) => return code,
            };
            let progress = !quiet && std::io::IsTerminal::is_terminal(&std::io::stderr());
            let result = pool.install(|| match recorder.as_mut() {
                Some(r) => sphflume::run::run_scene_controlled(&scene, &out, progress, r, control),
                None => {
                    sphflume::run::run_scene_controlled(&scene, &out, progress, &mut (), control)
                }
            });
            if let Some(p) = &record {
                outln!("recording: {}", p.display());
            }
            match result {
                Ok(sphflume::run::RunEnd::Stopped { t_s, checkpoint }) => {
                    outln!(
                        "stopped after the row at t = {t_s} s; checkpoint: {} (continue with --resume {0}); rows so far: {}",
                        checkpoint.display(),
                        out.join("series.csv.partial").display()
                    );
                    ExitCode::SUCCESS
                }
                Err(e @ sphflume::run::RunError::Checkpoint { .. }) => {
                    eprintln!("error: {e}");
                    ExitCode::from(2)
                }
                Ok(sphflume::run::RunEnd::Finished(s)) => {
                    outln!(
                        "{}: {} particles ({} fluid), {} steps to t = {} s in {:.2} s on {} threads ({:.3e} particle-steps/s)",
                        scene.source.display(),
                        s.particles,
                        s.fluid_particles,
                        s.steps,
                        s.sim_time_s,
                        s.wall_time_s,
                        s.threads,
                        s.particle_steps_per_s
                    );
                    outln!("results: {}", out.join("series.csv").display());
                    outln!("summary: {}", out.join("summary.json").display());
                    ExitCode::SUCCESS
                }
                Err(e) => {
                    eprintln!("error: {e}");
                    eprintln!(
                        "partial results: {}",
                        out.join("series.csv.partial").display()
                    );
                    ExitCode::from(3)
                }
            }
        }
        Command::Check { scene, set } => match Scene::load(&scene, &set) {
            Ok(s) => {
                let p = &s.params;
                outln!("{}: valid", s.source.display());
                outln!(
                    "  dx = {} m, h = {} m, kernel {:?}, c0 = {:.4} m/s",
                    p.dx_m,
                    p.h_m,
                    p.kernel,
                    p.c0_m_s
                );
                outln!("  boundary {:?}", p.boundary);
                outln!(
                    "  density diffusion {:?}, free surface {:?}, artificial viscosity α = {}, viscosity ν = {} m²/s",
                    p.density_diffusion,
                    p.free_surface,
                    p.artificial_viscosity_alpha,
                    p.kinematic_viscosity_m2_s
                );
                outln!(
                    "  time step {:?}, end {} s, output every {} s",
                    p.time_step,
                    s.end_time_s,
                    s.output_interval_s
                );
                for pr in &s.probes {
                    outln!("  probe {}: {:?}", pr.name, pr.kind);
                }
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::from(2)
            }
        },
        Command::Schema { all: None } => {
            {
                use std::io::Write;
                let _ = write!(std::io::stdout(), "{}", sphflume::scene::schema_json());
            }
            ExitCode::SUCCESS
        }
        Command::Schema { all: Some(dir) } => match sphflume::wire::write_schemas(&dir) {
            Ok(files) => {
                for f in files {
                    outln!("{}", f.display());
                }
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::from(2)
            }
        },
        Command::Serve {
            scene,
            id,
            mode,
            record,
            record_particles,
            net,
            interval,
            start_paused,
            threads,
            set,
        } => serve::serve(serve::ServeArgs {
            scene,
            id,
            mode,
            record,
            record_particles,
            net,
            interval,
            start_paused,
            threads,
            set,
        }),
        Command::Worker {
            id,
            threads,
            net,
            reference,
        } => serve::worker(serve::WorkerArgs {
            id,
            threads,
            net,
            reference,
        }),
        Command::Replay {
            file,
            drive: true,
            threads,
            ..
        } => {
            let pool = match pool(threads) {
                Ok(p) => p,
                Err(code) => return code,
            };
            match pool.install(|| sphflume::record::drive(&file)) {
                Ok(r) => {
                    outln!(
                        "{}",
                        serde_json::to_string_pretty(&r).expect("a report serialises")
                    );
                    if r.bit_identical {
                        ExitCode::SUCCESS
                    } else {
                        ExitCode::from(4)
                    }
                }
                Err(e) => {
                    eprintln!("error: {e}");
                    ExitCode::from(2)
                }
            }
        }
        Command::Replay {
            file,
            drive: false,
            speed,
            id,
            net,
            wait,
            ..
        } => serve::republish(file, speed, id, net, wait),
        Command::Bench(BenchCommand::Sph {
            scene,
            particles,
            threads,
            steps,
            warmup,
            json,
            set,
        }) => {
            let scene = match Scene::load(&scene, &set) {
                Ok(s) => s,
                Err(e) => {
                    eprintln!("error: {e}");
                    return ExitCode::from(2);
                }
            };
            if !json {
                outln!(
                    "{:>9} {:>8} {:>7} {:>10} {:>14}  stage ms/step",
                    "particles",
                    "fluid",
                    "threads",
                    "steps",
                    "Mparticle-st/s"
                );
            }
            for &n in &particles {
                for &t in &threads {
                    match sphflume::studies::bench::bench_sph(&scene, n, t, warmup, steps) {
                        Ok(row) if json => {
                            outln!("{}", serde_json::to_string(&row).expect("serialises"))
                        }
                        Ok(row) => {
                            let stages: Vec<String> = row
                                .stage_seconds_per_step
                                .iter()
                                .map(|(k, v)| format!("{k} {:.3}", v * 1e3))
                                .collect();
                            outln!(
                                "{:>9} {:>8} {:>7} {:>10} {:>14.3}  {}",
                                row.particles,
                                row.fluid_particles,
                                row.threads,
                                row.steps,
                                row.particle_steps_per_s / 1e6,
                                stages.join(", ")
                            );
                        }
                        Err(e) => {
                            eprintln!("error: {e}");
                            return ExitCode::from(3);
                        }
                    }
                }
            }
            ExitCode::SUCCESS
        }
        Command::Bench(BenchCommand::Nnps {
            n,
            method,
            layout,
            json,
            repeats,
        }) => match sphflume::studies::nnps_bench::measure(&method, &layout, n, repeats) {
            Ok(r) => {
                match json {
                    true => outln!("{}", serde_json::to_string(&r).expect("serialises")),
                    false => outln!("{}", r.line()),
                }
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::from(2)
            }
        },
        Command::Sweep {
            case,
            dx,
            variants,
            out,
            threads,
            scenes,
            reference,
            workers,
            connect,
            discover,
            worker_timeout,
        } => {
            let pool = match pool(threads) {
                Ok(p) => p,
                Err(code) => return code,
            };
            let mut runner: Box<dyn sphflume::studies::sweep::Runner + Send> = match workers {
                None if !connect.is_empty() => {
                    eprintln!("error: --connect is for --workers");
                    return ExitCode::from(2);
                }
                None => Box::new(sphflume::studies::sweep::Local),
                Some(p) => match serve::spread(p, connect, discover, worker_timeout) {
                    Ok(r) => r,
                    Err(e) => {
                        eprintln!("error: {e}");
                        return ExitCode::from(2);
                    }
                },
            };
            let args = sphflume::studies::sweep::SweepArgs {
                case,
                dx,
                variants,
                out,
                scenes_dir: scenes,
                reference_dir: reference,
            };
            match pool.install(|| {
                sphflume::studies::sweep::sweep_cli_with(&args, runner.as_mut(), |l| outln!("{l}"))
            }) {
                Ok(_) => ExitCode::SUCCESS,
                Err(e) => {
                    eprintln!("error: {e}");
                    ExitCode::from(2)
                }
            }
        }
        Command::Stability {
            out,
            threads,
            scenes,
            reference,
        } => {
            let pool = match pool(threads) {
                Ok(p) => p,
                Err(code) => return code,
            };
            let r = pool.install(|| {
                sphflume::studies::stability::map(&scenes, &reference, |c| {
                    outln!(
                        "{:<24} {:<8} {}",
                        c.axis,
                        c.setting,
                        serde_json::to_string(&c.outcome).expect("serialises")
                    )
                })
            });
            let written = r.and_then(|cells| {
                sphflume::studies::stability::chart(&cells, &out)?;
                let json = out.with_extension("json");
                sphflume::run::write_atomic(
                    &json,
                    &serde_json::to_vec_pretty(&cells).expect("serialises"),
                )
                .map_err(|e| e.to_string())?;
                Ok(json)
            });
            match written {
                Ok(json) => {
                    outln!("wrote {} and {}", out.display(), json.display());
                    ExitCode::SUCCESS
                }
                Err(e) => {
                    eprintln!("error: {e}");
                    ExitCode::from(2)
                }
            }
        }
        Command::Chart(ChartCommand::Nnps { out }) => {
            match sphflume::studies::nnps_bench::chart_cli(&out) {
                Ok(()) => ExitCode::SUCCESS,
                Err(e) => {
                    eprintln!("error: {e}");
                    ExitCode::from(3)
                }
            }
        }
    }
}

/// The rayon pool of `--threads`, or the exit code of a bad value (its reason printed).
fn pool(threads: Option<usize>) -> Result<rayon::ThreadPool, ExitCode> {
    sphflume::run::thread_pool(threads).map_err(|e| {
        eprintln!("error: {e}");
        ExitCode::from(2)
    })
}
