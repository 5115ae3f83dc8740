//! `sphflume sweep --workers`: a sweep's points over the workers found, with local runs for what they do not
//! answer, and each answer checked against what was asked.

use super::client::{AskError, WorkerClient};
use super::request::request_from_text;
use crate::bus::config::NetOptions;
use crate::bus::keys::WorkerKeys;
use crate::studies::sweep::{Local, Point, Runner, SweepArgs, SweepCase, VARIANTS};
use crate::wire::{PointSpec, WorkReply};
use std::collections::VecDeque;
use std::sync::mpsc;
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// `sphflume sweep --workers`: the points over every worker found, one point per worker at a time (each gets
/// the next point when it answers); a point whose worker fails, refuses or times out runs here, and so does
/// every point when no worker is found. Points come back in the order asked, as a local sweep's do.
pub struct Spread {
    /// `--workers`: an id pattern or a key expression (see [`WorkerKeys::discovery`]).
    pub pattern: String,
    pub net: NetOptions,
    /// How long to look for workers.
    pub discover: Duration,
    /// Longest wait for one point.
    pub timeout: Duration,
    /// Where messages go (workers found, fallbacks).
    pub note: Box<dyn FnMut(&str) + Send>,
}

enum Outcome {
    Done(usize, Point),
    Failed(usize, String),
}

impl Runner for Spread {
    fn run(
        &mut self,
        case: SweepCase,
        a: &SweepArgs,
        jobs: &[(f64, String)],
        done: &mut dyn FnMut(&Point),
    ) -> Result<Vec<Point>, String> {
        let key = WorkerKeys::discovery(&self.pattern);
        let found = WorkerClient::connect(&self.net)
            .and_then(|c| Ok((c.discover(&self.pattern, self.discover)?, c)));
        let (ids, client) = match found {
            Ok((ids, c)) if !ids.is_empty() => (ids, c),
            Ok(_) => {
                (self.note)(&format!(
                    "no worker found on {key} within {:?}: running every point here",
                    self.discover
                ));
                return Local.run(case, a, jobs, done);
            }
            Err(e) => {
                (self.note)(&format!("{e}: running every point here"));
                return Local.run(case, a, jobs, done);
            }
        };
        let (file, sets) = case.scene();
        // What a local run would say about a scene that does not load (and the same error).
        let base = match a
            .scenes
            .read(file)
            .map_err(|e| e.to_string())
            .and_then(|(path, text)| request_from_text("", &path, text, &sets, None))
        {
            Ok(r) => r,
            Err(_) => return Local.run(case, a, jobs, done),
        };
        (self.note)(&format!(
            "{} points over {} worker{} ({}); what fails there runs here",
            jobs.len(),
            ids.len(),
            if ids.len() == 1 { "" } else { "s" },
            ids.join(", ")
        ));
        let queue = Mutex::new((0..jobs.len()).collect::<VecDeque<usize>>());
        let mut points: Vec<Option<Point>> = vec![None; jobs.len()];
        let tag = format!(
            "{}-{}",
            std::process::id(),
            std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map(|d| d.as_millis())
                .unwrap_or(0)
        );
        let (timeout, client, queue, base) = (self.timeout, &client, &queue, &base);
        let note = &mut self.note;
        let result = std::thread::scope(|s| -> Result<(), String> {
            let (tx, rx) = mpsc::channel::<Outcome>();
            for id in &ids {
                let (tx, tag) = (tx.clone(), &tag);
                s.spawn(move || {
                    let busy_until = Instant::now() + timeout;
                    loop {
                        let Some(i) = queue.lock().expect("queue").pop_front() else {
                            return;
                        };
                        let (dx, variant) = &jobs[i];
                        let mut req = base.clone();
                        req.id = format!("{tag}-{i}");
                        req.point = Some(PointSpec {
                            case: case.name().into(),
                            dx_m: *dx,
                            variant: variant.clone(),
                        });
                        match client.ask(id, &req, timeout) {
                            Ok(r) => match point_of(case, &r, *dx, variant) {
                                Ok(p) => {
                                    let _ = tx.send(Outcome::Done(i, p));
                                }
                                Err(e) => {
                                    let _ =
                                        tx.send(Outcome::Failed(i, format!("worker {id}: {e}")));
                                    return;
                                }
                            },
                            Err(AskError::Refused(r)) if r.busy && Instant::now() < busy_until => {
                                queue.lock().expect("queue").push_back(i);
                                std::thread::sleep(Duration::from_millis(200));
                            }
                            Err(e) => {
                                // This worker is not used again; the point runs here.
                                let _ = tx.send(Outcome::Failed(i, format!("worker {id}: {e}")));
                                return;
                            }
                        }
                    }
                });
            }
            drop(tx);
            for o in rx {
                let (i, p) = match o {
                    Outcome::Done(i, p) => (i, p),
                    Outcome::Failed(i, why) => {
                        note(&format!("{why}; running the point here"));
                        let (dx, v) = &jobs[i];
                        match crate::studies::sweep::run_point(
                            case,
                            &a.scenes,
                            a.reference_dir.as_deref(),
                            *dx,
                            v,
                        ) {
                            Ok(p) => (i, p),
                            Err(e) => {
                                queue.lock().expect("queue").clear();
                                return Err(e);
                            }
                        }
                    }
                };
                done(&p);
                points[i] = Some(p);
            }
            Ok(())
        });
        result?;
        // Points no worker took (every worker gone): here, in order.
        for (i, slot) in points.iter_mut().enumerate() {
            if slot.is_none() {
                let (dx, v) = &jobs[i];
                let p = crate::studies::sweep::run_point(
                    case,
                    &a.scenes,
                    a.reference_dir.as_deref(),
                    *dx,
                    v,
                )?;
                done(&p);
                *slot = Some(p);
            }
        }
        Ok(points
            .into_iter()
            .map(|p| p.expect("every point ran"))
            .collect())
    }
}

/// The point a worker answered, checked against what was asked.
fn point_of(case: SweepCase, r: &WorkReply, dx: f64, variant: &str) -> Result<Point, String> {
    let p = r.point.as_ref().filter(|_| r.ok).ok_or_else(|| {
        format!(
            "no point in the answer ({})",
            r.error.as_deref().unwrap_or("")
        )
    })?;
    let v = VARIANTS.iter().find(|v| **v == variant).copied();
    if p.case != case.name() || Some(p.variant.as_str()) != v || p.dx_m.to_bits() != dx.to_bits() {
        return Err(format!(
            "answered {} {} dx = {} for {} {variant} dx = {dx}",
            p.case,
            p.variant,
            p.dx_m,
            case.name()
        ));
    }
    let scale = crate::studies::accuracy::SCALES
        .iter()
        .find(|s| **s == p.scale)
        .copied()
        .ok_or_else(|| format!("unknown resolution scale {:?}", p.scale))?;
    Ok(Point {
        case: case.name(),
        variant: v.expect("checked"),
        dx_m: dx,
        scale,
        per_scale: p.per_scale,
        particles: p.particles as usize,
        wall_s: p.wall_s,
        steps: p.steps,
        error: p.error.unwrap_or(f64::NAN),
        status: p.status.clone(),
        pareto: false,
        worker: r.worker.clone(),
    })
}
