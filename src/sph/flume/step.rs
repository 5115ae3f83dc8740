//! The step, a numbered list of stage calls, each timed through the caller's observer ([`Stage`] names them):
//!
//! 1. the integrator's stages, which bring the particles to the step's end and choose the step's size:
//!    S1–S6 for [`Integrator::Symplectic`], L1–L6 for [`Integrator::Leapfrog`] (numbered in their functions);
//! 2. the sponge's damping, in scenes with a sponge;
//! 3. the pressure of the new state, so that what probes read, and the next step's first force pass, see it;
//! 4. the clock and the counters;
//! 5. the blow-up checks.

use super::{Flume, StageObserver};
use crate::sph::error::{FailureKind, SimError, Stage};
use crate::sph::methods::{Integrator, TimeStepControl};
use crate::sph::pair::RateStats;

impl Flume {
    /// Stages 1–5 of one step that does not pass `t_limit_s`; returns the step taken (s).
    pub(super) fn step_stages(
        &mut self,
        t_limit_s: f64,
        obs: &mut impl StageObserver,
    ) -> Result<f64, SimError> {
        // 1. The integrator's stages.
        let (dt, t_new, stats) = match self.params.integrator {
            Integrator::Symplectic => self.symplectic_stages(t_limit_s, obs)?,
            Integrator::Leapfrog => self.leapfrog_stages(t_limit_s, obs)?,
        };
        // 2. The sponge.
        if let Some(sponge) = self.geometry.sponge {
            timed(obs, Stage::Sponge, || sponge.damp(&mut self.ps, dt));
        }
        // 3. Pressure of the new state.
        timed(obs, Stage::Pressure, || self.update_pressure());
        // 4. Clock and counters.
        self.time_s = t_new;
        self.stats.steps += 1;
        self.stats.held_particle_steps += stats.held as u64;
        self.stats.last_dt_s = dt;
        self.stats.min_dt_s = self.stats.min_dt_s.min(dt);
        self.stats.max_dt_s = self.stats.max_dt_s.max(dt);
        // 5. Blow-up checks.
        timed(obs, Stage::Check, || self.check())?;
        // 6. The sensors integrate over the step (only with sampling probes).
        if let Some(mut sensors) = self.sensors.take() {
            timed(obs, Stage::Sensors, || sensors.sample(self, dt));
            self.sensors = Some(sensors);
        }
        Ok(dt)
    }

    /// Stage 1 for [`Integrator::Symplectic`], S1–S6; returns the step, the new time and the rates' extremes.
    fn symplectic_stages(
        &mut self,
        t_limit_s: f64,
        obs: &mut impl StageObserver,
    ) -> Result<(f64, f64, RateStats), SimError> {
        // S1. Neighbour list, rebuilt (with the fluid re-sorted by cell) only when the skin may be used up.
        timed(obs, Stage::Neighbours, || {
            self.rebuild_if(self.needs_rebuild())
        });
        // S2. Rates at the start of the step (pressure is current: stage 3 of the last step), and the step size.
        let stats = timed(obs, Stage::Forces, || self.rates());
        let (dt, lands) = self.choose_dt(stats, t_limit_s)?;
        // S3. Predictor: half a step.
        let t_new = if lands { t_limit_s } else { self.time_s + dt };
        timed(obs, Stage::Predict, || {
            self.predict(dt);
            self.move_paddle(self.time_s + 0.5 * dt);
        });
        // S4. Pressure and rates at the half step.
        timed(obs, Stage::Pressure, || self.update_pressure());
        timed(obs, Stage::ForcesHalf, || self.rates());
        // S5. Corrector: the full step.
        timed(obs, Stage::Correct, || {
            self.correct(dt);
            self.move_paddle(t_new);
        });
        // S6. Particle shifting, when the scene asks for it.
        if self.shift_cap() > 0.0 {
            timed(obs, Stage::Shift, || self.shift(dt));
        }
        Ok((dt, t_new, stats))
    }

    /// Stage 1 for [`Integrator::Leapfrog`], L1–L6; returns the step, the new time and the extremes of the rates
    /// that set the step.
    fn leapfrog_stages(
        &mut self,
        t_limit_s: f64,
        obs: &mut impl StageObserver,
    ) -> Result<(f64, f64, RateStats), SimError> {
        // L1. Rates at the start of the step: the last step's end evaluation, or computed now (the first step, or
        //     after a change of drive) on a list checked as the symplectic scheme checks it; and the step size.
        let stats = self.leapfrog_start_rates(obs);
        let (dt, lands) = self.choose_dt(stats, t_limit_s)?;
        let t_new = if lands { t_limit_s } else { self.time_s + dt };
        // L2. Neighbour list, rebuilt when the step's end positions, known exactly now (to within the shift), may
        //     have used up the skin.
        timed(obs, Stage::Neighbours, || {
            self.rebuild_if(self.end_reach(dt, t_new) + 2.0 * self.shift_cap() >= self.skin())
        });
        // L3. Kick and drift: positions to the end of the step, velocity and density predicted there.
        timed(obs, Stage::Predict, || {
            self.leapfrog_predict(dt);
            self.move_paddle(t_new);
        });
        // L4. Particle shifting, when the scene asks for it, so that the end evaluation sees where they are: along
        //     the directions of the step's start (L1's rates) when folded into the force pass, else from a gather
        //     of its own.
        if self.shift_folded() {
            timed(obs, Stage::Shift, || self.shift_by_folded(dt));
        } else if self.shift_cap() > 0.0 {
            timed(obs, Stage::Shift, || self.shift(dt));
        }
        // L5. Pressure and rates at the end of the step, from the predicted state.
        timed(obs, Stage::Pressure, || self.update_pressure());
        self.rates_prev.resize(self.ps.len());
        std::mem::swap(&mut self.rates, &mut self.rates_prev);
        let end = timed(obs, Stage::Forces, || self.rates());
        // L6. Second kick: half the change of the rates over the step.
        timed(obs, Stage::Correct, || self.leapfrog_correct(dt));
        self.carried = Some(end);
        Ok((dt, t_new, stats))
    }

    /// L1's rates: the carried ones, or computed now and marked carried at once, so that an L2 re-sort permutes
    /// them (and their shift directions and extremes) with their particles.
    pub(super) fn leapfrog_start_rates(&mut self, obs: &mut impl StageObserver) -> RateStats {
        if let Some(s) = self.carried {
            return s;
        }
        timed(obs, Stage::Neighbours, || {
            self.rebuild_if(self.needs_rebuild())
        });
        let stats = timed(obs, Stage::Forces, || self.rates());
        self.carried = Some(stats);
        stats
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
}

fn timed<R>(obs: &mut impl StageObserver, stage: Stage, f: impl FnOnce() -> R) -> R {
    obs.begin(stage);
    let r = f();
    obs.end(stage);
    r
}
