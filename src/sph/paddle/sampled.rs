//! The sampled drive: a paddle signal read from a file, joined by cubic Hermite segments, see
//! `PaddleMotion::TimeSeries`.

use super::hermite::{hermite, Knot};
use super::{smoothstep, PaddleDrive, PaddleState};

/// A sampled paddle signal, see [`PaddleMotion::TimeSeries`](super::PaddleMotion::TimeSeries).
#[derive(Clone, Debug)]
pub struct Sampled {
    knots: Vec<Knot>,
    /// Ramp-in time (s; 0 for a signal that starts at rest) and brake time after the last row (s).
    ramp: f64,
    brake: f64,
}

impl Sampled {
    /// From rows `[t, x, u]` (u NaN where the file gave none), in increasing time. Velocities missing are centred
    /// differences (one-sided at the ends).
    pub fn new(rows: &[[f64; 3]], ramp_s: f64, brake_s: f64) -> Sampled {
        let n = rows.len();
        let knots = (0..n)
            .map(|i| {
                let [t, x, u] = rows[i];
                let u = if u.is_nan() {
                    let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
                    if a == b {
                        0.0
                    } else {
                        (rows[b][1] - rows[a][1]) / (rows[b][0] - rows[a][0])
                    }
                } else {
                    u
                };
                Knot { t, x, u }
            })
            .collect();
        Sampled {
            knots,
            ramp: ramp_s,
            brake: brake_s,
        }
    }
}

impl PaddleDrive for Sampled {
    fn at(&self, t_s: f64) -> PaddleState {
        let first = self.knots[0];
        let last = *self.knots.last().expect("at least one row");
        let (x, u) = if t_s <= first.t {
            (first.x, 0.0)
        } else if t_s >= last.t {
            // Brake to rest, then hold. The brake's end time takes a 1e-9 s floor here (the command drive's
            // does not); its position is the shared one.
            let end = Knot {
                t: last.t + self.brake.max(1e-9),
                ..last.brake_end(self.brake)
            };
            if t_s < end.t {
                hermite(&last, &end, t_s)
            } else {
                (end.x, 0.0)
            }
        } else {
            let i = self.knots.partition_point(|k| k.t <= t_s);
            hermite(&self.knots[i - 1], &self.knots[i], t_s)
        };
        // Ramp in from rest at t = 0 (the identity when the signal starts at rest and ramp is 0).
        let (s, ds) = smoothstep(t_s.max(0.0), self.ramp);
        if self.ramp <= 0.0 {
            return PaddleState { x_m: x, u_m_s: u };
        }
        PaddleState {
            x_m: s * x,
            u_m_s: ds * x + s * u,
        }
    }
}
