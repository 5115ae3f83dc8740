//! `sphflume bench sph`, `bench nnps` and `chart nnps`: the throughput of the solver and the neighbour searches
//! (`sphflume::studies::bench`, `studies::nnps_bench`), as a table, JSON lines or the search-time chart.

use super::args::{BenchNnpsArgs, BenchSphArgs, ChartNnpsArgs};
use super::error::fail;
use sphflume::scene::{Scene, ShippedScenes};
use sphflume::studies::{bench, nnps_bench};
use std::process::ExitCode;

/// `bench sph`: a row per (particle count, thread count).
pub fn sph(a: BenchSphArgs) -> ExitCode {
    let scene = match &a.scene {
        Some(path) => Scene::load(path, &a.set),
        None => ShippedScenes::default().load("dam_break_zheng2012.toml", &a.set),
    };
    let scene = match scene {
        Ok(s) => s,
        Err(e) => return fail(e, 2),
    };
    if !a.json {
        outln!(
            "{:>9} {:>8} {:>7} {:>10} {:>14}  stage ms/step",
            "particles",
            "fluid",
            "threads",
            "steps",
            "Mparticle-st/s"
        );
    }
    for &n in &a.particles {
        for &t in &a.threads {
            match bench::bench_sph(&scene, n, t, a.warmup, a.steps) {
                Ok(row) if a.json => {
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
                Err(e) => return fail(e, 3),
            }
        }
    }
    ExitCode::SUCCESS
}

/// `bench nnps`: one method, one layout, one N.
pub fn nnps(a: BenchNnpsArgs) -> ExitCode {
    match nnps_bench::measure(&a.method, &a.layout, a.n, a.repeats) {
        Ok(r) => {
            match a.json {
                true => outln!("{}", serde_json::to_string(&r).expect("serialises")),
                false => outln!("{}", r.line()),
            }
            ExitCode::SUCCESS
        }
        Err(e) => fail(e, 2),
    }
}

/// `chart nnps`: every method over N, charted.
pub fn chart_nnps(a: ChartNnpsArgs) -> ExitCode {
    match nnps_bench::chart_cli(&a.out) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => fail(e, 3),
    }
}
