//! Speed against accuracy: one validation case over resolutions and method variants, each point's wall time
//! and its error against the case's reference (the metric of its validation test, from [`crate::cases`]), as
//! CSV and an SVG chart of error against wall time with the Pareto front marked.
//!
//! This module is the caller's clock (`std::time::Instant`), not the core's.

use crate::cases::{self, CaseError};
use crate::scene::Scene;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The cases a sweep can run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SweepCase {
    /// The seed's dam break (n² = 2): surge-front RMS error against Martin & Moyce (1952), best gate shift.
    DamBreak,
    /// The seed's solitary wave: the worse of |celerity error| against √(g(d + H)) between gauges 2 m apart and
    /// the height lost between them (the celerity alone hardly changes with resolution: 0.2–0.3 %).
    Solitary,
    /// The seed's regular waves: worst height error at the gauges 2.0–3.5 m from the paddle.
    Regular,
    /// Non-breaking run-up on the 1:19.85 beach: |run-up error| against the run-up law.
    Beach,
}

pub const CASES: &[&str] = &["dam-break", "solitary", "regular", "beach"];

/// A method variant: a name and the scene overrides that select it.
#[derive(Clone, Debug, PartialEq)]
pub struct Variant {
    pub name: &'static str,
    pub sets: Vec<String>,
}

/// The method variants a sweep compares with the scene's defaults. The flume's neighbour search is the cell
/// list with a Verlet skin; its axis here is the skin (0.05 h rebuilds the list almost every step); the other
/// searches are compared on their own by `sphflume bench nnps`.
pub const VARIANTS: &[&str] = &[
    "defaults",
    "cubic_spline",
    "wendland_c2",
    "dynamic_boundary",
    "free_surface_off",
    "no_density_diffusion",
    "antuono_density_diffusion",
    "leapfrog",
    "particle_shifting",
    "fixed_dt",
    "verlet_skin_0.05",
    "no_artificial_viscosity",
];

/// The overrides of variant `name` for a scene at spacing `dx` with sound speed `c0` and `h/dx`.
pub fn variant(name: &str, dx: f64, c0: f64, h_over_dx: f64) -> Option<Variant> {
    let s = |v: &[&str]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>();
    let sets = match name {
        "defaults" => vec![],
        "cubic_spline" => s(&[
            "sph.kernel=\"cubic_spline\"",
            "sph.h_over_dx=1.3",
            "sph.boundary={method=\"mirror_particles\",layers=3}",
        ]),
        // h = 2 dx needs four wall lines to cover the 2h support.
        "wendland_c2" => s(&[
            "sph.kernel=\"wendland_c2\"",
            "sph.h_over_dx=2.0",
            "sph.boundary={method=\"mirror_particles\",layers=4}",
        ]),
        // Enough wall lines for the scene's kernel support 2h (3 at the cubic spline's 1.3 dx, 4 at 2 dx).
        "dynamic_boundary" => vec![format!(
            "sph.boundary={{method=\"dynamic_boundary\",layers={}}}",
            ((2.0 * h_over_dx - 1e-9).ceil() as usize).max(3)
        )],
        "free_surface_off" => s(&["sph.free_surface={method=\"off\"}"]),
        "no_density_diffusion" => s(&["sph.density_diffusion={method=\"none\"}"]),
        "antuono_density_diffusion" => s(&["sph.density_diffusion={method=\"antuono2010\"}"]),
        "leapfrog" => s(&["sph.integrator=\"leapfrog\""]),
        "particle_shifting" => s(&["sph.particle_shifting={method=\"lind2012\"}"]),
        // The seed's constant step, at the acoustic limit of the default CFL 0.2: dt = 0.2 h / c0.
        "fixed_dt" => vec![format!(
            "sph.time_step={{method=\"fixed\",dt_s={:e}}}",
            0.2 * h_over_dx * dx / c0
        )],
        "verlet_skin_0.05" => s(&["sph.search_skin_over_h=0.05"]),
        // Monaghan's α = 0.01 acts like ν ≈ α h c0 / 8 (1.25e-3 m²/s at h = 0.04 m, c0 = 25 m/s): enough to
        // damp a 1.5 m wave by a few per cent per wavelength (2 ν k² T). δ-SPH alone keeps the density smooth.
        "no_artificial_viscosity" => s(&["sph.artificial_viscosity_alpha=0.0"]),
        _ => return None,
    };
    let name = VARIANTS.iter().find(|v| **v == name).copied()?;
    Some(Variant { name, sets })
}

