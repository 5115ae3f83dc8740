//! A target accuracy instead of a particle spacing: `sphflume run SCENE --target-error E --sweep FILE` picks the
//! coarsest resolution whose error on a sweep (`sphflume sweep`, its `sweep.json`) meets E.
//!
//! Resolution is carried from the sweep's case to the scene as particles per length scale, the scale that sets
//! the error of that kind of case: the wave height H for a wave scene (the seed's measure, H/dx), the height of
//! the water column for a dam break. So a sweep of the seed's regular waves at H = 0.1 m picks dx = H/n for a
//! scene with H = 0.05 m too; the transfer assumes the scene is of the same kind as the swept case, and refuses
//! when the scales differ.

use crate::scene::Scene;
use crate::sph::paddle::PaddleMotion;
use serde::Deserialize;
use std::path::Path;

/// The names of the lengths resolution is counted in.
pub const SCALES: [&str; 3] = [
    "wave height H",
    "still water depth d",
    "water column height",
];

/// The length a scene's resolution is counted in: its name (one of [`SCALES`]) and value (m).
pub fn resolution_scale(scene: &Scene) -> (&'static str, f64) {
    let [height, depth, column] = SCALES;
    match &scene.paddle_motion {
        PaddleMotion::SolitaryGoring1978 { wave_height_m, .. }
        | PaddleMotion::RegularBiesel { wave_height_m, .. } => (height, *wave_height_m),
        PaddleMotion::Spectrum {
            significant_height_m,
            ..
        } => (height, *significant_height_m),
        // Cycles, time series and external commands name no wave height: count in the still depth.
        PaddleMotion::IrregularCycles { .. }
        | PaddleMotion::TimeSeries { .. }
        | PaddleMotion::External { .. } => (depth, scene.geometry.still_level_m()),
        PaddleMotion::Still => (
            column,
            scene
                .geometry
                .fluid
                .first()
                .map(|b| b.height_m)
                .unwrap_or(0.0),
        ),
    }
}

/// One row of a `sweep.json`, as far as the choice needs it.
#[derive(Debug, Deserialize)]
struct Row {
    case: String,
    variant: String,
    dx_m: f64,
    /// Null when the run failed (JSON has no NaN).
    error: Option<f64>,
    status: String,
    #[serde(default)]
    scale: Option<String>,
    #[serde(default)]
    per_scale: Option<f64>,
}

/// What `--target-error` picked.
#[derive(Clone, Debug, PartialEq)]
pub struct Choice {
    pub dx_m: f64,
    /// Particles per length scale of the chosen sweep point, and the scale's name.
    pub per_scale: f64,
    pub scale: String,
    /// The sweep point's error and the case it was measured on.
    pub error: f64,
    pub case: String,
    pub sweep_dx_m: f64,
}

