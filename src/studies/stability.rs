//! Where methods fail: each axis varies one setting of a cheap case and classifies every run as stable,
//! degraded (it ran, but its error against the reference is over the axis's bound) or blew up (with the typed
//! error the core reported), drawn as a chart by `sphflume stability`.
//!
//! Axes (the dam break at dx = 0.01 m unless said): a fixed time step in multiples of the acoustic limit h/c0,
//! with either integrator;
//! the sound speed c0 in multiples of the largest flow speed √(2gH); the free-surface rule's β; the wall
//! repulsion of mirror walls; the paddle signal of the irregular wave, blended or not (the paddle force's
//! largest 5 ms jump against its range); and long runs of still water with either kernel (the largest particle
//! displacement in the second before t, against 0.1 dx).

use crate::scene::{Scene, ShippedScenes};
use crate::sph::Integrator;
use crate::sph::SimError;
use serde::Serialize;
use std::path::Path;

/// The outcome of one run.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "outcome", rename_all = "snake_case")]
pub enum Outcome {
    Stable { error: f64 },
    Degraded { error: f64, bound: f64 },
    BlewUp { failure: SimError },
}

impl Outcome {
    pub fn name(&self) -> &'static str {
        match self {
            Outcome::Stable { .. } => "stable",
            Outcome::Degraded { .. } => "degraded",
            Outcome::BlewUp { .. } => "blew_up",
        }
    }
}

/// One cell of the map.
#[derive(Clone, Debug, Serialize)]
pub struct Cell {
    pub axis: &'static str,
    /// The setting, as shown on the chart.
    pub setting: String,
    pub outcome: Outcome,
}

/// A dam break (the seed's n² = 2 column at dx = 0.01 m) with `sets`, sampled every 0.01 s to T = 3.4; its
/// surge-front error against Martin & Moyce (their gate delay), or the failure.
pub fn dam_break(
    scenes: &ShippedScenes,
    reference_dir: Option<&Path>,
    sets: &[String],
) -> Result<Result<f64, SimError>, String> {
    let mut all = vec!["sph.dx_m=0.01".to_string()];
    all.extend(sets.iter().cloned());
    let scene = scenes
        .load("dam_break_zheng2012.toml", &all)
        .map_err(|e| e.to_string())?;
    match crate::cases::dam_break_sampled(&scene, reference_dir, Some(0.01)) {
        Ok(r) => Ok(Ok(r.error)),
        Err(crate::cases::CaseError::Sim(e)) => Ok(Err(e)),
        Err(e) => Err(e.to_string()),
    }
}

fn classify(r: Result<f64, SimError>, bound: f64) -> Outcome {
    match r {
        Err(failure) => Outcome::BlewUp { failure },
        Ok(error) if error.is_finite() && error <= bound => Outcome::Stable { error },
        Ok(error) => Outcome::Degraded { error, bound },
    }
}

/// Bound on the dam-break front error for "stable": twice the validation target (5 %).
pub const DAM_BREAK_BOUND: f64 = 0.10;

/// A fixed time step of `multiple` × h/c0 (the acoustic limit; the adaptive default is 0.2) with `integrator`.
pub fn time_step_cell(
    scenes: &ShippedScenes,
    reference: Option<&Path>,
    multiple: f64,
    integrator: Integrator,
) -> Result<Cell, String> {
    let (h, c0) = (1.3 * 0.01, 10.0 * (2.0f64 * 9.81 * 0.2).sqrt());
    let mut sets = vec![format!(
        "sph.time_step={{method=\"fixed\",dt_s={:e}}}",
        multiple * h / c0
    )];
    let axis = match integrator {
        Integrator::Symplectic => "fixed dt / (h/c0)",
        Integrator::Leapfrog => {
            sets.push("sph.integrator=\"leapfrog\"".into());
            "fixed dt / (h/c0), leapfrog"
        }
    };
    Ok(Cell {
        axis,
        setting: format!("{multiple}"),
        outcome: classify(dam_break(scenes, reference, &sets)?, DAM_BREAK_BOUND),
    })
}

/// c0 = `multiple` × √(2gH) (the default is 10).
pub fn sound_speed_cell(
    scenes: &ShippedScenes,
    reference: Option<&Path>,
    multiple: f64,
) -> Result<Cell, String> {
    let sets = vec![format!(
        "sph.c0_m_s={}",
        multiple * (2.0f64 * 9.81 * 0.2).sqrt()
    )];
    Ok(Cell {
        axis: "c0 / u_max",
        setting: format!("{multiple}"),
        outcome: classify(dam_break(scenes, reference, &sets)?, DAM_BREAK_BOUND),
    })
}