impl SweepCase {
    pub fn parse(name: &str) -> Option<SweepCase> {
        match name {
            "dam-break" => Some(SweepCase::DamBreak),
            "solitary" => Some(SweepCase::Solitary),
            "regular" => Some(SweepCase::Regular),
            "beach" => Some(SweepCase::Beach),
            _ => None,
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            SweepCase::DamBreak => "dam-break",
            SweepCase::Solitary => "solitary",
            SweepCase::Regular => "regular",
            SweepCase::Beach => "beach",
        }
    }
    /// What the error is.
    pub fn metric(self) -> &'static str {
        match self {
            SweepCase::DamBreak => "surge-front RMS error vs Martin & Moyce (best gate shift)",
            SweepCase::Solitary => {
                "worst of |celerity error| vs √(g(d+H)) and height loss over 2 m"
            }
            SweepCase::Regular => "worst height error at the gauges vs target H",
            SweepCase::Beach => "|run-up error| vs the run-up law",
        }
    }
    /// The shipped scene and the overrides of its validation test (before resolution and variant).
    pub fn scene(self) -> (&'static str, Vec<String>) {
        let s = |v: &[&str]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>();
        match self {
            SweepCase::DamBreak => ("dam_break_zheng2012.toml", vec![]),
            // The paddle 0.2 m from the back wall (room for the wall lines at dx = 0.02 m), gauges 1.5, 2.5 and
            // 3.5 m from it as in the scene; every spacing divides the paddle's and the water's extents.
            SweepCase::Solitary => (
                "solitary_zheng2012.toml",
                s(&[
                    "sph.h_over_dx=2.0",
                    "sph.boundary={method=\"mirror_particles\",layers=4}",
                    "paddle.x_rest_m=0.2",
                    "fluid.0.x_m=0.2",
                    "fluid.0.width_m=4.9",
                    "probes=[{name=\"g1.5\",kind=\"surface_elevation\",x_m=1.7},{name=\"g2.5\",kind=\"surface_elevation\",x_m=2.7},{name=\"g3.5\",kind=\"surface_elevation\",x_m=3.7}]",
                ]),
            ),
            // The validation test's 7 m flume with the paddle 0.35 m from the back wall (room for the wall lines
            // at dx = 0.05 m); gauges 2.0–4.35 m from the paddle.
            SweepCase::Regular => (
                "regular_zheng2012.toml",
                s(&[
                    "tank.length_m=7.35",
                    "paddle.x_rest_m=0.35",
                    "fluid.0.x_m=0.35",
                    "fluid.0.width_m=7.0",
                    "sponge={x_start_m=5.35,x_end_m=7.35,strength_per_s=10.0}",
                    "run.end_time_s=10.0",
                    "probes=[{name=\"g2.0\",kind=\"surface_elevation\",x_m=2.35},{name=\"g2.7\",kind=\"surface_elevation\",x_m=3.05},{name=\"g3.5\",kind=\"surface_elevation\",x_m=3.85},{name=\"r4.0\",kind=\"surface_elevation\",x_m=4.35},{name=\"r4.35\",kind=\"surface_elevation\",x_m=4.7}]",
                ]),
            ),
            // The paddle 0.28 m from the back wall (room for the wall lines and the 0.066 m stroke at
            // dx = 0.02 m) and everything else moved with it: 2 m of flat bed before the 1:19.85 toe, as in the
            // scene; 0.28 m and the 8.4 m of water are whole numbers of every default spacing.
            SweepCase::Beach => (
                "beach_runup_nonbreaking.toml",
                s(&[
                    "tank.length_m=8.68",
                    "paddle.x_rest_m=0.28",
                    "fluid.0.x_m=0.28",
                    "fluid.0.width_m=8.4",
                    "beach.x_toe_m=2.28",
                    "probes=[{name=\"runup\",kind=\"runup\"}]",
                ]),
            ),
        }
    }
    /// Default spacings (m): four, the particle count spanning 8× or more, each dividing the case's extents (a
    /// block that is not a whole number of spacings leaves a sliver at a wall).
    pub fn default_dx(self) -> Vec<f64> {
        match self {
            SweepCase::DamBreak => vec![0.01, 0.005, 0.0025, 0.00125],
            SweepCase::Solitary => vec![0.02, 0.0125, 0.01, 0.00625],
            SweepCase::Regular => vec![0.05, 0.035, 0.025, 0.0175],
            SweepCase::Beach => vec![0.02, 0.014, 0.01, 0.007],
        }
    }
    /// Run the case on `scene` and return its error and the time steps it took.
    pub fn error(self, scene: &Scene, reference_dir: &Path) -> Result<(f64, u64), CaseError> {
        Ok(match self {
            SweepCase::DamBreak => {
                let r = cases::dam_break(scene, reference_dir)?;
                (r.error, r.steps)
            }
            SweepCase::Solitary => {
                let r = cases::solitary(scene, 4.0)?;
                (r.celerity_error.abs().max(r.height_loss.abs()), r.steps)
            }
            SweepCase::Regular => {
                let r = cases::regular(scene, (7.0, 10.0), (7.0, 10.0))?;
                (r.height_error.abs(), r.steps)
            }
            SweepCase::Beach => {
                let r = cases::beach(scene, reference_dir)?;
                (r.runup_error.abs(), r.steps)
            }
        })
    }
}

