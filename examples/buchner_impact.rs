//! The impact-pressure candidates on Buchner's (2002) dam break, side by side (docs/loads.md): each candidate's
//! figures against the laboratory's (the case's definitions, `sphflume::cases::wall_pressure`), its wall time per
//! simulated second, and a chart of P1's p/(ρgH) against t√(g/H) beside the laboratory curve.
//!
//! `cargo run --example buchner_impact -- OUT CANDIDATE@DX ...`, e.g. `monaghan@0.015 riemann@0.015`: each run's
//! result is kept as `OUT/CANDIDATE@DX.json` and read back on the next call instead of run again, so the table
//! (printed, Markdown) and the chart (`OUT/buchner_p1.svg`) cover every run asked for. Run one at a time: the
//! wall times are only comparable on the same machine and load.

use plotters::prelude::*;
use serde_json::{json, Value};
use sphflume::cases;
use sphflume::scene::Scene;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The candidates: the scene with the pair formulation and density diffusion each names (the rest as shipped).
const CANDIDATES: &[(&str, &str, &[&str])] = &[
    (
        "monaghan",
        "Monaghan pairs, Fourtakas δ = 0.1 (before 2026-12-20)",
        &[
            "sph.formulation={method=\"monaghan1992\"}",
            "sph.density_diffusion={method=\"fourtakas2019\",delta=0.1}",
        ],
    ),
    (
        "riemann",
        "Zhang, Hu & Adams (2017) Riemann pairs, η = 3, no δ-SPH (shipped)",
        &[
            "sph.formulation={method=\"zhang_hu_adams2017\"}",
            "sph.density_diffusion={method=\"none\"}",
        ],
    ),
];

const SCENE: &str = "examples/scenes/dam_break_buchner2002.toml";

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (out, runs) = args
        .split_first()
        .ok_or("usage: buchner_impact OUT CANDIDATE@DX ...")?;
    let out = PathBuf::from(out);
    std::fs::create_dir_all(&out).map_err(|e| e.to_string())?;
    let mut results = vec![];
    for run in runs {
        let (name, dx) = run
            .split_once('@')
            .ok_or(format!("`{run}`: expected CANDIDATE@DX"))?;
        let dx: f64 = dx
            .parse()
            .map_err(|_| format!("`{run}`: DX is not a number"))?;
        results.push(result(&out, name, dx)?);
    }
    println!("| candidate | dx | steps | wall s per simulated s | P1 arrival | P1 first peak | P1 impulse | P1 plateau | P1 second peak | P2 arrival | P2 first peak | P2 impulse |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|");
    for r in &results {
        let errs: Vec<String> = r["table"]
            .as_array()
            .unwrap()
            .iter()
            .map(|row| format!("{:+.0} %", 100.0 * row[4].as_f64().unwrap_or(f64::NAN)))
            .collect();
        println!(
            "| {} | {} | {} | {:.0} | {} |",
            r["label"].as_str().unwrap(),
            r["dx_m"],
            r["steps"],
            r["wall_s"].as_f64().unwrap() / r["sim_s"].as_f64().unwrap(),
            errs.join(" | ")
        );
    }
    chart(&out.join("buchner_p1.svg"), &results)
}

/// One candidate at one resolution: read back from `OUT`, or run and kept there.
fn result(out: &Path, name: &str, dx: f64) -> Result<Value, String> {
    let file = out.join(format!("{name}@{dx}.json"));
    if let Ok(text) = std::fs::read_to_string(&file) {
        return serde_json::from_str(&text).map_err(|e| format!("{}: {e}", file.display()));
    }
    let (_, label, sets) = CANDIDATES
        .iter()
        .find(|c| c.0 == name)
        .ok_or(format!("no candidate `{name}`"))?;
    let mut sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    sets.push(format!("sph.dx_m={dx}"));
    let scene = Scene::load(Path::new(SCENE), &sets).map_err(|e| e.to_string())?;
    eprintln!("{name} at dx = {dx} m ...");
    let t0 = Instant::now();
    let r = cases::wall_pressure(&scene, None).map_err(|e| e.to_string())?;
    let wall_s = t0.elapsed().as_secs_f64();
    let v = json!({
        "label": label,
        "dx_m": dx,
        "steps": r.steps,
        "wall_s": wall_s,
        "sim_s": scene.end_time_s,
        "table": r.table().iter().map(|t| json!([t.0, t.1, t.2, t.3, t.4])).collect::<Vec<_>>(),
        "p1": r.sensors[0].curve,
        "lab_p1": r.sensors[0].lab_curve,
    });
    std::fs::write(&file, v.to_string()).map_err(|e| format!("{}: {e}", file.display()))?;
    Ok(v)
}

fn points(v: &Value) -> Vec<(f64, f64)> {
    serde_json::from_value(v.clone()).unwrap_or_default()
}

/// P1 against the laboratory: p/(ρgH) over t√(g/H), one line per run.
fn chart(file: &Path, results: &[Value]) -> Result<(), String> {
    let e = |x: &dyn std::fmt::Display| format!("chart {}: {x}", file.display());
    let root = SVGBackend::new(file, (1000, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(|x| e(&x))?;
    let mut c = ChartBuilder::on(&root)
        .caption(
            "Buchner (2002) dam break: pressure at P1 (y = 0.16 m)",
            ("sans-serif", 22),
        )
        .margin(16)
        .x_label_area_size(48)
        .y_label_area_size(64)
        .build_cartesian_2d(2.0f64..7.3, -2.0f64..4.0)
        .map_err(|x| e(&x))?;
    c.configure_mesh()
        .x_desc("t √(g/H)")
        .y_desc("p / (ρ g H)")
        .draw()
        .map_err(|x| e(&x))?;
    let colours = [
        RGBColor(200, 60, 40),
        RGBColor(40, 110, 200),
        RGBColor(60, 160, 70),
        RGBColor(160, 80, 180),
        RGBColor(230, 150, 30),
        RGBColor(90, 90, 90),
    ];
    if let Some(first) = results.first() {
        let lab = points(&first["lab_p1"]);
        c.draw_series(LineSeries::new(lab, BLACK.stroke_width(3)))
            .map_err(|x| e(&x))?
            .label("laboratory (Buchner 2002)")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(3)));
    }
    for (k, r) in results.iter().enumerate() {
        let colour = colours[k % colours.len()];
        let clipped: Vec<(f64, f64)> = points(&r["p1"])
            .into_iter()
            .map(|(t, p)| (t, p.clamp(-2.0, 4.0)))
            .collect();
        let label = format!(
            "{}, dx = {} m",
            r["label"].as_str().unwrap_or("?"),
            r["dx_m"]
        );
        c.draw_series(LineSeries::new(clipped, colour.stroke_width(1)))
            .map_err(|x| e(&x))?
            .label(label)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
            });
    }
    c.configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(|x| e(&x))?;
    root.present().map_err(|x| e(&x))?;
    println!("chart: {}", file.display());
    Ok(())
}