/// The free-surface rule at `beta` (None: off).
pub fn beta_cell(
    scenes: &ShippedScenes,
    reference: Option<&Path>,
    beta: Option<f64>,
) -> Result<Cell, String> {
    let sets = vec![match beta {
        Some(b) => format!("sph.free_surface={{method=\"koshizuka1996\",beta={b}}}"),
        None => "sph.free_surface={method=\"off\"}".to_string(),
    }];
    Ok(Cell {
        axis: "free-surface β",
        setting: beta.map_or("off".into(), |b| format!("{b}")),
        outcome: classify(dam_break(scenes, reference, &sets)?, DAM_BREAK_BOUND),
    })
}

/// Mirror walls with repulsion `coefficient` (m²/s²; the default is c0²/100 = 3.924 here; 0 is none).
pub fn repulsion_cell(
    scenes: &ShippedScenes,
    reference: Option<&Path>,
    coefficient: f64,
) -> Result<Cell, String> {
    let sets = vec![format!(
        "sph.boundary={{method=\"mirror_particles\",layers=3,repulsion_m2_s2={coefficient}}}"
    )];
    Ok(Cell {
        axis: "wall repulsion (m²/s²)",
        setting: format!("{coefficient}"),
        outcome: classify(dam_break(scenes, reference, &sets)?, DAM_BREAK_BOUND),
    })
}

/// Bound on the paddle-force spike for "stable": the largest jump of the force between 5 ms samples is under a
/// quarter of the force's range over the run. A sinusoidal force of range R and period T changes by at most
/// π R Δt / T per sample: 2 % of R at the signal's shortest period (0.8 s), so the bound leaves ten times that
/// for the pressure noise of WCSPH.
pub const PADDLE_SPIKE_BOUND: f64 = 0.25;

/// The seed's irregular paddle signal (its four cycles, paddle amplitudes × `scale`) in a 4 m flume at
/// dx = 0.04 m, blended (the seed's tanh, eqs. 1.13–1.16) or not (`blended = false`: the velocity jumps at every
/// junction and at the end). Measures the largest jump of the paddle force between 5 ms samples over its range.
pub fn paddle_signal_cell(
    scenes: &ShippedScenes,
    blended: bool,
    scale: f64,
) -> Result<Cell, String> {
    let cycles = [(0.03, 1.2), (0.06, 1.6), (0.02, 0.8), (0.045, 1.4)]
        .iter()
        .map(|(a, t)| format!("{{amplitude_m={},period_s={t}}}", a * scale))
        .collect::<Vec<_>>()
        .join(",");
    let blending = if blended {
        "tanh_gomez_gesteira2005"
    } else {
        "none"
    };
    let sets = vec![
        "sph.dx_m=0.04".to_string(),
        "tank.length_m=4.2".into(),
        // dx = 0.04 m needs 0.24 m behind the paddle for the scene's five wall lines, plus the backward stroke
        // (0.09 m at amplitude × 1.5).
        "paddle.x_rest_m=0.36".into(),
        "fluid.0.x_m=0.36".into(),
        "fluid.0.width_m=3.84".into(),
        "sponge={x_start_m=2.7,x_end_m=4.2,strength_per_s=10.0}".into(),
        "run.end_time_s=5.5".into(),
        "paddle.allow_discontinuous=true".into(),
        format!("paddle.motion={{method=\"irregular_cycles\",blending=\"{blending}\",cycles=[{cycles}]}}"),
        // The instant force: the jump is the water hammer itself, which a mean over the output interval would hide.
        "probes=[{name=\"f\",kind=\"paddle_force\",sampling=\"instant\"}]".into(),
    ];
    let scene = scenes
        .load("irregular_zheng2012.toml", &sets)
        .map_err(|e| e.to_string())?;
    let axis = if blended {
        "paddle signal, tanh-blended"
    } else {
        "paddle signal, unblended"
    };
    let setting = format!("amplitude × {scale}");
    let f = match crate::cases::sample(&scene, 0.005, scene.end_time_s) {
        Ok((_, mut cols, _)) => cols.swap_remove(0),
        Err(failure) => {
            return Ok(Cell {
                axis,
                setting,
                outcome: Outcome::BlewUp { failure },
            })
        }
    };
    let range =
        f.iter().copied().fold(f64::MIN, f64::max) - f.iter().copied().fold(f64::MAX, f64::min);
    let jump = f
        .windows(2)
        .map(|w| (w[1] - w[0]).abs())
        .fold(0.0, f64::max);
    Ok(Cell {
        axis,
        setting,
        outcome: classify(Ok(jump / range), PADDLE_SPIKE_BOUND),
    })
}