/// One point of a sweep.
#[derive(Clone, Debug, Serialize)]
pub struct Point {
    pub case: &'static str,
    pub variant: &'static str,
    pub dx_m: f64,
    /// The length resolution is counted in ([`crate::studies::accuracy::resolution_scale`]) and particles per it
    /// (e.g. H/dx), so that `run --target-error` can carry a point to another scene.
    pub scale: &'static str,
    pub per_scale: f64,
    pub particles: usize,
    pub wall_s: f64,
    /// Time steps the run took (a cost that does not depend on the machine); none when the run failed.
    pub steps: Option<u64>,
    /// The case's error (relative); NaN when the run failed.
    pub error: f64,
    /// "ok", or the typed failure the core reported.
    pub status: String,
    /// On the Pareto front of (wall time, error) among the points that ran.
    pub pareto: bool,
    /// Where it ran: `local`, or the id of the `sphflume worker` that ran it.
    pub worker: String,
}

/// Run one point: the case's scene at `dx` with `variant`, in the current rayon pool.
pub fn run_point(
    case: SweepCase,
    scenes_dir: &Path,
    reference_dir: &Path,
    dx: f64,
    variant_name: &str,
) -> Result<Point, String> {
    let (file, sets) = case.scene();
    let path = scenes_dir.join(file);
    let text = std::fs::read_to_string(&path).map_err(|source| {
        crate::scene::SceneError::Read {
            file: path.clone(),
            source,
        }
        .to_string()
    })?;
    point_from_text(case, &path, &text, &sets, reference_dir, dx, variant_name)
}

/// [`run_point`] of a scene already read: `path` names it (and is where files it refers to are looked for),
/// `case_sets` are the case's overrides. The one code path of a point, local or on a `sphflume worker`.
pub fn point_from_text(
    case: SweepCase,
    path: &Path,
    text: &str,
    case_sets: &[String],
    reference_dir: &Path,
    dx: f64,
    variant_name: &str,
) -> Result<Point, String> {
    let mut sets = case_sets.to_vec();
    sets.push(format!("sph.dx_m={dx}"));
    let base = Scene::from_text(path, text, &sets).map_err(|e| e.to_string())?;
    let v = variant(
        variant_name,
        dx,
        base.params.c0_m_s,
        base.params.h_m / base.params.dx_m,
    )
    .ok_or_else(|| {
        format!(
            "unknown variant {variant_name:?}; known: {}",
            VARIANTS.join(", ")
        )
    })?;
    sets.extend(v.sets.iter().cloned());
    let (scale, length) = crate::studies::accuracy::resolution_scale(&base);
    // A variant this case's scene refuses is a row of the sweep (its reason in `status`), not the sweep's end.
    let scene = match Scene::from_text(path, text, &sets) {
        Ok(s) => s,
        Err(e) => {
            return Ok(Point {
                case: case.name(),
                variant: v.name,
                dx_m: dx,
                scale,
                per_scale: length / dx,
                particles: 0,
                wall_s: 0.0,
                steps: None,
                error: f64::NAN,
                status: format!("refused: {e}"),
                pareto: false,
                worker: "local".into(),
            })
        }
    };
    let particles = crate::sph::Particles::layout(&scene.geometry, &scene.params).len();
    let t0 = Instant::now();
    let r = case.error(&scene, reference_dir);
    let wall_s = t0.elapsed().as_secs_f64();
    let (error, steps, status) = match r {
        Ok((e, steps)) => (e, Some(steps), "ok".to_string()),
        Err(CaseError::Sim(e)) => (f64::NAN, None, e.to_string()),
        Err(e) => return Err(e.to_string()),
    };
    Ok(Point {
        case: case.name(),
        variant: v.name,
        dx_m: dx,
        scale,
        per_scale: length / dx,
        particles,
        wall_s,
        steps,
        error,
        status,
        pareto: false,
        worker: "local".into(),
    })
}

