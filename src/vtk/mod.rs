//! Particles for ParaView: `DIR/particles/NNNNNN.vtu` every S seconds of simulated time and the time series
//! `DIR/particles.pvd` that ParaView opens (`run --snapshots S`, `serve --snapshots S`, the FMU's
//! `snapshots_dir` and `snapshots_interval_s`). `docs/paraview.md` is the user's page.
//!
//! Contract:
//! - Snapshot `k` is `particles/{k:06}.vtu`: the fluid and paddle particles (they move) with position, velocity,
//!   pressure, density, id, kind and wall ([`vtu::LEGEND`]). The fixed walls, beach and mirror particles are
//!   `particles/boundary.vtu`, written once, with their geometry; the pvd lists it as part 1 of every timestep.
//! - A snapshot is taken at the first time the caller shows (an output row of `run`, the end of an advance of
//!   `serve`, a grid point or the end of a communication step of the FMU) at or after each multiple of S. The
//!   caller's time grid is never changed, so the physics and every other output are as without snapshots.
//! - Every file is written atomically (a temporary file, then a rename), the pvd again after each snapshot: a
//!   killed run leaves a valid series up to its last snapshot.
//! - Time in the pvd never goes back: after a `serve` reset the new episode's t = 0 takes the time of the next
//!   snapshot due ([`ParticleSeries::new_episode`]); a rewind (`run --resume`, an FMU state restored) drops the
//!   snapshots after the time the flume went back to.
//! - Points are (x, 0, y) and velocities (u, 0, v): the flume's vertical is VTK's z, up in ParaView.

#[cfg(test)]
mod tests;
mod vtu;

pub use vtu::{kind_code, vtu, wall_code, Fields, LEGEND};

use crate::run::{write_atomic, RowSink};
use crate::scene::Scene;
use crate::sph::{Flume, ParticleKind, Short};
use std::path::{Path, PathBuf};

/// The time series, in the output directory.
pub const SERIES_FILE: &str = "particles.pvd";
/// The snapshots' folder, in the output directory.
pub const PARTICLES_DIR: &str = "particles";
/// The static boundary, in [`PARTICLES_DIR`].
pub const BOUNDARY_FILE: &str = "boundary.vtu";

/// The names of the options that set a series up, as the user typed them (for messages).
#[derive(Clone, Copy, Debug)]
pub struct OptionNames {
    pub interval: &'static str,
    pub dir: &'static str,
}

/// `run` and `serve`: `--snapshots S --out DIR`.
pub const CLI_OPTIONS: OptionNames = OptionNames {
    interval: "--snapshots",
    dir: "--out",
};

/// A series of particle snapshots being written.
#[derive(Debug)]
pub struct ParticleSeries {
    dir: PathBuf,
    every_s: f64,
    /// The next snapshot is due at the first time at or after this (the flume's time, s).
    next_s: f64,
    /// Added to the flume's time to give the pvd's: the episodes before the last reset.
    offset_s: f64,
    /// Snapshot k's pvd time.
    times: Vec<f64>,
    /// From `--resume`: drop the snapshots at and after the first time shown (a run that went on past the
    /// checkpoint wrote them).
    rewind_at_first: bool,
    boundary_written: bool,
}

/// Refuse an interval that is not a time > 0.
pub fn check_interval(every_s: f64, names: OptionNames) -> Result<(), String> {
    if every_s.is_finite() && every_s > 0.0 {
        Ok(())
    } else {
        Err(format!(
            "{}: {} s is not a time > 0 (the simulated time between particle snapshots)",
            names.interval,
            Short(every_s)
        ))
    }
}

impl ParticleSeries {
    /// A new series in `dir` (created if missing), removing the files of an earlier series there, and writing
    /// an empty pvd, so an unwritable folder is refused here, naming `names.dir`.
    pub fn create(dir: &Path, every_s: f64, names: OptionNames) -> Result<ParticleSeries, String> {
        let s = Self::open(dir, every_s, names)?;
        let particles = dir.join(PARTICLES_DIR);
        let stale = std::fs::read_dir(&particles)
            .map_err(|e| format!("{} {}: {e}", names.dir, particles.display()))?;
        for entry in stale.flatten() {
            let name = entry.file_name().to_string_lossy().into_owned();
            let numbered = name.len() == 10
                && name.ends_with(".vtu")
                && name[..6].bytes().all(|b| b.is_ascii_digit());
            if numbered || name == BOUNDARY_FILE {
                std::fs::remove_file(entry.path())
                    .map_err(|e| format!("{} {}: {e}", names.dir, entry.path().display()))?;
            }
        }
        s.write_pvd()
            .map_err(|e| format!("{} {}: {e}", names.dir, dir.display()))?;
        Ok(s)
    }

    /// The series of a run resumed from a checkpoint: the snapshots in `dir`'s pvd before the first time shown
    /// are kept, those at or after it dropped, and numbering goes on.
    pub fn resume(dir: &Path, every_s: f64, names: OptionNames) -> Result<ParticleSeries, String> {
        let mut s = Self::open(dir, every_s, names)?;
        if let Ok(text) = std::fs::read_to_string(dir.join(SERIES_FILE)) {
            s.times = parse_pvd(&text);
        }
        s.rewind_at_first = true;
        Ok(s)
    }

