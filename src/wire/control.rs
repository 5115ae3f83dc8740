//! The node's state and its control: the mode, `status`, the `ctl/step` request, the scene `ctl/state` reports,
//! the reply to every `ctl/*` query, and the recorded control events.

use super::tags::{ControlEventSchema, ControlReplySchema, StatusSchema, StepRequestSchema};
use crate::cosim::{Outputs, Status};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// How the node advances time.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// Waits for the controller: time advances only on `ctl/step`.
    Lockstep,
    /// Paced to the wall clock (one simulated second per second); reports its lag.
    Realtime,
    /// As fast as it can.
    Free,
    /// Not a node: `sphflume run --record`.
    Batch,
}

impl Mode {
    pub fn name(self) -> &'static str {
        match self {
            Mode::Lockstep => "lockstep",
            Mode::Realtime => "realtime",
            Mode::Free => "free",
            Mode::Batch => "batch",
        }
    }
}

/// `status` (out): time, step, particles, mode, command counters and the last error.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct StatusMsg {
    pub schema: StatusSchema,
    pub id: String,
    pub mode: Mode,
    /// Paused by `ctl/pause` (free and real-time modes).
    pub paused: bool,
    /// Free and real-time modes stop at the scene's `run.end_time_s`; `ctl/reset` starts again.
    pub finished: bool,
    /// Real-time mode: how far the simulation is behind the wall clock (s; 0 when on time). Otherwise 0.
    pub lag_s: f64,
    /// Messages the node could not take because its inbound queue was full (counted, never applied).
    pub dropped_inbound: u64,
    /// The last error: a blow-up, a rejected command, or a refused control request.
    pub last_error: Option<String>,
    /// Episodes begun before this one: 0 until the first `ctl/reset`, one more at each (version 2 added it, so
    /// that a recording's log time, which never goes back, still tells its episodes apart).
    pub episode: u64,
    /// The component's own counters (time, step, dt, particles, accepted and rejected commands by reason,
    /// fluid particles lost through the open top or end).
    #[serde(flatten)]
    pub sim: Status,
}

/// `ctl/step` request payload (optional: an empty payload steps by the publication interval).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct StepRequest {
    pub schema: StepRequestSchema,
    /// How far to advance (s), > 0. Default: the publication interval.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub h_s: Option<f64>,
}

/// The scene a node runs, as `ctl/state` reports it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SceneInfo {
    /// The scene file's path as given.
    pub source: String,
    /// The file's text as read.
    pub text: String,
    /// `--set` overrides applied to it.
    pub overrides: Vec<String>,
    /// Fingerprint of the validated scene (hex).
    pub fingerprint: String,
    pub end_time_s: f64,
    /// Publication interval (s).
    pub interval_s: f64,
    /// Whether the paddle takes `paddle/cmd`.
    pub takes_commands: bool,
}

/// The reply to every `ctl/*` query.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ControlReply {
    pub schema: ControlReplySchema,
    pub id: String,
    /// `step`, `pause`, `resume`, `reset` or `state`.
    pub action: String,
    /// Whether the request was carried out; if not, `error` says why.
    pub ok: bool,
    pub error: Option<String>,
    pub mode: Mode,
    pub paused: bool,
    /// Simulated time after the request (s).
    pub t_s: f64,
    /// `step`: the outputs at the new time, every probe with its kind and unit (new in v2: the unit).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub outputs: Option<Outputs>,
    /// `state`: the scene.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scene: Option<SceneInfo>,
}

/// Recorded (`ctl/events`): a control request that changed the simulation, so that replay can repeat it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ControlEvent {
    pub schema: ControlEventSchema,
    /// Simulated time when it was carried out (s), before it.
    pub t_s: f64,
    /// `reset` (back to t = 0), `pause` or `resume`.
    pub action: String,
}