/// Mark the points no other point beats in both wall time and error.
pub fn mark_pareto(points: &mut [Point]) {
    let ok: Vec<(f64, f64)> = points.iter().map(|p| (p.wall_s, p.error)).collect();
    for (i, p) in points.iter_mut().enumerate() {
        p.pareto = p.error.is_finite()
            && !ok.iter().enumerate().any(|(j, &(w, e))| {
                j != i
                    && e.is_finite()
                    && w <= p.wall_s
                    && e <= p.error
                    && (w < p.wall_s || e < p.error)
            });
    }
}

/// `sweep.csv`: one row per point.
pub fn csv(points: &[Point]) -> String {
    let mut s = String::from(
        "case,variant,dx_m,scale,per_scale,particles,wall_s,steps,error,pareto,status,worker\n",
    );
    for p in points {
        s += &format!(
            "{},{},{},{},{},{},{:.3},{},{},{},\"{}\",{}\n",
            p.case,
            p.variant,
            p.dx_m,
            p.scale,
            p.per_scale,
            p.particles,
            p.wall_s,
            p.steps.map_or(String::new(), |n| n.to_string()),
            p.error,
            p.pareto,
            p.status.replace('"', "'"),
            p.worker
        );
    }
    s
}

const COLOURS: &[(u8, u8, u8)] = &[
    (31, 119, 180),
    (255, 127, 14),
    (44, 160, 44),
    (214, 39, 40),
    (148, 103, 189),
    (140, 86, 75),
    (227, 119, 194),
];

/// Error against wall time, log–log, one colour per variant (points joined by resolution), the Pareto front
/// as a black line; failed runs are listed in the caption's corner, not drawn.
pub fn chart(points: &[Point], title: &str, out: &Path) -> Result<(), String> {
    use plotters::prelude::*;
    let e = |e: &dyn std::fmt::Display| format!("chart {}: {e}", out.display());
    let ok: Vec<&Point> = points
        .iter()
        .filter(|p| p.error.is_finite() && p.error > 0.0)
        .collect();
    if ok.is_empty() {
        return Err(format!("chart {}: no point ran", out.display()));
    }
    let (w0, w1) = ok.iter().fold((f64::MAX, f64::MIN), |(a, b), p| {
        (a.min(p.wall_s), b.max(p.wall_s))
    });
    let (e0, e1) = ok.iter().fold((f64::MAX, f64::MIN), |(a, b), p| {
        (a.min(p.error), b.max(p.error))
    });
    let (w0, w1) = (
        10f64.powf(w0.max(1e-3).log10().floor()),
        10f64.powf(w1.max(1e-3).log10().ceil()),
    );
    let (e0, e1) = (
        10f64.powf(e0.log10().floor()),
        10f64.powf(e1.log10().ceil()),
    );
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|x| e(&x))?;
    }
    let root = SVGBackend::new(out, (900, 640)).into_drawing_area();
    root.fill(&WHITE).map_err(|x| e(&x))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 18))
        .margin(16)
        .x_label_area_size(48)
        .y_label_area_size(72)
        .build_cartesian_2d((w0..w1).log_scale(), (e0..e1).log_scale())
        .map_err(|x| e(&x))?;
    chart
        .configure_mesh()
        .x_desc("wall time (s)")
        .y_desc("error (relative)")
        .x_label_formatter(&|v| format!("{v:.0e}"))
        .y_label_formatter(&|v| format!("{v:.0e}"))
        .draw()
        .map_err(|x| e(&x))?;
    for (k, name) in VARIANTS.iter().enumerate() {
        let mut pts: Vec<(f64, f64)> = ok
            .iter()
            .filter(|p| p.variant == *name)
            .map(|p| (p.wall_s, p.error))
            .collect();
        if pts.is_empty() {
            continue;
        }
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        let (r, g, b) = COLOURS[k % COLOURS.len()];
        let colour = RGBColor(r, g, b);
        chart
            .draw_series(LineSeries::new(pts.clone(), colour.stroke_width(1)))
            .map_err(|x| e(&x))?
            .label(*name)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
            });
        chart
            .draw_series(pts.iter().map(|&p| Circle::new(p, 4, colour.filled())))
            .map_err(|x| e(&x))?;
    }
    let mut front: Vec<(f64, f64)> = ok
        .iter()
        .filter(|p| p.pareto)
        .map(|p| (p.wall_s, p.error))
        .collect();
    front.sort_by(|a, b| a.0.total_cmp(&b.0));
    chart
        .draw_series(LineSeries::new(front.clone(), BLACK.stroke_width(2)))
        .map_err(|x| e(&x))?
        .label("Pareto front")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(2)));
    chart
        .draw_series(
            front
                .iter()
                .map(|&p| Circle::new(p, 7, BLACK.stroke_width(1))),
        )
        .map_err(|x| e(&x))?;
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(|x| e(&x))?;
    root.present().map_err(|x| e(&x))?;
    Ok(())
}

