//! The flume: particles, neighbour list and integrator behind a caller-driven API (`step`, `advance_to`).
//!
//! This file holds the [`Flume`] and its API; the step's work is in the files beside it: `step` lists the
//! stages in order, `integrate` the integrators' updates, `boundary` the paddle and the walls' pressure,
//! `neighbours` the Verlet list, `shifting` particle shifting, `check` the blow-up checks, `splash` the removal
//! of fluid that leaves through the open top or end, and `state` the snapshots.

use super::error::{SimError, Stage};
use super::nnps::{CellList, NeighbourList};
use super::paddle::{
    CommandDrive, CommandError, CommandLimits, PaddleCommand, PaddleDrive, PaddleState, Still,
};
use super::pair::{FoldedShiftSums, PairModel, PairState, RateStats, Rates};
use super::params::{Geometry, Params};
use super::particles::Particles;
use super::sensors::Sensors;
use std::sync::Arc;

mod boundary;
mod check;
mod integrate;
mod neighbours;
mod shifting;
mod splash;
mod state;
mod step;
mod wall_shear;
pub use splash::DEFAULT_MAX_LOST_FRACTION;
pub use state::{fnv1a, StateError};

/// Told when each stage of a step begins and ends, e.g. to time it. The core reads no clock itself.
pub trait StageObserver {
    fn begin(&mut self, _stage: Stage) {}
    fn end(&mut self, _stage: Stage) {}
}

/// No observer.
impl StageObserver for () {}

/// Counters of the neighbour search and integrator.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FlumeStats {
    pub steps: u64,
    pub neighbour_rebuilds: u64,
    /// Time step of the last completed step (s).
    pub last_dt_s: f64,
    /// Smallest and largest step taken so far (s).
    pub min_dt_s: f64,
    pub max_dt_s: f64,
    /// Paddle commands refused (each with its reason, returned to the caller).
    pub rejected_paddle_commands: u64,
    /// Sum over steps of the fluid particles held at rest ahead of the wave front
    /// ([`super::Activity::HeldAheadOfWaveFront`]): the particle-steps of work skipped.
    pub held_particle_steps: u64,
}

/// A 2D WCSPH flume. See the crate docs for the contract. Cloning gives an independent flume in the same state
/// (drives are pure, so the clone shares its drive).
#[derive(Clone)]
pub struct Flume {
    params: Params,
    geometry: Geometry,
    model: PairModel,
    ps: Particles,
    rates: Rates,
    /// Packed copy of the state for the pair loop, refreshed with the pressure.
    packed: Vec<PairState>,
    /// Scratch for the renormalised density gradients (Antuono's δ-SPH only; they travel in `packed`).
    density_gradients: Vec<[f32; 2]>,
    /// Leapfrog: the extremes of `rates` while they hold the rates of the current state (the last step's end
    /// evaluation), which the next step starts from; `None` until the first step, and after a change of drive.
    carried: Option<RateStats>,
    /// Leapfrog: the rates at the step's start, kept while the end evaluation overwrites `rates`.
    rates_prev: Rates,
    /// Particle shifting's scratch: each fluid particle's place and shift, then the shift applied.
    shifts: Vec<shifting::Shift>,
    shift_places: Vec<shifting::Place>,
    shift_dr: Vec<[f64; 2]>,
    /// The folded shift's sums from the last force pass (see `shift_folded`).
    shift_sums: Vec<FoldedShiftSums>,
    // State at the start of the step (symplectic scheme).
    x0: Vec<f64>,
    y0: Vec<f64>,
    vx0: Vec<f64>,
    vy0: Vec<f64>,
    rho0: Vec<f64>,
    // Neighbour search.
    cells: CellList,
    sorter: CellList,
    nl: NeighbourList,
    list_radius: f64,
    ref_x: Vec<f64>,
    ref_y: Vec<f64>,
    scratch_f: Vec<f64>,
    scratch_u: Vec<u32>,
    perm: Vec<u32>,
    // Time.
    time_s: f64,
    max_speed: f64,
    stats: FlumeStats,
    /// `[xmin, xmax, ymin, ymax]` (m): the tank and the walls' and bed's boundary band. Fluid that leaves it
    /// through the top (or past the end without a right wall) is removed and counted; elsewhere it is a failure.
    domain: [f64; 4],
    /// Fluid particles at t = 0: those removed since are this less the fluid now.
    initial_fluid: usize,
    /// The run fails once more than this fraction of `initial_fluid` has been removed.
    max_lost_fraction: f64,
    failed: Option<SimError>,
    /// What moves the paddle, its particles' indices and rest abscissae.
    drive: Arc<dyn PaddleDrive>,
    paddle_idx: Vec<u32>,
    paddle_rest_x: Vec<f64>,
    /// How far each paddle particle moves per metre of X: 1 for a piston, y/d for a flap hinged at the bed.
    paddle_scale: Vec<f64>,
    /// Fastest paddle speed seen (m/s), for the neighbour-list margin.
    paddle_speed: f64,
    /// Horizontal acceleration of each boundary particle (m/s²) at the last [`Flume::move_paddle`]: non-zero on
    /// the paddle only, where Adami walls need it (their eq. 27 extrapolates with g − a_w).
    wall_ax: Vec<f64>,
    /// The beach's particles' extrapolated fluid velocity (scratch of [`Flume::beach_wall_velocity`]).
    wall_v: Vec<[f64; 2]>,
    /// External commands, when they drive the paddle instead of `drive`.
    commands: Option<CommandDrive>,
    /// The sampling probes' integrals, when the scene has such probes.
    sensors: Option<Sensors>,
}

