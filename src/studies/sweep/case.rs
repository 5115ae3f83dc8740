//! The cases a sweep can run: each one's shipped scene with the overrides of its validation test, its default
//! spacings, and the error it is measured by (the metric of that test, from [`crate::cases`]).

use crate::cases::{self, CaseError};
use crate::scene::Scene;
use std::path::Path;

/// The cases a sweep can run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SweepCase {
    /// The seed's dam break (n² = 2): surge-front RMS error against Martin & Moyce (1952) on their clock (gate delay).
    DamBreak,
    /// The seed's solitary wave: the worse of |celerity error| against √(g(d + H)) between gauges 2 m apart and
    /// the height lost between them (the celerity alone hardly changes with resolution: 0.2–0.3 %).
    Solitary,
    /// The seed's regular waves: worst height error at the gauges 2.0–3.5 m from the paddle.
    Regular,
    /// Non-breaking run-up on the 1:19.85 beach: |run-up error| against the run-up law.
    Beach,
}

pub const CASES: &[&str] = &["dam-break", "solitary", "regular", "beach"];

impl SweepCase {
    pub fn parse(name: &str) -> Option<SweepCase> {
        match name {
            "dam-break" => Some(SweepCase::DamBreak),
            "solitary" => Some(SweepCase::Solitary),
            "regular" => Some(SweepCase::Regular),
            "beach" => Some(SweepCase::Beach),
            _ => None,
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            SweepCase::DamBreak => "dam-break",
            SweepCase::Solitary => "solitary",
            SweepCase::Regular => "regular",
            SweepCase::Beach => "beach",
        }
    }
    /// What the error is.
    pub fn metric(self) -> &'static str {
        match self {
            SweepCase::DamBreak => "surge-front RMS error vs Martin & Moyce (their gate delay)",
            SweepCase::Solitary => {
                "worst of |celerity error| vs √(g(d+H)) and height loss over 2 m"
            }
            SweepCase::Regular => "worst height error at the gauges vs target H",
            SweepCase::Beach => "|run-up error| vs the run-up law",
        }
    }
    /// The shipped scene and the overrides of its validation test (before resolution and variant).
    pub fn scene(self) -> (&'static str, Vec<String>) {
        let s = |v: &[&str]| v.iter().map(|x| x.to_string()).collect::<Vec<_>>();
        match self {
            SweepCase::DamBreak => ("dam_break_zheng2012.toml", vec![]),
            // The paddle 0.2 m from the back wall (room for the wall lines at dx = 0.02 m), gauges 1.5, 2.5 and
            // 3.5 m from it as in the scene; every spacing divides the paddle's and the water's extents.
            SweepCase::Solitary => (
                "solitary_zheng2012.toml",
                s(&[
                    "sph.h_over_dx=2.0",
                    "sph.boundary={method=\"mirror_particles\",layers=4}",
                    "paddle.x_rest_m=0.2",
                    "fluid.0.x_m=0.2",
                    "fluid.0.width_m=4.9",
                    "probes=[{name=\"g1.5\",kind=\"surface_elevation\",x_m=1.7},{name=\"g2.5\",kind=\"surface_elevation\",x_m=2.7},{name=\"g3.5\",kind=\"surface_elevation\",x_m=3.7}]",
                ]),
            ),
            // The validation test's 7 m flume with the paddle 0.35 m from the back wall (room for the wall lines
            // at dx = 0.05 m); gauges 2.0–4.35 m from the paddle.
            SweepCase::Regular => (
                "regular_zheng2012.toml",
                s(&[
                    "tank.length_m=7.35",
                    "paddle.x_rest_m=0.35",
                    "fluid.0.x_m=0.35",
                    "fluid.0.width_m=7.0",
                    "sponge={x_start_m=5.35,x_end_m=7.35,strength_per_s=10.0}",
                    "run.end_time_s=10.0",
                    "probes=[{name=\"g2.0\",kind=\"surface_elevation\",x_m=2.35},{name=\"g2.7\",kind=\"surface_elevation\",x_m=3.05},{name=\"g3.5\",kind=\"surface_elevation\",x_m=3.85},{name=\"r4.0\",kind=\"surface_elevation\",x_m=4.35},{name=\"r4.35\",kind=\"surface_elevation\",x_m=4.7}]",
                ]),
            ),
            // The paddle 0.28 m from the back wall (room for the wall lines and the 0.066 m stroke at
            // dx = 0.02 m) and everything else moved with it: 2 m of flat bed before the 1:19.85 toe, as in the
            // scene; 0.28 m and the 8.4 m of water are whole numbers of every default spacing.
            SweepCase::Beach => (
                "beach_runup_nonbreaking.toml",
                s(&[
                    "tank.length_m=8.68",
                    "paddle.x_rest_m=0.28",
                    "fluid.0.x_m=0.28",
                    "fluid.0.width_m=8.4",
                    "beach.x_toe_m=2.28",
                    "probes=[{name=\"runup\",kind=\"runup\"}]",
                ]),
            ),
        }
    }
    /// Default spacings (m): four, the particle count spanning 8× or more, each dividing the case's extents (a
    /// block that is not a whole number of spacings leaves a sliver at a wall).
    pub fn default_dx(self) -> Vec<f64> {
        match self {
            SweepCase::DamBreak => vec![0.01, 0.005, 0.0025, 0.00125],
            SweepCase::Solitary => vec![0.02, 0.0125, 0.01, 0.00625],
            SweepCase::Regular => vec![0.05, 0.035, 0.025, 0.0175],
            SweepCase::Beach => vec![0.02, 0.014, 0.01, 0.007],
        }
    }
    /// Run the case on `scene` and return its error and the time steps it took.
    pub fn error(
        self,
        scene: &Scene,
        reference_dir: Option<&Path>,
    ) -> Result<(f64, u64), CaseError> {
        Ok(match self {
            SweepCase::DamBreak => {
                let r = cases::dam_break(scene, reference_dir)?;
                (r.error, r.steps)
            }
            SweepCase::Solitary => {
                let r = cases::solitary(scene, 4.0)?;
                (r.celerity_error.abs().max(r.height_loss.abs()), r.steps)
            }
            SweepCase::Regular => {
                let r = cases::regular(scene, (7.0, 10.0), (7.0, 10.0))?;
                (r.height_error.abs(), r.steps)
            }
            SweepCase::Beach => {
                let r = cases::beach(scene, reference_dir)?;
                (r.runup_error.abs(), r.steps)
            }
        })
    }
}