/// Bound on the still-water drift for "stable": every particle moves less than 0.1 dx in one second (the
/// still-water validation target).
pub const DRIFT_BOUND_DX: f64 = 0.1;

/// Still water 0.2 m deep in a 0.3 m tank at dx = 0.01 m with `sets` (a kernel choice), run to the last of
/// `ends` (s): for each end, the largest particle displacement over the second before it, in dx.
pub fn long_run_cells(
    axis: &'static str,
    sets: &[&str],
    ends: &[f64],
) -> Result<Vec<Cell>, String> {
    let text =
        "[run]\nend_time_s = 1.0\n[sph]\ndx_m = 0.01\n[tank]\nlength_m = 0.3\nheight_m = 0.3\n\
                [[fluid]]\nwidth_m = 0.3\nheight_m = 0.2\n";
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let scene =
        Scene::from_text(Path::new("still_water.toml"), text, &sets).map_err(|e| e.to_string())?;
    let mut flume = scene.flume();
    let positions = |f: &crate::sph::Flume| {
        let ps = f.particles();
        let mut v: Vec<(u32, f64, f64)> = (ps.n_boundary..ps.len())
            .map(|i| (ps.id[i], ps.x[i], ps.y[i]))
            .collect();
        v.sort_by_key(|p| p.0);
        v
    };
    let mut cells = vec![];
    for &end in ends {
        let setting = format!("t = {end} s");
        let outcome = match flume
            .advance_to(end - 1.0)
            .map(|_| positions(&flume))
            .and_then(|before| flume.advance_to(end).map(|_| before))
        {
            Err(failure) => Outcome::BlewUp { failure },
            Ok(before) => {
                let after = positions(&flume);
                let drift = before
                    .iter()
                    .zip(&after)
                    .map(|(a, b)| (a.1 - b.1).hypot(a.2 - b.2))
                    .fold(0.0, f64::max)
                    / scene.params.dx_m;
                classify(Ok(drift), DRIFT_BOUND_DX)
            }
        };
        cells.push(Cell {
            axis,
            setting,
            outcome,
        });
    }
    Ok(cells)
}

/// The kernels of the long-run axes: the default cubic spline, and the still-water configuration (Wendland C2,
/// h = 2 dx, Adami walls).
pub const LONG_RUN_CUBIC: &[&str] = &[];
pub const LONG_RUN_WENDLAND: &[&str] = &[
    "sph.kernel=\"wendland_c2\"",
    "sph.h_over_dx=2.0",
    "sph.boundary={method=\"mirror_particles\",layers=4,wall_pressure=\"adami2012\"}",
];

/// What a cell says under its setting: the error, or the failure's kind and time on two lines.
fn detail_lines(c: &Cell) -> Vec<String> {
    match &c.outcome {
        Outcome::Stable { error } | Outcome::Degraded { error, .. } => {
            vec![format!("err {:.1} %", 100.0 * error)]
        }
        Outcome::BlewUp { failure } => {
            let k = serde_json::to_value(&failure.failure)
                .ok()
                .and_then(|v| v.get("kind").and_then(|k| k.as_str()).map(str::to_string))
                .unwrap_or_default();
            vec![k, format!("at {:.3} s", failure.time_s)]
        }
    }
}

