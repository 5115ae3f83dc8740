//! The blow-up checks after each step, and the error that names the first offending particle.

use super::Flume;
use crate::sph::error::{FailureKind, SimError, Stage};
use rayon::prelude::*;

impl Flume {
    pub(super) fn error(
        &self,
        stage: Stage,
        index: Option<usize>,
        failure: FailureKind,
    ) -> SimError {
        SimError {
            time_s: self.time_s,
            step: self.stats.steps,
            stage,
            particle: index.and_then(|i| self.ps.id.get(i).copied()),
            failure,
        }
    }

    /// First offending particle (lowest index, so the report does not depend on threads), and the top speed.
    pub(super) fn check(&mut self) -> Result<(), SimError> {
        let ps = &self.ps;
        let nb = ps.n_boundary;
        let [x0, x1, y0, y1] = self.domain;
        let rho0 = self.params.rho0_kg_m3;
        let (lo, hi) = (
            self.params.density_bounds[0] * rho0,
            self.params.density_bounds[1] * rho0,
        );
        let bad = |i: usize| -> Option<FailureKind> {
            let rho = ps.rho[i];
            if !rho.is_finite() {
                return Some(FailureKind::NonFinite {
                    quantity: "density".into(),
                });
            }
            if i >= nb {
                if !(ps.x[i].is_finite() && ps.y[i].is_finite()) {
                    return Some(FailureKind::NonFinite {
                        quantity: "position".into(),
                    });
                }
                if !(ps.vx[i].is_finite() && ps.vy[i].is_finite()) {
                    return Some(FailureKind::NonFinite {
                        quantity: "velocity".into(),
                    });
                }
                if ps.x[i] < x0 || ps.x[i] > x1 || ps.y[i] < y0 || ps.y[i] > y1 {
                    return Some(FailureKind::LeftDomain {
                        x_m: ps.x[i],
                        y_m: ps.y[i],
                    });
                }
            }
            if rho < lo || rho > hi {
                return Some(FailureKind::DensityOutOfBounds {
                    rho_kg_m3: rho,
                    low_kg_m3: lo,
                    high_kg_m3: hi,
                });
            }
            None
        };
        // One pass over the fluid: the lowest bad index (a deterministic choice) and the top speed; then the
        // few evolving boundary particles.
        let (first_bad, v2max) = (nb..ps.len())
            .into_par_iter()
            .with_min_len(4096)
            .fold(
                || (usize::MAX, 0.0f64),
                |(first, v2), i| {
                    let first = if first == usize::MAX && bad(i).is_some() {
                        i
                    } else {
                        first
                    };
                    (first, v2.max(ps.vx[i] * ps.vx[i] + ps.vy[i] * ps.vy[i]))
                },
            )
            .reduce(|| (usize::MAX, 0.0), |a, b| (a.0.min(b.0), a.1.max(b.1)));
        let first_bad = (0..ps.n_evolving)
            .find(|&i| bad(i).is_some())
            .unwrap_or(first_bad);
        if first_bad != usize::MAX {
            let f = bad(first_bad).expect("found bad above");
            return Err(self.error(Stage::Check, Some(first_bad), f));
        }
        self.max_speed = v2max.sqrt();
        Ok(())
    }
}
