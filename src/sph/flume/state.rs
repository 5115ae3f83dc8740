//! Saving and restoring a flume's state, bit for bit: what the FMU's get/set/serialise-state, checkpoints and
//! replay share. A snapshot holds only what the next step reads (particle state, the neighbour list's reference
//! positions, time, counters, the command knots, the leapfrog's carried rates); everything else (cells,
//! neighbour rows, packed pair state) is rebuilt from it deterministically, so a restored flume continues exactly
//! as the original would have. It holds the particles that remain after splashes were removed (`splash`): the
//! count lost is the scene's fluid less the snapshot's, so a snapshot of a run that lost none has the same bytes
//! as before removal existed, and the format is unchanged.

use super::Flume;
use crate::sph::nnps::Points;
use crate::sph::paddle::{CommandDrive, CommandLimits, Knot, DEFAULT_COMMAND_HORIZON_S};
use crate::sph::pair::RateStats;
use crate::sph::particles::ParticleFields;
use crate::sph::sensors::SensorState;
use crate::sph::{FlumeStats, SimError};
use serde::{Deserialize, Serialize};

/// Bumped whenever the snapshot's layout or meaning changes.
const STATE_FORMAT: u32 = 4;

/// Why a snapshot was refused. The flume is unchanged when one is.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StateError {
    #[error("not a sphflume state snapshot, or a damaged one: {0}")]
    Decode(String),
    #[error("snapshot from sphflume {found} (state format {format}); this is {expected} (format {STATE_FORMAT})")]
    Version {
        found: String,
        format: u32,
        expected: &'static str,
    },
    #[error("snapshot is of another scene (fingerprint {found:016x}, this flume {expected:016x})")]
    Scene { found: u64, expected: u64 },
    #[error("snapshot is inconsistent: {0}")]
    Inconsistent(&'static str),
}

#[derive(Serialize, Deserialize)]
struct Snapshot {
    format: u32,
    version: String,
    fingerprint: u64,
    /// x, y, vx, vy, ρ, p and id, the particles' own list (postcard writes a nested struct's fields inline, so
    /// the bytes are those of the seven fields in place).
    particles: ParticleFields<Vec<f64>, Vec<u32>>,
    ref_x: Vec<f64>,
    ref_y: Vec<f64>,
    time_s: f64,
    max_speed: f64,
    paddle_speed: f64,
    stats: FlumeStats,
    failed: Option<SimError>,
    /// Limits `[travel, speed, brake]` and knots `(t, x, u)` of the command drive, when commands drive the paddle.
    /// The command horizon is not here (format 2 predates it): a restored drive keeps the restoring flume's, which
    /// is its scene's, and the component's scene fingerprint pins that to the snapshot's scene.
    commands: Option<([f64; 3], Vec<Knot>)>,
    /// The leapfrog's rates that the next step starts from, when held.
    carried: Option<CarriedRates>,
    /// The sampling probes' integrals, in scene order (empty without such probes).
    sensors: Vec<SensorState>,
}

#[derive(Serialize, Deserialize)]
struct CarriedRates {
    ax: Vec<f64>,
    ay: Vec<f64>,
    drho: Vec<f64>,
    /// The folded shift's directions (empty unless the shift is folded into the force pass).
    shift: Vec<[f64; 2]>,
    stats: RateStats,
}

/// FNV-1a over bytes: a stable fingerprint (std's hasher may change between releases).
pub fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0100_0000_01b3)
    })
}

impl Flume {
    /// A fingerprint of what this flume simulates (parameters and geometry), so that a snapshot of another scene
    /// is refused.
    pub fn fingerprint(&self) -> u64 {
        fnv1a(format!("{:?}{:?}", self.params, self.geometry).as_bytes())
    }

    /// The state as bytes (postcard). Restoring it into a flume made from the same scene continues bit-identically.
    pub fn save_state(&self) -> Vec<u8> {
        let s = Snapshot {
            format: STATE_FORMAT,
            version: env!("CARGO_PKG_VERSION").to_string(),
            fingerprint: self.fingerprint(),
            particles: self.ps.save_fields(),
            ref_x: self.ref_x.clone(),
            ref_y: self.ref_y.clone(),
            time_s: self.time_s,
            max_speed: self.max_speed,
            paddle_speed: self.paddle_speed,
            stats: self.stats,
            failed: self.failed.clone(),
            commands: self.commands.as_ref().map(|c| {
                let l = c.limits();
                (
                    [l.max_travel_m, l.max_speed_m_s, l.brake_s],
                    c.knots().to_vec(),
                )
            }),
            carried: self.carried.map(|stats| CarriedRates {
                ax: self.rates.ax.clone(),
                ay: self.rates.ay.clone(),
                drho: self.rates.drho.clone(),
                shift: self.rates.shift.clone(),
                stats,
            }),
            sensors: self
                .sensors
                .as_ref()
                .map_or_else(Vec::new, |s| s.states().to_vec()),
        };
        postcard::to_stdvec(&s).expect("a snapshot serialises")
    }