/// The chart: one row per axis, one box per setting, coloured by outcome, with the error or failure kind.
pub fn chart(cells: &[Cell], out: &Path) -> Result<(), String> {
    use plotters::prelude::*;
    let e = |e: &dyn std::fmt::Display| format!("chart {}: {e}", out.display());
    let mut axes: Vec<&str> = vec![];
    for c in cells {
        if !axes.contains(&c.axis) {
            axes.push(c.axis);
        }
    }
    let width = cells
        .iter()
        .fold(
            std::collections::BTreeMap::<&str, usize>::new(),
            |mut m, c| {
                *m.entry(c.axis).or_default() += 1;
                m
            },
        )
        .values()
        .copied()
        .max()
        .unwrap_or(1);
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|x| e(&x))?;
    }
    // Cells and the label column as wide as their text (about 0.6 em a character in sans-serif), so nothing
    // overflows into its neighbour.
    let em = |s: &str, px: i32| (0.6 * px as f64 * s.chars().count() as f64).ceil() as i32;
    let details: Vec<Vec<String>> = cells.iter().map(detail_lines).collect();
    let bw = cells
        .iter()
        .zip(&details)
        .map(|(c, d)| {
            d.iter()
                .map(|l| em(l, 11))
                .max()
                .unwrap_or(0)
                .max(em(&c.setting, 14))
        })
        .max()
        .unwrap_or(0)
        .max(100)
        + 18;
    let left = axes.iter().map(|a| em(a, 14)).max().unwrap_or(0) + 24;
    let (bh, top) = (66i32, 50i32);
    let size = (
        (left + bw * width as i32 + 20) as u32,
        (top + bh * axes.len() as i32 + 40) as u32,
    );
    crate::studies::chart::register_font();
    let root = SVGBackend::new(out, size).into_drawing_area();
    root.fill(&WHITE).map_err(|x| e(&x))?;
    let text =
        |s: &str, x: i32, y: i32, px: u32| Text::new(s.to_string(), (x, y), ("sans-serif", px));
    root.draw(&text(
        "Stability map: stable (green), degraded (amber), blew up (red)",
        10,
        14,
        18,
    ))
    .map_err(|x| e(&x))?;
    for (row, axis) in axes.iter().enumerate() {
        let y = top + bh * row as i32;
        root.draw(&text(axis, 10, y + bh / 2 - 6, 14))
            .map_err(|x| e(&x))?;
        for (col, c) in cells.iter().filter(|c| c.axis == *axis).enumerate() {
            let x = left + bw * col as i32;
            let colour = match c.outcome {
                Outcome::Stable { .. } => RGBColor(120, 200, 120),
                Outcome::Degraded { .. } => RGBColor(240, 190, 90),
                Outcome::BlewUp { .. } => RGBColor(230, 110, 100),
            };
            root.draw(&Rectangle::new(
                [(x + 2, y + 2), (x + bw - 2, y + bh - 2)],
                colour.filled(),
            ))
            .map_err(|x| e(&x))?;
            root.draw(&text(&c.setting, x + 8, y + 8, 14))
                .map_err(|x| e(&x))?;
            for (k, line) in detail_lines(c).iter().enumerate() {
                root.draw(&text(line, x + 8, y + 28 + 14 * k as i32, 11))
                    .map_err(|x| e(&x))?;
            }
        }
    }
    root.present().map_err(|x| e(&x))?;
    Ok(())
}

