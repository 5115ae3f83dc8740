//! `sphflume sweep`: speed against accuracy over resolutions and method variants (`sphflume::studies::sweep`),
//! its points run here or, with `--workers`, spread over `sphflume worker`s (the `bus` feature).

use super::args::SweepArgs;
use super::error::fail;
use sphflume::studies::sweep::Runner;
use std::process::ExitCode;

pub fn sweep(a: SweepArgs) -> ExitCode {
    let SweepArgs {
        case,
        dx,
        variants,
        out,
        quiet,
        threads,
        scenes,
        reference,
        workers,
        connect,
        discover,
        worker_timeout,
    } = a;
    let pool = match super::pool(threads) {
        Ok(p) => p,
        Err(code) => return code,
    };
    let mut runner: Box<dyn Runner + Send> = match workers {
        None if !connect.is_empty() => return fail("--connect is for --workers", 2),
        None => Box::new(sphflume::studies::sweep::Local),
        Some(p) => match spread(p, connect, discover, worker_timeout) {
            Ok(r) => r,
            Err(e) => return fail(e, 2),
        },
    };
    let args = sphflume::studies::sweep::SweepArgs {
        case,
        dx,
        variants,
        out,
        scenes: sphflume::scene::ShippedScenes::new(scenes),
        reference_dir: reference,
    };
    let progress = super::Progress::new(quiet, "sweep");
    let r = pool.install(|| {
        sphflume::studies::sweep::sweep_cli_with(&args, runner.as_mut(), |l| progress.line(l))
    });
    progress.finish();
    match r {
        Ok(_) => ExitCode::SUCCESS,
        Err(e) => fail(e, 2),
    }
}

/// The runner of `--workers`: the points spread over the workers whose ids match `pattern`.
#[cfg(feature = "bus")]
fn spread(
    pattern: String,
    connect: Vec<String>,
    discover: f64,
    timeout: f64,
) -> Result<Box<dyn Runner + Send>, String> {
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
fn spread(_: String, _: Vec<String>, _: f64, _: f64) -> Result<Box<dyn Runner + Send>, String> {
    Err("--workers: this sphflume was built without the `bus` feature (zenoh)".into())
}

/// `chart sweep DIR`: the sweep's chart drawn again from its JSON.
pub fn chart(a: super::args::ChartSweepArgs) -> ExitCode {
    match sphflume::studies::sweep::redraw(&a.dir, a.threads) {
        Ok(svg) => {
            outln!("wrote {}", svg.display());
            ExitCode::SUCCESS
        }
        Err(e) => fail(e, 2),
    }
}