    fn open(dir: &Path, every_s: f64, names: OptionNames) -> Result<ParticleSeries, String> {
        check_interval(every_s, names)?;
        let particles = dir.join(PARTICLES_DIR);
        std::fs::create_dir_all(&particles).map_err(|e| {
            format!(
                "{} {}: cannot create {}: {e}",
                names.dir,
                dir.display(),
                particles.display()
            )
        })?;
        Ok(ParticleSeries {
            dir: dir.to_path_buf(),
            every_s,
            next_s: 0.0,
            offset_s: 0.0,
            times: Vec::new(),
            rewind_at_first: false,
            boundary_written: false,
        })
    }

    /// The pvd times of the snapshots written so far.
    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// The pvd's path.
    pub fn pvd_path(&self) -> PathBuf {
        self.dir.join(SERIES_FILE)
    }

    /// Write a snapshot if one is due at the flume's time; whether one was written.
    pub fn if_due(&mut self, flume: &Flume) -> Result<bool, String> {
        let t = flume.time();
        if std::mem::take(&mut self.rewind_at_first) {
            self.rewind(t - 1e-9 * self.every_s);
        }
        if t + 1e-12 < self.next_s {
            return Ok(false);
        }
        self.next_s = self.after(t);
        self.write(flume)?;
        Ok(true)
    }

    /// The first multiple of the interval after `t`.
    fn after(&self, t: f64) -> f64 {
        ((t / self.every_s + 1e-9).floor() + 1.0) * self.every_s
    }

    /// The flume went back to time `t_s` (in this episode): drop the later snapshots and rewrite the pvd.
    pub fn rewind(&mut self, t_s: f64) {
        let t = self.offset_s + t_s;
        self.times.retain(|&x| x <= t);
        self.next_s = match self.times.last() {
            Some(&last) => self.after(last - self.offset_s),
            None => 0.0,
        };
        // A failure here shows at the next snapshot, which rewrites the pvd.
        let _ = self.write_pvd();
    }

    /// A reset started the flume again from t = 0: the series goes on, the new episode's t = 0 at the time the
    /// next snapshot was due.
    pub fn new_episode(&mut self) {
        if !self.times.is_empty() {
            self.offset_s += self.next_s;
        }
        self.next_s = 0.0;
    }

    /// Write snapshot `times.len()` of the flume now (and the boundary, the first time), then the pvd.
    pub fn write(&mut self, flume: &Flume) -> Result<(), String> {
        let ps = flume.particles();
        let moving = |i: usize| matches!(ps.kind(i), ParticleKind::Fluid | ParticleKind::Paddle);
        let folder = self.dir.join(PARTICLES_DIR);
        if !self.boundary_written {
            let fixed: Vec<usize> = (0..ps.n_boundary).filter(|&i| !moving(i)).collect();
            let text = vtu(ps, &fixed, 0.0, Fields::Geometry);
            write_atomic(&folder.join(BOUNDARY_FILE), text.as_bytes())
                .map_err(|e| e.to_string())?;
            self.boundary_written = true;
        }
        let t = self.offset_s + flume.time();
        let select: Vec<usize> = (0..ps.len()).filter(|&i| moving(i)).collect();
        let text = vtu(ps, &select, t, Fields::All);
        let name = format!("{:06}.vtu", self.times.len());
        write_atomic(&folder.join(name), text.as_bytes()).map_err(|e| e.to_string())?;
        self.times.push(t);
        self.write_pvd()
    }

    fn write_pvd(&self) -> Result<(), String> {
        write_atomic(&self.pvd_path(), pvd(&self.times).as_bytes()).map_err(|e| e.to_string())
    }
}

/// The pvd of snapshots at `times`: snapshot k as part 0, the boundary as part 1 of every timestep.
pub fn pvd(times: &[f64]) -> String {
    let mut s = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n\
         <Collection>\n",
    );
    for (k, t) in times.iter().enumerate() {
        s.push_str(&format!(
            "<DataSet timestep=\"{t:?}\" part=\"0\" name=\"particles\" file=\"{PARTICLES_DIR}/{k:06}.vtu\"/>\n\
             <DataSet timestep=\"{t:?}\" part=\"1\" name=\"boundary\" file=\"{PARTICLES_DIR}/{BOUNDARY_FILE}\"/>\n"
        ));
    }
    s.push_str("</Collection>\n</VTKFile>\n");
    s
}

/// The snapshot times of a pvd written by [`pvd`] (part 0, in order); the first line that is not ours ends it.
pub fn parse_pvd(text: &str) -> Vec<f64> {
    let mut times = Vec::new();
    for line in text.lines().filter(|l| l.contains("part=\"0\"")) {
        let expected = format!("file=\"{PARTICLES_DIR}/{:06}.vtu\"", times.len());
        let t = line
            .split("timestep=\"")
            .nth(1)
            .and_then(|r| r.split('"').next())
            .and_then(|v| v.parse::<f64>().ok());
        match t {
            Some(t) if line.contains(&expected) => times.push(t),
            _ => break,
        }
    }
    times
}

impl RowSink for ParticleSeries {
    fn row(&mut self, _: &Scene, flume: &Flume) -> Result<(), String> {
        self.if_due(flume).map(|_| ())
    }
}
