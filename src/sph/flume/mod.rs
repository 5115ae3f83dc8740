//! The flume: particles, neighbour list and integrator behind a caller-driven API (`step`, `advance_to`).

use super::error::{FailureKind, SimError, Stage};
use super::methods::{FreeSurfaceRule, Integrator, TimeStepControl};
use super::nnps::{CellList, NeighbourList, Points};
use super::paddle::{
    CommandDrive, CommandError, CommandLimits, PaddleCommand, PaddleDrive, PaddleState, Still,
};
use super::pair::{pack, PairModel, PairState, RateStats, Rates};
use super::params::{eos, Geometry, Params};
use super::particles::{ParticleKind, Particles};
use rayon::prelude::*;
use std::sync::Arc;

mod shifting;
mod state;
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
    /// `[xmin, xmax, ymin, ymax]` (m): leaving it is a failure.
    domain: [f64; 4],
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
    /// External commands, when they drive the paddle instead of `drive`.
    commands: Option<CommandDrive>,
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
            failed: None,
            drive: Arc::new(Still),
            paddle_idx: Vec::new(),
            paddle_rest_x: Vec::new(),
            paddle_scale: Vec::new(),
            paddle_speed: 0.0,
            wall_ax: vec![0.0; ps.n_boundary],
            commands: None,
            params,
            geometry,
            ps,
        };
        for i in 0..f.ps.n_boundary {
            if f.ps.boundary_kind[i] == ParticleKind::Paddle {
                f.paddle_idx.push(i as u32);
                f.paddle_rest_x.push(f.ps.x[i]);
                let flap = f.geometry.tank.paddle.as_ref().is_some_and(|p| p.flap);
                let d = f.geometry.still_level_m();
                f.paddle_scale.push(if flap && d > 0.0 {
                    f.ps.y[i].max(0.0) / d
                } else {
                    1.0
                });
            }
        }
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

    fn drive_at(&self, t_s: f64) -> PaddleState {
        match &self.commands {
            Some(c) => c.at(t_s),
            None => self.drive.at(t_s),
        }
    }

    /// The paddle's displacement from rest and velocity now.
    pub fn paddle(&self) -> PaddleState {
        self.drive_at(self.time_s)
    }

    /// Put the paddle particles where the drive says at `t_s`.
    fn move_paddle(&mut self, t_s: f64) {
        if self.paddle_idx.is_empty() {
            return;
        }
        let PaddleState { x_m, u_m_s } = self.drive_at(t_s);
        // The drive gives position and velocity only (it is C¹, not C²): the acceleration by a backward
        // difference, which reads no later than `t_s`, where an external command's path is already fixed.
        const EPS_S: f64 = 1e-6;
        let t0 = (t_s - EPS_S).max(0.0);
        let a_m_s2 = if t_s > t0 {
            (u_m_s - self.drive_at(t0).u_m_s) / (t_s - t0)
        } else {
            0.0
        };
        let mut fastest = 0.0f64;
        for (k, &i) in self.paddle_idx.iter().enumerate() {
            let c = self.paddle_scale[k];
            self.ps.x[i as usize] = self.paddle_rest_x[k] + c * x_m;
            self.ps.vx[i as usize] = c * u_m_s;
            self.ps.vy[i as usize] = 0.0;
            self.wall_ax[i as usize] = c * a_m_s2;
            fastest = fastest.max(c);
        }
        self.paddle_speed = self.paddle_speed.max(fastest * u_m_s.abs());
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

    /// One step that does not pass `t_limit_s`; returns the step taken (s). The numbered stages of the step:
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

    fn step_stages(
        &mut self,
        t_limit_s: f64,
        obs: &mut impl StageObserver,
    ) -> Result<f64, SimError> {
        let (dt, t_new, stats) = match self.params.integrator {
            Integrator::Symplectic => self.symplectic_stages(t_limit_s, obs)?,
            Integrator::Leapfrog => self.leapfrog_stages(t_limit_s, obs)?,
        };
        if self.geometry.sponge.is_some() {
            timed(obs, Stage::Sponge, || self.damp(dt));
        }
        // 6. Pressure of the new state, so that what probes read is consistent.
        timed(obs, Stage::Pressure, || self.update_pressure());
        self.time_s = t_new;
        self.stats.steps += 1;
        self.stats.held_particle_steps += stats.held as u64;
        self.stats.last_dt_s = dt;
        self.stats.min_dt_s = self.stats.min_dt_s.min(dt);
        self.stats.max_dt_s = self.stats.max_dt_s.max(dt);
        // 7. Blow-up checks.
        timed(obs, Stage::Check, || self.check())?;
        Ok(dt)
    }

    /// Stages 2–5 of [`Integrator::Symplectic`]; returns the step, the new time and the rates' extremes.
    fn symplectic_stages(
        &mut self,
        t_limit_s: f64,
        obs: &mut impl StageObserver,
    ) -> Result<(f64, f64, RateStats), SimError> {
        // 1. Neighbour list, rebuilt (with the fluid re-sorted by cell) only when the skin may be used up.
        timed(obs, Stage::Neighbours, || {
            self.rebuild_if(self.needs_rebuild())
        });
        // 2. Rates at the start of the step (pressure is current: stage 6 of the last step), and the step size.
        let stats = timed(obs, Stage::Forces, || self.rates());
        let (dt, lands) = self.choose_dt(stats, t_limit_s)?;
        // 3. Predictor: half a step.
        let t_new = if lands { t_limit_s } else { self.time_s + dt };
        timed(obs, Stage::Predict, || {
            self.predict(dt);
            self.move_paddle(self.time_s + 0.5 * dt);
        });
        // 4. Pressure and rates at the half step.
        timed(obs, Stage::Pressure, || self.update_pressure());
        timed(obs, Stage::ForcesHalf, || self.rates());
        // 5. Corrector: the full step.
        timed(obs, Stage::Correct, || {
            self.correct(dt);
            self.move_paddle(t_new);
        });
        // 5b. Particle shifting, when the scene asks for it.
        if self.shift_cap() > 0.0 {
            timed(obs, Stage::Shift, || self.shift(dt));
        }
        Ok((dt, t_new, stats))
    }

    /// Stages 2–5 of [`Integrator::Leapfrog`]; returns the step, the new time and the extremes of the rates that
    /// set the step.
    fn leapfrog_stages(
        &mut self,
        t_limit_s: f64,
        obs: &mut impl StageObserver,
    ) -> Result<(f64, f64, RateStats), SimError> {
        // 1. Rates at the start of the step: the last step's end evaluation, or computed now (the first step, or
        //    after a change of drive) on a list checked as the symplectic scheme checks it; and the step size.
        let stats = match self.carried {
            Some(s) => s,
            None => {
                timed(obs, Stage::Neighbours, || {
                    self.rebuild_if(self.needs_rebuild())
                });
                timed(obs, Stage::Forces, || self.rates())
            }
        };
        let (dt, lands) = self.choose_dt(stats, t_limit_s)?;
        let t_new = if lands { t_limit_s } else { self.time_s + dt };
        // 2. Neighbour list, rebuilt when the step's end positions, known exactly now (to within the shift), may
        //    have used up the skin.
        timed(obs, Stage::Neighbours, || {
            self.rebuild_if(self.end_reach(dt, t_new) + 2.0 * self.shift_cap() >= self.skin())
        });
        // 3. Kick and drift: positions to the end of the step, velocity and density predicted there; then
        //    particle shifting, when the scene asks for it, so that the end evaluation sees where they are.
        timed(obs, Stage::Predict, || {
            self.leapfrog_predict(dt);
            self.move_paddle(t_new);
        });
        if self.shift_cap() > 0.0 {
            timed(obs, Stage::Shift, || self.shift(dt));
        }
        // 4. Pressure and rates at the end of the step, from the predicted state.
        timed(obs, Stage::Pressure, || self.update_pressure());
        self.rates_prev.resize(self.ps.len());
        std::mem::swap(&mut self.rates, &mut self.rates_prev);
        let end = timed(obs, Stage::Forces, || self.rates());
        // 5. Second kick: half the change of the rates over the step.
        timed(obs, Stage::Correct, || self.leapfrog_correct(dt));
        self.carried = Some(end);
        Ok((dt, t_new, stats))
    }

    /// Leapfrog: twice the largest distance from its reference position that a particle will have at the end
    /// of a step of `dt` (to `t_new_s`), the most two particles can have closed in since the list was built. The
    /// fluid lands at x + dt v + dt²/2 a (stage 3), the paddle where its drive says; NaN poisons it.
    fn end_reach(&self, dt: f64, t_new_s: f64) -> f64 {
        let (ps, r) = (&self.ps, &self.rates);
        let paddle_x = self.drive_at(t_new_s).x_m;
        let d2 = self.largest_shift_sq(
            |i| {
                (
                    ps.x[i] + dt * (ps.vx[i] + 0.5 * dt * r.ax[i]),
                    ps.y[i] + dt * (ps.vy[i] + 0.5 * dt * r.ay[i]),
                )
            },
            |k, _| self.paddle_rest_x[k] + self.paddle_scale[k] * paddle_x,
        );
        2.0 * d2.sqrt()
    }

    /// The largest squared distance of a fluid particle at `fluid(i)` or a paddle particle (k-th, index i) at
    /// abscissa `paddle_x(k, i)` from its reference position; a NaN position counts as infinitely far.
    fn largest_shift_sq(
        &self,
        fluid: impl Fn(usize) -> (f64, f64) + Sync,
        paddle_x: impl Fn(usize, usize) -> f64,
    ) -> f64 {
        let (rx, ry) = (&self.ref_x, &self.ref_y);
        let d2 = (self.ps.n_boundary..self.ps.len())
            .into_par_iter()
            .with_min_len(4096)
            .map(|i| {
                let (x, y) = fluid(i);
                let d2 = (x - rx[i]).powi(2) + (y - ry[i]).powi(2);
                if d2.is_nan() {
                    f64::INFINITY
                } else {
                    d2
                }
            })
            .reduce(|| 0.0, f64::max);
        self.paddle_idx.iter().enumerate().fold(d2, |m, (k, &i)| {
            let i = i as usize;
            let d2 = (paddle_x(k, i) - rx[i]).powi(2) + (self.ps.y[i] - ry[i]).powi(2);
            m.max(if d2.is_nan() { f64::INFINITY } else { d2 })
        })
    }

    /// Room between the list radius and the support 2h (m).
    fn skin(&self) -> f64 {
        self.list_radius - 2.0 * self.params.h_m
    }

    fn rebuild_if(&mut self, needed: bool) {
        if needed {
            self.rebuild_neighbours();
        }
    }

    /// The step: the stability limit, shortened to land on `t_limit_s` without leaving a sliver.
    fn choose_dt(&self, stats: RateStats, t_limit_s: f64) -> Result<(f64, bool), SimError> {
        let p = &self.params;
        let h = p.h_m;
        let dt_stable = match p.time_step {
            TimeStepControl::Fixed { dt_s } => dt_s,
            TimeStepControl::Adaptive { cfl } => {
                let acc = stats.max_accel_sq.0.max(0.0).sqrt().sqrt(); // |a|^(1/2)
                let dt_f = if acc > 0.0 {
                    (h.sqrt()) / acc
                } else {
                    f64::INFINITY
                };
                let dt_cv = h / (p.c0_m_s + stats.max_visc.0.max(0.0));
                let mut dt = cfl * dt_f.min(dt_cv);
                if p.kinematic_viscosity_m2_s > 0.0 {
                    dt = dt.min(0.125 * h * h / p.kinematic_viscosity_m2_s);
                }
                if dt.is_nan() || dt < p.dt_min_s {
                    let worst = if dt_f < dt_cv {
                        stats.max_accel_sq.1
                    } else {
                        stats.max_visc.1
                    };
                    return Err(self.error(
                        Stage::Forces,
                        Some(worst),
                        FailureKind::TimeStepCollapse {
                            dt_s: dt,
                            dt_min_s: p.dt_min_s,
                        },
                    ));
                }
                dt
            }
        };
        let remaining = t_limit_s - self.time_s;
        Ok(if remaining <= dt_stable {
            (remaining, true)
        } else if remaining < 2.0 * dt_stable {
            (0.5 * remaining, false)
        } else {
            (dt_stable, false)
        })
    }

    fn error(&self, stage: Stage, index: Option<usize>, failure: FailureKind) -> SimError {
        SimError {
            time_s: self.time_s,
            step: self.stats.steps,
            stage,
            particle: index.and_then(|i| self.ps.id.get(i).copied()),
            failure,
        }
    }

    fn needs_rebuild(&self) -> bool {
        let n = self.ps.len();
        if self.nl.len() != n || self.ref_x.len() != n {
            return true;
        }
        let ps = &self.ps;
        let d2 = self.largest_shift_sq(|i| (ps.x[i], ps.y[i]), |_, i| ps.x[i]);
        // Two particles approach by at most twice the largest displacement; keep room for the coming step and
        // its shift.
        let ahead =
            2.0 * self.max_speed.max(self.paddle_speed) * self.stats.last_dt_s + self.shift_cap();
        let reach = 2.0 * (d2.sqrt() + ahead);
        reach.is_nan() || reach >= self.skin()
    }

    fn rebuild_neighbours(&mut self) {
        let nb = self.ps.n_boundary;
        // Re-sort fluid by cell so that neighbours sit close in memory.
        self.sorter.build(
            Points::new(&self.ps.x[nb..], &self.ps.y[nb..]),
            self.list_radius,
        );
        self.perm.clear();
        self.perm.extend_from_slice(self.sorter.order());
        let ps = &mut self.ps;
        for arr in [
            &mut ps.x,
            &mut ps.y,
            &mut ps.vx,
            &mut ps.vy,
            &mut ps.rho,
            &mut ps.p,
        ] {
            permute(&mut arr[nb..], &self.perm, &mut self.scratch_f);
        }
        permute(&mut ps.id[nb..], &self.perm, &mut self.scratch_u);
        // Leapfrog's carried rates follow their particles, and so do the indices of their extremes.
        if let Some(st) = &mut self.carried {
            let r = &mut self.rates;
            for arr in [&mut r.ax, &mut r.ay, &mut r.drho] {
                permute(&mut arr[nb..], &self.perm, &mut self.scratch_f);
            }
            for i in [&mut st.max_accel_sq.1, &mut st.max_visc.1] {
                if let Some(k) = i
                    .checked_sub(nb)
                    .and_then(|old| self.perm.iter().position(|&j| j as usize == old))
                {
                    *i = nb + k;
                }
            }
        }
        let pts = Points::new(&ps.x, &ps.y);
        self.cells.build(pts, self.list_radius);
        self.cells.fill(pts, self.list_radius, &mut self.nl);
        self.ref_x.clear();
        self.ref_x.extend_from_slice(&ps.x);
        self.ref_y.clear();
        self.ref_y.extend_from_slice(&ps.y);
        self.stats.neighbour_rebuilds += 1;
    }

    fn update_pressure(&mut self) {
        let (rho0, b, gamma) = (
            self.params.rho0_kg_m3,
            self.params.tait_b(),
            self.params.gamma,
        );
        let ps = &mut self.ps;
        let (ne, nb) = (ps.n_evolving, ps.n_boundary);
        ps.p[..ne]
            .par_iter_mut()
            .zip(&ps.rho[..ne])
            .with_min_len(1024)
            .for_each(|(p, &r)| *p = eos(r, rho0, b, gamma));
        ps.p[nb..]
            .par_iter_mut()
            .zip(&ps.rho[nb..])
            .with_min_len(1024)
            .for_each(|(p, &r)| *p = eos(r, rho0, b, gamma));
        if self.params.boundary.boundary_continuity() {
            for i in ne..nb {
                let j = ps.mirror_parent[i] as usize;
                ps.p[i] = ps.p[j];
                ps.rho[i] = ps.rho[j];
            }
            return;
        }
        // Adami et al. (2012), eq. 27: p_w = Σ_f (p_f + ρ_f (g − a_w)·(r_w − r_f)) W_wf / Σ_f W_wf, a_w the
        // wall's acceleration (the paddle's; 0 elsewhere).
        let kernel = *self.model.kernel();
        let [gx, gy] = self.params.gravity_m_s2;
        let wall_ax = &self.wall_ax;
        let nl = &self.nl;
        let (x, y, rho_f, p_f) = (&ps.x, &ps.y, &ps.rho, &ps.p);
        let mut wall_p = std::mem::take(&mut self.scratch_f);
        wall_p.resize(ne, 0.0);
        wall_p
            .par_iter_mut()
            .enumerate()
            .with_min_len(256)
            .for_each(|(w, pw)| {
                let (mut num, mut den) = (0.0, 0.0);
                for &f in nl.row(w) {
                    let f = f as usize;
                    if f < nb {
                        continue;
                    }
                    let (dx, dy) = (x[w] - x[f], y[w] - y[f]);
                    let wgt = kernel.w((dx * dx + dy * dy).sqrt());
                    num += wgt * (p_f[f] + rho_f[f] * ((gx - wall_ax[w]) * dx + gy * dy));
                    den += wgt;
                }
                *pw = if den > 0.0 { (num / den).max(0.0) } else { 0.0 };
            });
        ps.p[..ne].copy_from_slice(&wall_p);
        self.scratch_f = wall_p;
        for i in ne..nb {
            let j = ps.mirror_parent[i] as usize;
            let ax = gx - self.wall_ax[j];
            ps.p[i] =
                (ps.p[j] + rho0 * (ax * (ps.x[i] - ps.x[j]) + gy * (ps.y[i] - ps.y[j]))).max(0.0);
        }
        for i in 0..nb {
            ps.rho[i] = self.params.density_at(ps.p[i]);
        }
    }

    /// Pack the current state and compute the rates from it.
    fn rates(&mut self) -> RateStats {
        pack(&self.ps, &mut self.packed);
        if self.model.needs_density_gradients() {
            self.model.density_gradients(
                &self.ps,
                &mut self.packed,
                &self.nl,
                &mut self.density_gradients,
            );
        }
        let x_held = self.x_held();
        self.model
            .rates(&self.ps, &self.packed, &self.nl, x_held, &mut self.rates)
    }

    /// Beyond this abscissa (m) particles are held at rest this step: the wave front of
    /// [`super::Activity::HeldAheadOfWaveFront`] at the step's start (it moves c dt ≪ its margin in a step).
    fn x_held(&self) -> f64 {
        match self.params.held_ahead {
            None => f64::INFINITY,
            Some(a) => a.x0_m + a.celerity_m_s * self.time_s,
        }
    }

    fn predict(&mut self, dt: f64) {
        let half = 0.5 * dt;
        let ps = &mut self.ps;
        let (nb, ne) = (ps.n_boundary, ps.n_evolving);
        // Only what the corrector reads: fluid state, and the density of evolving boundary particles.
        self.x0[nb..].copy_from_slice(&ps.x[nb..]);
        self.y0[nb..].copy_from_slice(&ps.y[nb..]);
        self.vx0[nb..].copy_from_slice(&ps.vx[nb..]);
        self.vy0[nb..].copy_from_slice(&ps.vy[nb..]);
        self.rho0[nb..].copy_from_slice(&ps.rho[nb..]);
        self.rho0[..ne].copy_from_slice(&ps.rho[..ne]);
        let r = &self.rates;
        let fs = free_surface(self.params.free_surface, self.params.rho0_kg_m3);
        for_each_fluid(ps, |i, x, y, vx, vy, rho| {
            *x += half * *vx;
            *y += half * *vy;
            *vx += half * r.ax[i];
            *vy += half * r.ay[i];
            *rho = fs(*rho + half * r.drho[i]);
        });
        let floor = self.params.rho0_kg_m3;
        for i in 0..ne {
            ps.rho[i] = (ps.rho[i] + half * r.drho[i]).max(floor);
        }
    }

    fn correct(&mut self, dt: f64) {
        let ps = &mut self.ps;
        let ne = ps.n_evolving;
        let r = &self.rates;
        let (x0, y0, vx0, vy0, rho0) = (&self.x0, &self.y0, &self.vx0, &self.vy0, &self.rho0);
        let fs = free_surface(self.params.free_surface, self.params.rho0_kg_m3);
        // ρ^{n+1} = ρ^n (2 − ε)/(2 + ε), ε = −(dρ/dt)^{n+½} dt / ρ^{n+½} (DualSPHysics' symplectic density).
        let density = |i: usize, rho_half: f64| {
            let eps = -r.drho[i] / rho_half * dt;
            rho0[i] * (2.0 - eps) / (2.0 + eps)
        };
        for_each_fluid(ps, |i, x, y, vx, vy, rho| {
            let (ux, uy) = (vx0[i] + dt * r.ax[i], vy0[i] + dt * r.ay[i]);
            *x = x0[i] + 0.5 * dt * (vx0[i] + ux);
            *y = y0[i] + 0.5 * dt * (vy0[i] + uy);
            *vx = ux;
            *vy = uy;
            *rho = fs(density(i, *rho));
        });
        let floor = self.params.rho0_kg_m3;
        for i in 0..ne {
            ps.rho[i] = density(i, ps.rho[i]).max(floor);
        }
    }

    /// Leapfrog stage 3: x += dt v + dt²/2 a, and the predicted v* = v + dt a, ρ* = ρ + dt dρ/dt that the end
    /// evaluation reads (Price et al. 2018: v* is the half-step kick's velocity kicked on by the same rate).
    fn leapfrog_predict(&mut self, dt: f64) {
        let ps = &mut self.ps;
        let ne = ps.n_evolving;
        let r = &self.rates;
        let fs = free_surface(self.params.free_surface, self.params.rho0_kg_m3);
        for_each_fluid(ps, |i, x, y, vx, vy, rho| {
            *x += dt * (*vx + 0.5 * dt * r.ax[i]);
            *y += dt * (*vy + 0.5 * dt * r.ay[i]);
            *vx += dt * r.ax[i];
            *vy += dt * r.ay[i];
            *rho = fs(*rho + dt * r.drho[i]);
        });
        if self.params.boundary.boundary_continuity() {
            let floor = self.params.rho0_kg_m3;
            for i in 0..ne {
                ps.rho[i] = (ps.rho[i] + dt * r.drho[i]).max(floor);
            }
        }
    }

    /// Leapfrog stage 5: v = v* + dt/2 (a_end − a_start), ρ likewise: the trapezoidal rule over the step.
    fn leapfrog_correct(&mut self, dt: f64) {
        let ps = &mut self.ps;
        let ne = ps.n_evolving;
        let (r, r0) = (&self.rates, &self.rates_prev);
        let half = 0.5 * dt;
        let fs = free_surface(self.params.free_surface, self.params.rho0_kg_m3);
        for_each_fluid(ps, |i, _, _, vx, vy, rho| {
            *vx += half * (r.ax[i] - r0.ax[i]);
            *vy += half * (r.ay[i] - r0.ay[i]);
            *rho = fs(*rho + half * (r.drho[i] - r0.drho[i]));
        });
        if self.params.boundary.boundary_continuity() {
            let floor = self.params.rho0_kg_m3;
            for i in 0..ne {
                ps.rho[i] = (ps.rho[i] + half * (r.drho[i] - r0.drho[i])).max(floor);
            }
        }
    }

    /// The sponge layer's velocity damping (see [`super::params::Sponge`]).
    fn damp(&mut self, dt: f64) {
        let Some(sp) = self.geometry.sponge else {
            return;
        };
        let nb = self.ps.n_boundary;
        let ps = &mut self.ps;
        ps.vx[nb..]
            .par_iter_mut()
            .zip(&mut ps.vy[nb..])
            .zip(&ps.x[nb..])
            .with_min_len(4096)
            .for_each(|((vx, vy), &x)| {
                if x > sp.x_start_m {
                    let f = sp.factor(x, dt);
                    *vx *= f;
                    *vy *= f;
                }
            });
    }

    /// First offending particle (lowest index, so the report does not depend on threads), and the top speed.
    fn check(&mut self) -> Result<(), SimError> {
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

fn timed<R>(obs: &mut impl StageObserver, stage: Stage, f: impl FnOnce() -> R) -> R {
    obs.begin(stage);
    let r = f();
    obs.end(stage);
    r
}

/// The free-surface rule as a density map.
fn free_surface(rule: FreeSurfaceRule, rho0: f64) -> impl Fn(f64) -> f64 + Sync {
    let beta_rho0 = match rule {
        FreeSurfaceRule::Off => f64::NEG_INFINITY,
        FreeSurfaceRule::Koshizuka1996 { beta } => beta * rho0,
    };
    move |rho| if rho < beta_rho0 { rho0 } else { rho }
}

/// `f(i, x, y, vx, vy, ρ)` on every fluid particle i, in parallel: the integrators' per-particle updates.
fn for_each_fluid(
    ps: &mut Particles,
    f: impl Fn(usize, &mut f64, &mut f64, &mut f64, &mut f64, &mut f64) + Sync + Send,
) {
    let nb = ps.n_boundary;
    ps.x[nb..]
        .par_iter_mut()
        .zip(&mut ps.y[nb..])
        .zip(&mut ps.vx[nb..])
        .zip(&mut ps.vy[nb..])
        .zip(&mut ps.rho[nb..])
        .enumerate()
        .with_min_len(1024)
        .for_each(|(k, ((((x, y), vx), vy), rho))| f(nb + k, x, y, vx, vy, rho));
}

/// `a[k] = a[perm[k]]`, through `scratch`.
fn permute<T: Copy + Send + Sync>(a: &mut [T], perm: &[u32], scratch: &mut Vec<T>) {
    scratch.clear();
    scratch.extend(perm.iter().map(|&j| a[j as usize]));
    a.copy_from_slice(scratch);
}

#[cfg(test)]
mod tests;