impl Flume {
    /// Lay out the particles of `geometry` at rest and hydrostatic, at t = 0.
    pub fn new(params: Params, geometry: Geometry) -> Flume {
        let ps = Particles::layout(&geometry, &params);
        let model = PairModel::new(&params, ps.n_evolving);
        let n = ps.len();
        let band = params.boundary.layers() as f64 * params.dx_m;
        let domain = [
            -band,
            geometry.tank.length_m + band,
            -band,
            geometry.tank.height_m,
        ];
        let list_radius = params.h_m * (2.0 + params.search_skin_over_h);
        let mut rates = Rates::default();
        rates.resize(n);
        let mut f = Flume {
            model,
            rates,
            packed: Vec::with_capacity(n),
            density_gradients: Vec::new(),
            carried: None,
            rates_prev: Rates::default(),
            shifts: Vec::new(),
            shift_places: Vec::new(),
            shift_dr: Vec::new(),
            shift_sums: Vec::new(),
            x0: vec![0.0; n],
            y0: vec![0.0; n],
            vx0: vec![0.0; n],
            vy0: vec![0.0; n],
            rho0: vec![0.0; n],
            cells: CellList::new(),
            sorter: CellList::new(),
            nl: NeighbourList::new(),
            list_radius,
            ref_x: Vec::with_capacity(n),
            ref_y: Vec::with_capacity(n),
            scratch_f: Vec::with_capacity(n),
            scratch_u: Vec::with_capacity(n),
            perm: Vec::with_capacity(n),
            time_s: 0.0,
            max_speed: 0.0,
            stats: FlumeStats {
                min_dt_s: f64::INFINITY,
                ..Default::default()
            },
            domain,
            initial_fluid: ps.n_fluid(),
            max_lost_fraction: DEFAULT_MAX_LOST_FRACTION,
            failed: None,
            drive: Arc::new(Still),
            paddle_idx: Vec::new(),
            paddle_rest_x: Vec::new(),
            paddle_scale: Vec::new(),
            paddle_speed: 0.0,
            wall_ax: vec![0.0; ps.n_boundary],
            wall_v: Vec::new(),
            commands: None,
            sensors: None,
            params,
            geometry,
            ps,
        };
        f.index_paddle();
        f.rebuild_neighbours();
        f.update_pressure();
        f
    }

    /// Drive the paddle from now on. The drive is read at the stages' own times (t, t + dt/2, t + dt); it must be
    /// C¹ and should start from rest at the current time (see [`super::paddle`]).
    pub fn set_paddle_drive(&mut self, drive: Box<dyn PaddleDrive>) {
        self.drive = Arc::from(drive);
        self.commands = None;
        self.carried = None;
        let t = self.time_s;
        self.move_paddle(t);
    }