/// Every axis of the map, in order.
pub fn map(
    scenes: &ShippedScenes,
    reference: Option<&Path>,
    mut say: impl FnMut(&Cell),
) -> Result<Vec<Cell>, String> {
    let mut cells = vec![];
    let mut push = |c: Cell, cells: &mut Vec<Cell>| {
        say(&c);
        cells.push(c);
    };
    // The leapfrog's row is finer: its edge lies between 0.6 and 1 h/c0 (the symplectic's, 1 and 2).
    for (integrator, multiples) in [
        (Integrator::Symplectic, [0.25, 0.5, 1.0, 1.5, 2.0, 3.0]),
        (Integrator::Leapfrog, [0.25, 0.5, 0.6, 0.7, 0.8, 1.0]),
    ] {
        for m in multiples {
            push(
                time_step_cell(scenes, reference, m, integrator)?,
                &mut cells,
            );
        }
    }
    for m in [1.5, 2.0, 3.0, 5.0, 10.0, 20.0] {
        push(sound_speed_cell(scenes, reference, m)?, &mut cells);
    }
    for b in [
        None,
        Some(0.5),
        Some(0.8),
        Some(0.9),
        Some(0.98),
        Some(0.999),
    ] {
        push(beta_cell(scenes, reference, b)?, &mut cells);
    }
    for r in [0.0, 0.4, 3.924, 40.0] {
        push(repulsion_cell(scenes, reference, r)?, &mut cells);
    }
    for blended in [true, false] {
        for k in [1.0, 1.5] {
            push(paddle_signal_cell(scenes, blended, k)?, &mut cells);
        }
    }
    for (axis, sets) in [
        ("long run, cubic h = 1.3 dx", LONG_RUN_CUBIC),
        ("long run, Wendland h = 2 dx", LONG_RUN_WENDLAND),
    ] {
        for c in long_run_cells(axis, sets, &[2.0, 10.0, 30.0])? {
            push(c, &mut cells);
        }
    }
    Ok(cells)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sph::FailureKind;

    /// The shipped scenes and the reference data, both built in.
    fn dirs() -> (ShippedScenes, Option<&'static Path>) {
        (ShippedScenes::default(), None)
    }

    fn blew_up_on_density(c: &Cell) -> bool {
        matches!(
            &c.outcome,
            Outcome::BlewUp { failure } if matches!(failure.failure, FailureKind::DensityOutOfBounds { .. })
        )
    }

    /// The time-step edge: a fixed step at the acoustic limit h/c0 runs and meets the dam-break target; 1.5 h/c0
    /// runs but its front is off by more than 10 % (degraded); 2 h/c0 blows up, reported as density out of
    /// bounds within the first steps.
    #[test]
    fn a_time_step_above_the_acoustic_limit_degrades_then_blows_up() {
        let (s, r) = dirs();
        let at = |m| time_step_cell(&s, r, m, Integrator::Symplectic).unwrap();
        assert_eq!(at(1.0).outcome.name(), "stable", "{:?}", at(1.0));
        assert_eq!(at(1.5).outcome.name(), "degraded", "{:?}", at(1.5));
        let c = at(2.0);
        assert!(blew_up_on_density(&c), "{c:?}");
        if let Outcome::BlewUp { failure } = &c.outcome {
            assert!(failure.step < 50 && failure.particle.is_some());
        }
    }

    /// The leapfrog's edge, about half the symplectic scheme's per step (the same per force pass): 0.6 h/c0
    /// meets the target, 0.8 h/c0 runs with its front off by more than 10 %, h/c0 blows up on density.
    #[test]
    fn the_leapfrog_step_edge_is_about_half_the_symplectic_one() {
        let (s, r) = dirs();
        let at = |m| time_step_cell(&s, r, m, Integrator::Leapfrog).unwrap();
        let (c6, c8, c10) = (at(0.6), at(0.8), at(1.0));
        assert_eq!(c6.outcome.name(), "stable", "{c6:?}");
        assert_eq!(c8.outcome.name(), "degraded", "{c8:?}");
        assert!(blew_up_on_density(&c10), "{c10:?}");
    }

    /// The sound-speed edge: c0 = 3 u_max still meets the target; c0 = 2 u_max compresses the fluid past the
    /// density bounds (±20 %) and is reported as such.
    #[test]
    fn too_low_a_sound_speed_is_reported_as_density_out_of_bounds() {
        let (s, r) = dirs();
        assert_eq!(
            sound_speed_cell(&s, r, 3.0).unwrap().outcome.name(),
            "stable"
        );
        let c = sound_speed_cell(&s, r, 2.0).unwrap();
        assert!(blew_up_on_density(&c), "{c:?}");
    }

    /// The paddle-signal edge: the seed's irregular cycles blended by its tanh run with a smooth paddle force;
    /// unblended, the velocity jumps at each junction are accelerations without bound, which the scene's Adami
    /// walls (since 2026-12-25) put into the paddle's extrapolated pressure: at the first junction (t = 1.2 s) a
    /// density leaves its bounds (blew up), as the seed reports the unblended signal unstable. With
    /// the seed's continuity walls (the scene's before) the jumps only hit the paddle force with water-hammer
    /// spikes of 53 % of its range (degraded; blended 11 %).
    #[test]
    fn the_unblended_paddle_signal_blows_up_and_the_blended_one_runs() {
        let (s, _) = dirs();
        let blended = paddle_signal_cell(&s, true, 1.0).unwrap();
        assert_eq!(blended.outcome.name(), "stable", "{blended:?}");
        let raw = paddle_signal_cell(&s, false, 1.0).unwrap();
        assert!(blew_up_on_density(&raw), "{raw:?}");
    }

    /// The long-run edge between kernels: still water with the default cubic spline (h = 1.3 dx) rearranges its
    /// lattice in the second second (particles move 1.09 dx); with Wendland C2 at h = 2 dx they move 0.06 dx.
    #[test]
    fn still_water_with_the_cubic_spline_rearranges_and_with_wendland_stays() {
        let cubic = long_run_cells("cubic", LONG_RUN_CUBIC, &[2.0]).unwrap();
        assert_eq!(cubic[0].outcome.name(), "degraded", "{cubic:?}");
        let wendland = long_run_cells("wendland", LONG_RUN_WENDLAND, &[2.0]).unwrap();
        assert_eq!(wendland[0].outcome.name(), "stable", "{wendland:?}");
    }

    /// Mirror walls hold the dam break without Monaghan's repulsion (the mirror pressure alone keeps the fluid
    /// out at this resolution): the repulsion axis is stable from 0 to 10 × its default.
    #[test]
    fn mirror_walls_hold_without_repulsion() {
        let (s, r) = dirs();
        for k in [0.0, 39.24] {
            let c = repulsion_cell(&s, r, k).unwrap();
            assert_eq!(c.outcome.name(), "stable", "{c:?}");
        }
    }
}
