//! What `sphflume run --record` records from a bare flume: outputs and status at every row, particles at their
//! interval, and a failed run's last status.

use super::writer::Recorder;
use crate::scene::Scene;
use crate::sph::Flume;
use crate::wire::{StatusMsg, Topic};

/// What `sphflume run --record` records: outputs and status at every row, particles at their interval.
pub struct RunRecorder {
    pub recorder: Recorder,
    pub id: String,
}

impl RunRecorder {
    /// Record the flume's status now; `finished` as the caller knows it.
    fn status(&mut self, flume: &Flume, finished: bool) -> Result<(), String> {
        let msg = StatusMsg {
            schema: Default::default(),
            id: self.id.clone(),
            mode: crate::wire::Mode::Batch,
            paused: false,
            finished,
            lag_s: 0.0,
            dropped_inbound: 0,
            last_error: flume.failure().map(|e| e.to_string()),
            episode: 0,
            sim: crate::cosim::status_of(flume),
        };
        self.recorder.write(Topic::Status, flume.time(), &msg)
    }
}

impl crate::run::RowSink for RunRecorder {
    fn row(&mut self, scene: &Scene, flume: &Flume) -> Result<(), String> {
        let o = crate::cosim::outputs_of(scene, flume);
        self.recorder.outputs(&self.id, &scene.probes, &o)?;
        self.status(flume, flume.time() >= scene.end_time_s)?;
        self.recorder.particles_if_due(flume)
    }
    fn finish(&mut self, flume: &Flume) -> Result<(), String> {
        if flume.failure().is_some() {
            // The scene is not at hand here; a failed run's status says so through `last_error`.
            self.status(flume, true)?;
        }
        self.recorder.finish()
    }
}
