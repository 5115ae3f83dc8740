//! One worker request carried out: parsed, its files written to a temporary directory under names checked to stay
//! inside it, then run as `sphflume run` runs a scene or as `sphflume sweep` evaluates a point.

use crate::record::{relative_name, TempDir};
use crate::run::RunError;
use crate::scene::Scene;
use crate::studies::sweep::{point_from_text, SweepCase};
use crate::wire::{parse_work_request, PointResult, WorkReply, WorkRequest};
use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;

/// What a worker has done so far.
#[derive(Default)]
pub(super) struct Counters {
    pub(super) served: AtomicU64,
    pub(super) refused: AtomicU64,
}

/// What the run thread holds: the worker's id, its reference data and thread pool, and its counters.
pub(super) struct Serving {
    pub(super) id: String,
    pub(super) reference_dir: Option<PathBuf>,
    pub(super) pool: rayon::ThreadPool,
    pub(super) counters: Arc<Counters>,
    pub(super) requests: AtomicU64,
}

impl Serving {
    /// Run one request: the reply and what was run, or the request's id and why it was refused.
    pub(super) fn handle(&self, payload: &[u8]) -> Result<(WorkReply, String), (String, String)> {
        let req = parse_work_request(payload).map_err(|e| (String::new(), e))?;
        let id = req.id.clone();
        self.run(req).map_err(|e| (id, e))
    }

    fn run(&self, req: WorkRequest) -> Result<(WorkReply, String), String> {
        if req.scene_name.contains('/') || req.scene_name.contains('\\') {
            return Err(format!(
                "scene_name {:?}: a file name, without directories",
                req.scene_name
            ));
        }
        relative_name(&req.scene_name).map_err(|e| format!("scene_name: {e}"))?;
        let n = self.requests.fetch_add(1, Ordering::AcqRel);
        let dir = std::env::temp_dir().join(format!(
            "sphflume-worker-{}-{}-{n}",
            self.id,
            std::process::id()
        ));
        let files: Vec<(&str, &[u8])> = req
            .files
            .iter()
            .map(|(n, t)| (n.as_str(), t.as_bytes()))
            .collect();
        let dir = TempDir::with_files(dir, &files)?;
        // Error messages name the scene as the sender did, not the worker's temporary copy.
        let path = dir.0.join(&req.scene_name);
        let unpath = |s: String| s.replace(&format!("{}/", dir.0.display()), "");
        let mut reply = WorkReply {
            schema: Default::default(),
            id: req.id.clone(),
            worker: self.id.clone(),
            ok: true,
            error: None,
            busy: false,
            served: 0,
            refused: self.counters.refused.load(Ordering::Acquire),
            point: None,
            summary: None,
            series_csv: None,
        };
        let what;
        if let Some(spec) = &req.point {
            let case = SweepCase::parse(&spec.case).ok_or_else(|| {
                format!(
                    "point.case {:?}: known cases are {}",
                    spec.case,
                    crate::studies::sweep::CASES.join(", ")
                )
            })?;
            let p = self
                .pool
                .install(|| {
                    point_from_text(
                        case,
                        &path,
                        &req.scene_text,
                        &req.overrides,
                        self.reference_dir.as_deref(),
                        spec.dx_m,
                        &spec.variant,
                    )
                })
                .map_err(unpath)?;
            what = format!("{} {} dx = {}", p.case, p.variant, p.dx_m);
            reply.point = Some(PointResult {
                case: p.case.to_string(),
                variant: p.variant.to_string(),
                dx_m: p.dx_m,
                scale: p.scale.to_string(),
                per_scale: p.per_scale,
                particles: p.particles as u64,
                wall_s: p.wall_s,
                steps: p.steps,
                error: p.error.is_finite().then_some(p.error),
                status: p.status,
            });
        } else {
            let scene = Scene::from_text(&path, &req.scene_text, &req.overrides)
                .map_err(|e| unpath(e.to_string()))?;
            let out = dir.0.join("out");
            let r = self
                .pool
                .install(|| crate::run::run_scene(&scene, &out, false));
            what = format!("{} to t = {} s", req.scene_name, scene.end_time_s);
            match r {
                Ok(_) => {
                    let read = |name: &str| {
                        std::fs::read_to_string(out.join(name)).map_err(|e| format!("{name}: {e}"))
                    };
                    let mut summary: serde_json::Value =
                        serde_json::from_str(&read("summary.json")?)
                            .map_err(|e| format!("summary.json: {e}"))?;
                    summary["scene"] = serde_json::Value::String(req.scene_name.clone());
                    reply.summary = Some(summary);
                    reply.series_csv = Some(read("series.csv")?);
                }
                Err(RunError::Sim(e)) => {
                    // A blow-up is a result, not a bad request: the reply says so, with the rows before it.
                    reply.ok = false;
                    reply.error = Some(e.to_string());
                    reply.series_csv = std::fs::read_to_string(out.join("series.csv.partial")).ok();
                }
                Err(e) => return Err(unpath(e.to_string())),
            }
        }
        reply.served = self.counters.served.fetch_add(1, Ordering::AcqRel) + 1;
        Ok((reply, what))
    }
}