/// Where a sweep writes: `DIR/sweep.csv`, `DIR/sweep.json`, `DIR/sweep.svg`.
pub fn outputs(dir: &Path) -> (PathBuf, PathBuf, PathBuf) {
    (
        dir.join("sweep.csv"),
        dir.join("sweep.json"),
        dir.join("sweep.svg"),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(w: f64, e: f64) -> Point {
        Point {
            case: "dam-break",
            variant: "defaults",
            dx_m: 0.01,
            scale: "water column height",
            per_scale: 20.0,
            particles: 1,
            wall_s: w,
            steps: Some(1),
            error: e,
            status: "ok".into(),
            pareto: false,
            worker: "local".into(),
        }
    }

    #[test]
    fn dynamic_boundary_variant_covers_the_scene_kernel_support() {
        let layers = |h_over_dx| {
            variant("dynamic_boundary", 0.02, 25.0, h_over_dx)
                .unwrap()
                .sets[0]
                .clone()
        };
        assert!(layers(1.3).contains("layers=3"), "{}", layers(1.3));
        assert!(layers(2.0).contains("layers=4"), "{}", layers(2.0));
        assert!(layers(2.2).contains("layers=5"), "{}", layers(2.2));
    }

    #[test]
    fn pareto_front_keeps_only_unbeaten_points() {
        let mut pts = vec![
            p(1.0, 0.1),
            p(2.0, 0.05),
            p(3.0, 0.08),
            p(4.0, 0.01),
            p(0.5, f64::NAN),
        ];
        mark_pareto(&mut pts);
        let front: Vec<bool> = pts.iter().map(|p| p.pareto).collect();
        assert_eq!(front, vec![true, true, false, true, false]);
    }

    #[test]
    fn every_default_spacing_of_every_case_is_a_valid_scene() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenes");
        for name in CASES {
            let case = SweepCase::parse(name).unwrap();
            let (file, sets) = case.scene();
            for dx in case.default_dx() {
                let mut sets = sets.clone();
                sets.push(format!("sph.dx_m={dx}"));
                Scene::load(&dir.join(file), &sets)
                    .unwrap_or_else(|e| panic!("{name} at {dx}: {e}"));
            }
        }
    }

    #[test]
    fn every_variant_resolves_to_a_valid_scene() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/scenes");
        for name in VARIANTS {
            let (file, mut sets) = SweepCase::DamBreak.scene();
            sets.extend(variant(name, 0.005, 19.8, 1.3).unwrap().sets);
            Scene::load(&dir.join(file), &sets).unwrap_or_else(|e| panic!("{name}: {e}"));
        }
        assert!(variant("nonsense", 0.005, 19.8, 1.3).is_none());
    }
}

/// What `sphflume sweep` was asked.
pub struct SweepArgs {
    pub case: String,
    pub dx: Option<Vec<f64>>,
    pub variants: Option<Vec<String>>,
    pub out: PathBuf,
    pub scenes_dir: PathBuf,
    pub reference_dir: PathBuf,
}

/// Runs a sweep's points: [`Local`] in this process, or spread over `sphflume worker`s (`bus::workers`).
/// `run` gets `(dx, variant)` pairs and returns their points in the same order (or the first error, as a local
/// run would), calling `done` for each point as it completes.
pub trait Runner {
    fn run(
        &mut self,
        case: SweepCase,
        a: &SweepArgs,
        jobs: &[(f64, String)],
        done: &mut dyn FnMut(&Point),
    ) -> Result<Vec<Point>, String>;
}

