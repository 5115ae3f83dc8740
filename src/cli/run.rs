//! `sphflume run`: a scene to its end time (or to `--stop-at`), with `--target-error`, checkpoints and an
//! optional MCAP recording; the outputs are written by `sphflume::run`.

use super::args::RunArgs;
use super::error::fail;
use std::process::ExitCode;

pub fn run(a: RunArgs) -> ExitCode {
    let RunArgs {
        scene,
        out,
        threads,
        mut set,
        quiet,
        no_plot,
        record,
        record_particles,
        target_error,
        sweep,
        sweep_variant,
        checkpoint,
        checkpoint_every,
        stop_at,
        resume,
        snapshots,
    } = a;
    let loaded = sphflume::record::load_scene(&scene, &set, None);
    let (scene, info) = match (loaded, target_error.zip(sweep)) {
        (Err(e), _) => return fail(e, 2),
        (Ok(s), None) => s,
        (Ok((s, _)), Some((target, sweep))) => {
            let c = match sphflume::studies::accuracy::choose(&sweep, &sweep_variant, target, &s) {
                Ok(c) => c,
                Err(e) => return fail(e, 2),
            };
            outln!(
                "--target-error {target}: {} gave error {:.4} at {:.3} particles per {} (dx = {} m); this scene: dx = {:.6} m",
                c.case, c.error, c.per_scale, c.scale, c.sweep_dx_m, c.dx_m
            );
            set.push(format!("sph.dx_m={:e}", c.dx_m));
            match sphflume::record::load_scene(&scene, &set, None) {
                Ok(s) => s,
                Err(e) => return fail(e, 2),
            }
        }
    };
    // The published curves the scene draws beside its probes: refused before the run if they cannot be made.
    let curves = match sphflume::cases::reference_curves(&scene, None) {
        Ok(c) => c,
        Err(e) => {
            return fail(
                format_args!("{}: references: {e}", scene.source.display()),
                2,
            )
        }
    };
    let resume = match resume {
        None => None,
        Some(p) => match sphflume::run::Checkpoint::load(&p, &scene) {
            Ok(c) => Some((p, c)),
            Err(e) => return fail(format_args!("--resume {e}"), 2),
        },
    };
    for (name, v) in [
        ("--checkpoint-every", checkpoint_every),
        ("--stop-at", stop_at),
    ] {
        if let Some(v) = v.filter(|v| !(v.is_finite() && *v >= 0.0)) {
            return fail(format_args!("{name}: {v} s is not a time ≥ 0"), 2);
        }
    }
    // Set up before the run, so a bad interval or an unwritable folder is refused (exit code 2) up front.
    let mut series = match snapshots {
        None => None,
        Some(every) => {
            use sphflume::vtk::ParticleSeries;
            let open = match resume {
                Some(_) => ParticleSeries::resume,
                None => ParticleSeries::create,
            };
            match open(&out, every, sphflume::vtk::CLI_OPTIONS) {
                Ok(s) => Some(s),
                Err(e) => return fail(e, 2),
            }
        }
    };
    let control = sphflume::run::RunControl {
        checkpoint,
        checkpoint_every_s: checkpoint_every,
        stop_at_s: stop_at,
        resume,
    };
    let mut recorder = match record
        .as_deref()
        .map(|p| sphflume::record::Recorder::create(p, &info, "run", "batch", record_particles))
    {
        None => None,
        Some(Ok(r)) => Some(sphflume::record::RunRecorder {
            recorder: r,
            id: "run".into(),
        }),
        Some(Err(e)) => return fail(e, 2),
    };
    let pool = match super::pool(threads) {
        Ok(p) => p,
        Err(code) => return code,
    };
    let progress = !quiet && std::io::IsTerminal::is_terminal(&std::io::stderr());
    let result = pool.install(|| {
        let mut sinks: Vec<&mut dyn sphflume::run::RowSink> = Vec::new();
        if let Some(r) = recorder.as_mut() {
            sinks.push(r);
        }
        if let Some(s) = series.as_mut() {
            sinks.push(s);
        }
        sphflume::run::run_scene_controlled(&scene, &out, progress, &mut sinks, control)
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
        Err(e @ sphflume::run::RunError::Checkpoint { .. }) => fail(e, 2),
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
            if s.lost_fluid_particles > 0 {
                outln!(
                    "{} fluid particles left through the open top or end and were removed",
                    s.lost_fluid_particles
                );
            }
            outln!("results: {}", out.join("series.csv").display());
            outln!("summary: {}", out.join("summary.json").display());
            if let Some(s) = &series {
                outln!(
                    "particles: {} ({} snapshots; open it in ParaView)",
                    s.pvd_path().display(),
                    s.times().len()
                );
            }
            let units = scene
                .probes
                .iter()
                .map(|p| (p.name.clone(), p.unit().symbol().to_string()))
                .collect();
            let drawn = sphflume::plot::write_references(&out, &curves, &units).and_then(|()| {
                if no_plot {
                    Ok(vec![])
                } else {
                    sphflume::plot::plot_run_dir(&out, None)
                }
            });
            match drawn {
                Ok(files) if !files.is_empty() => {
                    outln!(
                        "charts: {} ({} files)",
                        out.join("plots").display(),
                        files.len()
                    )
                }
                Ok(_) => {}
                // The results are written; a chart that cannot be is said, not a failed run.
                Err(e) => eprintln!("warning: no charts: {e}"),
            }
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
