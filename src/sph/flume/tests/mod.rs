//! The flume's tests, by the stage they exercise, and the scenes and comparisons they share.

use super::Flume;
use crate::scene::Scene;
use std::path::Path;

mod boundary;
mod check;
mod integrate;
mod neighbours;
mod riemann;
mod sensors;
mod splash;
mod state;
mod step;
mod wall_shear;

/// A 1 m × 0.3 m tank at dx = 0.01 m with water `depth` deep from `x0` to the end, plus `extra` TOML.
pub(super) fn tank_scene(x0: f64, depth: f64, extra: &str) -> Scene {
    let text = format!(
        "[run]\nend_time_s = 0.3\n[sph]\ndx_m = 0.01\n[tank]\nlength_m = 1.0\nheight_m = 0.3\n\
         [[fluid]]\nx_m = {x0}\nwidth_m = {}\nheight_m = {depth}\n{extra}",
        1.0 - x0
    );
    Scene::from_text(Path::new("tank.toml"), &text, &[]).unwrap_or_else(|e| panic!("{e}"))
}

/// A 0.1 m × 0.2 m column in a 0.4 m × 0.3 m tank at dx = 0.01 m: the scene after a `[run]` section.
pub(super) const SMALL_DAM_BREAK: &str =
    "[sph]\ndx_m = 0.01\n[tank]\nlength_m = 0.4\nheight_m = 0.3\n\
                                          [[fluid]]\nwidth_m = 0.1\nheight_m = 0.2\n";

fn small_dam_break(extra: &[&str]) -> Flume {
    let text = format!("[run]\nend_time_s = 0.1\n{SMALL_DAM_BREAK}");
    let sets: Vec<String> = extra.iter().map(|s| s.to_string()).collect();
    Scene::from_text(Path::new("t.toml"), &text, &sets)
        .unwrap()
        .flume()
}

pub(super) fn fluid_index_of_id(f: &Flume, id: u32) -> usize {
    (f.ps.n_boundary..f.ps.len())
        .find(|&i| f.ps.id[i] == id)
        .unwrap()
}

/// `f` run on a pool of `threads` threads: for the tests that results do not depend on the thread count.
fn on_threads<R: Send>(threads: usize, f: impl FnOnce() -> R + Send) -> R {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(f)
}

fn same_bits(a: &Flume, b: &Flume) {
    assert_eq!(a.time().to_bits(), b.time().to_bits());
    let ((u, u_id), (v, v_id)) = (a.ps.fields().into_parts(), b.ps.fields().into_parts());
    for (k, (u, v)) in u.into_iter().zip(v).enumerate() {
        assert!(
            u.iter()
                .zip(v.iter())
                .all(|(p, q)| p.to_bits() == q.to_bits()),
            "field {k} of the particles (x, y, vx, vy, rho, p) differs"
        );
    }
    assert_eq!(u_id, v_id);
    assert_eq!(a.stats(), b.stats());
}