    /// Replace the state with a snapshot from [`Flume::save_state`] of a flume of the same scene and version.
    /// The prescribed paddle drive is the scene's (this flume's); command knots come from the snapshot.
    pub fn restore_state(&mut self, bytes: &[u8]) -> Result<(), StateError> {
        let s: Snapshot =
            postcard::from_bytes(bytes).map_err(|e| StateError::Decode(e.to_string()))?;
        if s.format != STATE_FORMAT || s.version != env!("CARGO_PKG_VERSION") {
            return Err(StateError::Version {
                found: s.version,
                format: s.format,
                expected: env!("CARGO_PKG_VERSION"),
            });
        }
        if s.fingerprint != self.fingerprint() {
            return Err(StateError::Scene {
                found: s.fingerprint,
                expected: self.fingerprint(),
            });
        }
        // As many particles as remain: the scene's boundary, and its fluid less what splashed out (`splash`).
        let (nb, n_scene) = (self.ps.n_boundary, self.ps.n_boundary + self.initial_fluid);
        let (fields, ids) = s.particles.each_ref().into_parts();
        let n = ids.len();
        let lengths = fields.iter().map(|v| v.len());
        if !(nb..=n_scene).contains(&n)
            || lengths
                .chain([s.ref_x.len(), s.ref_y.len()])
                .any(|l| l != n)
        {
            return Err(StateError::Inconsistent(
                "particle count differs from the scene's",
            ));
        }
        // The boundary's ids in place (it is never re-sorted), the fluid's distinct and the scene's.
        let mut seen = vec![false; n_scene];
        for (k, &i) in ids.iter().enumerate() {
            let fits = if k < nb {
                i as usize == k
            } else {
                i as usize >= nb
            };
            match seen.get_mut(i as usize) {
                Some(f) if fits && !*f => *f = true,
                _ => {
                    return Err(StateError::Inconsistent(
                        "particle ids are not those of the scene's particles, each once",
                    ))
                }
            }
        }
        // A flume that has not failed holds only finite values (its checks guarantee it): a snapshot that does
        // not was damaged or made up, and would poison the neighbour search.
        if s.failed.is_none()
            && !fields
                .into_iter()
                .chain([&s.ref_x, &s.ref_y])
                .all(|v| v.iter().all(|x| x.is_finite()))
        {
            return Err(StateError::Inconsistent(
                "a value is not finite in the state of a flume that has not failed",
            ));
        }
        if !(s.time_s.is_finite() && s.time_s >= 0.0) {
            return Err(StateError::Inconsistent(
                "time is not a finite, non-negative number",
            ));
        }
        // (The extremes' particle indices only name a particle in an error report, looked up with `get`.)
        if let Some(CarriedRates {
            ax,
            ay,
            drho,
            shift,
            ..
        }) = &s.carried
        {
            if [ax.len(), ay.len(), drho.len()].iter().any(|&l| l != n) {
                return Err(StateError::Inconsistent(
                    "the carried rates do not match the particles",
                ));
            }
            if shift.len() != if self.shift_folded() { n } else { 0 } {
                return Err(StateError::Inconsistent(
                    "the carried shift directions do not match the particles and methods",
                ));
            }
            if !shift.iter().flatten().all(|x| x.is_finite()) {
                return Err(StateError::Inconsistent(
                    "a carried shift direction is not finite",
                ));
            }
            if s.failed.is_none()
                && ![ax, ay, drho]
                    .iter()
                    .all(|v| v.iter().all(|x| x.is_finite()))
            {
                return Err(StateError::Inconsistent(
                    "a carried rate is not finite in the state of a flume that has not failed",
                ));
            }
        }
        let horizon_s = self.commands.as_ref().map(|c| c.limits().horizon_s);
        let commands = match s.commands {
            None => None,
            Some(([max_travel_m, max_speed_m_s, brake_s], knots)) => Some(
                CommandDrive::from_knots(
                    CommandLimits {
                        max_travel_m,
                        max_speed_m_s,
                        brake_s,
                        // Without a drive here the snapshot is refused below (driven differently).
                        horizon_s: horizon_s.unwrap_or(DEFAULT_COMMAND_HORIZON_S),
                    },
                    knots,
                )
                .ok_or(StateError::Inconsistent(
                    "command knots are not finite and in time order",
                ))?,
            ),
        };
        if commands.is_some() != self.commands.is_some() {
            return Err(StateError::Inconsistent(
                "the snapshot's paddle is driven differently (commands vs prescribed motion)",
            ));
        }
        let sensors = match self.sensors.clone() {
            None if s.sensors.is_empty() => None,
            None => {
                return Err(StateError::Inconsistent(
                    "the snapshot's sensors are not this scene's",
                ))
            }
            Some(mut mine) => {
                mine.restore(s.sensors).map_err(StateError::Inconsistent)?;
                Some(mine)
            }
        };
        self.ps.restore_fields(s.particles);
        self.sensors = sensors;
        self.ref_x = s.ref_x;
        self.ref_y = s.ref_y;
        self.time_s = s.time_s;
        self.max_speed = s.max_speed;
        self.paddle_speed = s.paddle_speed;
        self.stats = s.stats;
        self.failed = s.failed;
        self.commands = commands;
        self.carried = s.carried.map(|c| {
            self.rates.ax = c.ax;
            self.rates.ay = c.ay;
            self.rates.drho = c.drho;
            self.rates.shift = c.shift;
            c.stats
        });
        self.fit_to_particles();
        // The cells and rows as the last rebuild made them: that rebuild binned exactly the reference positions.
        let pts = Points::new(&self.ref_x, &self.ref_y);
        self.cells.build(pts, self.list_radius);
        self.cells.fill(pts, self.list_radius, &mut self.nl);
        Ok(())
    }
}