/// The coarsest resolution of the sweep's `variant` points that ran and met `target` (relative error), carried
/// to `scene` as particles per its length scale.
pub fn choose(sweep: &Path, variant: &str, target: f64, scene: &Scene) -> Result<Choice, String> {
    let name = sweep.display();
    if !(target.is_finite() && target > 0.0) {
        return Err(format!(
            "--target-error: {target} is not a positive relative error (e.g. 0.05 for 5 %)"
        ));
    }
    let text = std::fs::read(sweep).map_err(|e| format!("{name}: {e}"))?;
    let rows: Vec<Row> = serde_json::from_slice(&text)
        .map_err(|e| format!("{name}: not a sweep.json of `sphflume sweep`: {e}"))?;
    let (scale, length) = resolution_scale(scene);
    if !(length > 0.0) {
        return Err(format!(
            "{}: the scene's {scale} is {length} m; no resolution can be counted in it",
            scene.source.display()
        ));
    }
    let mut candidates = vec![];
    for (i, r) in rows.iter().enumerate() {
        if r.variant != variant || r.status != "ok" {
            continue;
        }
        let (Some(s), Some(n)) = (&r.scale, r.per_scale) else {
            return Err(format!(
                "{name}: point {i} has no `scale`/`per_scale` (written by an older sphflume): run the sweep again"
            ));
        };
        if s != scale {
            return Err(format!(
                "{name}: the sweep of {} counts resolution in {s}, but {} is a scene counted in {scale}; use a sweep of the same kind of case",
                r.case,
                scene.source.display()
            ));
        }
        if let Some(e) = r.error.filter(|e| e.is_finite()) {
            candidates.push((n, e, r));
        }
    }
    if candidates.is_empty() {
        return Err(format!(
            "{name}: no point of variant {variant:?} ran to the end; nothing to choose from"
        ));
    }
    let best = candidates
        .iter()
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .expect("not empty");
    let Some((n, e, r)) = candidates
        .iter()
        .filter(|c| c.1 <= target)
        .min_by(|a, b| a.0.total_cmp(&b.0))
    else {
        return Err(format!(
            "--target-error {target}: no resolution of the sweep meets it; the best of variant {variant:?} is {:.4} at {} particles per {scale} (dx = {} m in {}); run a finer sweep",
            best.1, best.0, best.2.dx_m, best.2.case
        ));
    };
    Ok(Choice {
        dx_m: length / n,
        per_scale: *n,
        scale: scale.to_string(),
        error: *e,
        case: r.case.clone(),
        sweep_dx_m: r.dx_m,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene(sets: &[&str]) -> Scene {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        Scene::load(&root.join("examples/scenes/solitary_zheng2012.toml"), &sets).unwrap()
    }

    /// A throwaway sweep file in the temporary directory, removed when dropped.
    struct TempJson(std::path::PathBuf);
    impl Drop for TempJson {
        fn drop(&mut self) {
            let _ = std::fs::remove_file(&self.0);
        }
    }
    fn sweep(text: &str) -> TempJson {
        static N: std::sync::atomic::AtomicU32 = std::sync::atomic::AtomicU32::new(0);
        let k = N.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let p =
            std::env::temp_dir().join(format!("sphflume-accuracy-{}-{k}.json", std::process::id()));
        std::fs::write(&p, text).unwrap();
        TempJson(p)
    }

    const ROWS: &str = r#"[
      {"case":"solitary","variant":"defaults","dx_m":0.02,"particles":1,"wall_s":1,"error":0.09,"status":"ok","pareto":true,"scale":"wave height H","per_scale":0.9},
      {"case":"solitary","variant":"defaults","dx_m":0.01,"particles":1,"wall_s":2,"error":0.02,"status":"ok","pareto":true,"scale":"wave height H","per_scale":1.8},
      {"case":"solitary","variant":"defaults","dx_m":0.005,"particles":1,"wall_s":4,"error":0.004,"status":"ok","pareto":true,"scale":"wave height H","per_scale":3.6},
      {"case":"solitary","variant":"cubic_spline","dx_m":0.02,"particles":1,"wall_s":1,"error":0.001,"status":"ok","pareto":true,"scale":"wave height H","per_scale":0.9},
      {"case":"solitary","variant":"defaults","dx_m":0.04,"particles":1,"wall_s":1,"error":null,"status":"blew up","pareto":false,"scale":"wave height H","per_scale":0.45}
    ]"#;

    #[test]
    fn picks_the_coarsest_point_of_the_variant_that_meets_the_target_and_scales_it() {
        let f = sweep(ROWS);
        // The scene's H = 0.018 m; at H = 0.036 m the same particles per H give twice the spacing.
        let c = choose(&f.0, "defaults", 0.03, &scene(&[])).unwrap();
        assert_eq!((c.per_scale, c.sweep_dx_m, c.error), (1.8, 0.01, 0.02));
        assert!((c.dx_m - 0.018 / 1.8).abs() < 1e-15);
        let big = scene(&["paddle.motion.wave_height_m=0.036"]);
        let c2 = choose(&f.0, "defaults", 0.03, &big).unwrap();
        assert!((c2.dx_m - 2.0 * c.dx_m).abs() < 1e-15);
        // Tighter target → finer; another variant has its own points.
        assert_eq!(
            choose(&f.0, "defaults", 0.01, &scene(&[]))
                .unwrap()
                .per_scale,
            3.6
        );
        assert_eq!(
            choose(&f.0, "cubic_spline", 0.01, &scene(&[]))
                .unwrap()
                .per_scale,
            0.9
        );
    }

    #[test]
    fn an_unmet_target_or_a_foreign_sweep_is_refused_with_a_reason() {
        let f = sweep(ROWS);
        let e = choose(&f.0, "defaults", 0.001, &scene(&[])).unwrap_err();
        assert!(e.contains("no resolution") && e.contains("0.0040"), "{e}");
        assert!(choose(&f.0, "defaults", -1.0, &scene(&[])).is_err());
        assert!(choose(&f.0, "defaults", f64::NAN, &scene(&[])).is_err());
        let dam = r#"[{"case":"dam-break","variant":"defaults","dx_m":0.01,"error":0.01,"status":"ok","scale":"water column height","per_scale":20}]"#;
        let g = sweep(dam);
        let e = choose(&g.0, "defaults", 0.05, &scene(&[])).unwrap_err();
        assert!(e.contains("same kind"), "{e}");
        let old = sweep(
            r#"[{"case":"dam-break","variant":"defaults","dx_m":0.01,"error":0.01,"status":"ok"}]"#,
        );
        assert!(choose(&old.0, "defaults", 0.05, &scene(&[]))
            .unwrap_err()
            .contains("again"));
        let junk = sweep("{not json");
        assert!(choose(&junk.0, "defaults", 0.05, &scene(&[]))
            .unwrap_err()
            .contains("not a sweep.json"));
        assert!(choose(
            Path::new("/nonexistent/sweep.json"),
            "defaults",
            0.05,
            &scene(&[])
        )
        .is_err());
    }
}