/// Every point here, one after another, in the current rayon pool.
pub struct Local;

impl Runner for Local {
    fn run(
        &mut self,
        case: SweepCase,
        a: &SweepArgs,
        jobs: &[(f64, String)],
        done: &mut dyn FnMut(&Point),
    ) -> Result<Vec<Point>, String> {
        let mut points = vec![];
        for (dx, v) in jobs {
            let p = run_point(case, &a.scenes_dir, &a.reference_dir, *dx, v)?;
            done(&p);
            points.push(p);
        }
        Ok(points)
    }
}

/// The line `sphflume sweep` prints for a point.
pub fn point_line(p: &Point) -> String {
    format!(
        "{} {:<22} dx = {:<8} {:>7} particles {:>9.2} s  error {:.4}  {}{}",
        p.case,
        p.variant,
        p.dx_m,
        p.particles,
        p.wall_s,
        p.error,
        p.status,
        if p.worker == "local" {
            String::new()
        } else {
            format!("  (worker {})", p.worker)
        }
    )
}

/// Run a sweep, printing a line per point, and write its CSV, JSON and chart. Every resolution runs with the
/// defaults; the variants run at every resolution too.
pub fn sweep_cli(a: &SweepArgs, say: impl FnMut(&str)) -> Result<Vec<Point>, String> {
    sweep_cli_with(a, &mut Local, say)
}

/// Mark the Pareto front of `points` and write them as `sweep.csv`, `sweep.json` and `sweep.svg` in `out`.
fn write_outputs(
    case: SweepCase,
    points: &mut [Point],
    out: &Path,
) -> Result<(PathBuf, PathBuf, PathBuf), String> {
    mark_pareto(points);
    let (csv_path, json_path, svg_path) = outputs(out);
    crate::run::write_atomic(&csv_path, csv(points).as_bytes()).map_err(|e| e.to_string())?;
    crate::run::write_atomic(
        &json_path,
        &serde_json::to_vec_pretty(points).expect("points serialise"),
    )
    .map_err(|e| e.to_string())?;
    let title = format!(
        "{}: {} against wall time ({} threads)",
        case.name(),
        case.metric(),
        rayon::current_num_threads()
    );
    chart(points, &title, &svg_path)?;
    Ok((csv_path, json_path, svg_path))
}

/// [`sweep_cli`] with its points run by `runner`.
pub fn sweep_cli_with(
    a: &SweepArgs,
    runner: &mut dyn Runner,
    mut say: impl FnMut(&str),
) -> Result<Vec<Point>, String> {
    let case = SweepCase::parse(&a.case)
        .ok_or_else(|| format!("unknown case {:?}; known: {}", a.case, CASES.join(", ")))?;
    let dxs = a.dx.clone().unwrap_or_else(|| case.default_dx());
    if dxs.is_empty() || dxs.iter().any(|d| !(d.is_finite() && *d > 0.0)) {
        return Err("--dx: spacings must be positive".into());
    }
    let variants: Vec<String> = a
        .variants
        .clone()
        .unwrap_or_else(|| VARIANTS.iter().map(|s| s.to_string()).collect());
    for v in &variants {
        if !VARIANTS.contains(&v.as_str()) {
            return Err(format!(
                "--variants: unknown {v:?}; known: {}",
                VARIANTS.join(", ")
            ));
        }
    }
    std::fs::create_dir_all(&a.out).map_err(|e| format!("{}: {e}", a.out.display()))?;
    let jobs: Vec<(f64, String)> = variants
        .iter()
        .flat_map(|v| dxs.iter().map(move |&dx| (dx, v.clone())))
        .collect();
    // The outputs are rewritten after every point, so a long sweep stopped part-way keeps what it measured.
    let mut so_far: Vec<Point> = vec![];
    let mut points = runner.run(case, a, &jobs, &mut |p| {
        say(&point_line(p));
        so_far.push(p.clone());
        let _ = write_outputs(case, &mut so_far, &a.out);
    })?;
    let (csv_path, json_path, svg_path) = write_outputs(case, &mut points, &a.out)?;
    say(&format!(
        "wrote {}, {}, {}",
        csv_path.display(),
        json_path.display(),
        svg_path.display()
    ));
    Ok(points)
}