    /// Let external commands drive the paddle from now on (see [`CommandDrive`] for the contract). The paddle
    /// must be at rest now, which it is at t = 0 and under [`super::paddle::Still`].
    pub fn use_paddle_commands(&mut self, limits: CommandLimits) -> Result<(), CommandError> {
        if self.paddle_idx.is_empty() {
            return Err(CommandError::NotCommanded);
        }
        if self.paddle() != PaddleState::default() {
            return Err(CommandError::NotAtRest);
        }
        self.commands = Some(CommandDrive::new(limits));
        Ok(())
    }

    /// Hand one command to the paddle. A rejected command changes nothing and is counted in
    /// [`FlumeStats::rejected_paddle_commands`].
    pub fn push_paddle_command(&mut self, cmd: PaddleCommand) -> Result<(), CommandError> {
        let now = self.time_s;
        let r = match &mut self.commands {
            Some(c) => c.push(now, cmd),
            None => Err(CommandError::NotCommanded),
        };
        if r.is_err() {
            self.stats.rejected_paddle_commands += 1;
        }
        r
    }

    /// The paddle's displacement from rest and velocity now.
    pub fn paddle(&self) -> PaddleState {
        self.drive_at(self.time_s)
    }

    pub fn params(&self) -> &Params {
        &self.params
    }
    pub fn geometry(&self) -> &Geometry {
        &self.geometry
    }
    pub fn particles(&self) -> &Particles {
        &self.ps
    }
    pub fn neighbours(&self) -> &NeighbourList {
        &self.nl
    }
    pub(crate) fn cells(&self) -> &CellList {
        &self.cells
    }
    pub(crate) fn model(&self) -> &PairModel {
        &self.model
    }
    /// Simulated time (s).
    pub fn time(&self) -> f64 {
        self.time_s
    }
    pub fn stats(&self) -> FlumeStats {
        self.stats
    }
    pub(crate) fn sensors(&self) -> Option<&Sensors> {
        self.sensors.as_ref()
    }
    pub(crate) fn set_sensors(&mut self, s: Option<Sensors>) {
        self.sensors = s;
    }
    /// Fluid particles removed so far because they left through the open top or past an open end (splashes).
    pub fn lost_particles(&self) -> usize {
        self.initial_fluid - self.ps.n_fluid()
    }
    /// The fraction of the initial fluid that may be lost before the run fails ([`crate::sph::FailureKind::FluidLost`]).
    pub fn max_lost_fraction(&self) -> f64 {
        self.max_lost_fraction
    }
    /// Set that fraction (0 ≤ f < 1, validated by the scene; [`DEFAULT_MAX_LOST_FRACTION`] until set). It judges
    /// the run and changes nothing simulated, so it is not in the [`Flume::fingerprint`] nor in a snapshot.
    pub fn set_max_lost_fraction(&mut self, fraction: f64) {
        self.max_lost_fraction = fraction;
    }
    /// The failure that ended the run, if any; every later call returns it again.
    pub fn failure(&self) -> Option<&SimError> {
        self.failed.as_ref()
    }

    /// One step of the largest stable size.
    pub fn step(&mut self) -> Result<f64, SimError> {
        self.step_observed(f64::INFINITY, &mut ())
    }

    /// Sub-step until exactly `t_s` (s). A target at or before the current time does nothing.
    pub fn advance_to(&mut self, t_s: f64) -> Result<(), SimError> {
        self.advance_to_observed(t_s, &mut ())
    }

    /// [`Flume::advance_to`] reporting each stage to `obs`.
    pub fn advance_to_observed(
        &mut self,
        t_s: f64,
        obs: &mut impl StageObserver,
    ) -> Result<(), SimError> {
        if let Some(e) = &self.failed {
            return Err(e.clone());
        }
        while self.time_s < t_s {
            self.step_observed(t_s, obs)?;
        }
        Ok(())
    }

    /// One step that does not pass `t_limit_s`; returns the step taken (s). Its numbered stages are listed in
    /// `flume/step.rs`.
    pub fn step_observed(
        &mut self,
        t_limit_s: f64,
        obs: &mut impl StageObserver,
    ) -> Result<f64, SimError> {
        if let Some(e) = &self.failed {
            return Err(e.clone());
        }
        let r = self.step_stages(t_limit_s, obs);
        if let Err(e) = &r {
            self.failed = Some(e.clone());
        }
        r
    }
}

#[cfg(test)]
mod tests;
