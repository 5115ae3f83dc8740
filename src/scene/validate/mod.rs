//! Validation: a [`SceneFile`] as written becomes the [`Scene`] the core and the runner take. Every field is
//! checked once and its defaults resolved into the core's [`Params`], [`Geometry`] and [`Probe`]s. The sections
//! are checked in one fixed order, so the error a user is told is the first bad field in it: the method's own
//! fields (`sph`), the tank and the water (`tank`), the paddle (`paddle`), the beach and the sponge (`tank`),
//! the method's fields that depend on those (`sph`), the run, the probes (`probes`), the reference curves drawn beside them (`references`).

mod field;
mod paddle;
mod probes;
mod references;
mod sph;
mod tank;

pub use references::ReferenceCurve;
pub use tank::MAX_PARTICLES;

use crate::scene::error::SceneError;
use crate::scene::schema::{RunSpec, SceneFile};
use crate::sph::paddle::PaddleType;
use crate::sph::{Geometry, PaddleGeom, PaddleMotion, Params, Probe};
use field::FieldCheck;
use std::path::{Path, PathBuf};

/// A validated scene: what the core and the runner take.
#[derive(Clone, Debug)]
pub struct Scene {
    pub source: PathBuf,
    pub description: String,
    pub params: Params,
    pub geometry: Geometry,
    pub probes: Vec<Probe>,
    pub end_time_s: f64,
    pub output_interval_s: f64,
    pub paddle_motion: PaddleMotion,
    /// `sph.max_lost_fraction`: kept out of the core's `Params` (and so out of the scene's fingerprint) because it
    /// judges the run without changing what is simulated, as `end_time_s` does.
    pub max_lost_fraction: f64,
    /// Published curves to draw beside probes: (probe name, curve).
    pub references: Vec<(String, ReferenceCurve)>,
}

impl Scene {
    /// A flume at t = 0 with this scene's paddle drive.
    pub fn flume(&self) -> crate::sph::Flume {
        let mut f = crate::sph::Flume::new(self.params.clone(), self.geometry.clone())
            .with_sensors(&self.probes);
        f.set_max_lost_fraction(self.max_lost_fraction);
        if let Some((drive, _)) = self.paddle_drive() {
            f.set_paddle_drive(drive);
            if let Some(limits) = self.paddle_motion.command_limits(0.0) {
                f.use_paddle_commands(limits)
                    .expect("a new flume's paddle is at rest");
            }
        }
        f
    }

    /// The paddle's drive as the flume gets it, and the paddle's kind; none without a paddle.
    pub fn paddle_drive(&self) -> Option<(Box<dyn crate::sph::paddle::PaddleDrive>, PaddleType)> {
        let kind = match self.geometry.tank.paddle.as_ref()? {
            PaddleGeom { flap: true, .. } => PaddleType::Flap,
            _ => PaddleType::Piston,
        };
        let g = self.params.gravity_m_s2[0].hypot(self.params.gravity_m_s2[1]);
        let drive = self
            .paddle_motion
            .drive_for(kind, self.geometry.still_level_m(), g);
        Some((drive, kind))
    }
}

impl SceneFile {
    /// Check every field once and resolve defaults into the core's types.
    pub fn validate(self, path: &Path) -> Result<Scene, SceneError> {
        let chk = FieldCheck { path };
        let method = sph::method(chk, &self.sph)?;
        let mut tank = tank::walls(chk, &self.tank)?;
        let blocks = tank::fluid(chk, &self.fluid, &tank, &method)?;
        let top = tank::top(&blocks);
        let mut paddle_motion = PaddleMotion::Still;
        if let Some(p) = &self.paddle {
            let (geom, motion) =
                paddle::paddle(chk, p, self.run.end_time_s, &method, &tank, &blocks, top)?;
            tank.paddle = Some(geom);
            paddle_motion = motion;
        }
        if let Some(b) = &self.beach {
            tank.beach = Some(tank::beach(chk, b, &tank)?);
        }
        let sponge = match &self.sponge {
            None => None,
            Some(sp) => Some(tank::sponge(chk, sp, &tank)?),
        };
        let params = sph::params(chk, &self.sph, &method, &tank, top)?;
        let (end, interval) = run(chk, &self.run)?;
        let probes = probes::probes(chk, &self.probes, &tank, interval)?;
        let references = references::references(chk, &self.references, &probes)?;

        Ok(Scene {
            source: path.to_path_buf(),
            description: self.description,
            params,
            geometry: Geometry {
                tank,
                fluid: blocks,
                sponge,
            },
            probes,
            end_time_s: end,
            output_interval_s: interval,
            paddle_motion,
            max_lost_fraction: self.sph.max_lost_fraction,
            references,
        })
    }
}

/// The run's end and the interval between recorded rows (s), at most 10⁷ rows.
fn run(chk: FieldCheck, r: &RunSpec) -> Result<(f64, f64), SceneError> {
    let end = chk.pos("run.end_time_s", r.end_time_s)?;
    let interval = match r.output_interval_s {
        Some(i) => chk.pos("run.output_interval_s", i)?,
        None => end / 200.0,
    };
    if end / interval > 1e7 {
        return Err(chk.bad(
            "run.output_interval_s",
            format!("{interval} s gives more than 1e7 rows"),
        ));
    }
    Ok((end, interval))
}
