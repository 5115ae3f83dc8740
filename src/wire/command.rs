//! What comes in on `paddle/cmd`: the command message, its parser with its size limit, and the record of a
//! command refused before it reached the component.

use super::tags::{parse_bounded, PaddleCmdSchema, RejectedSchema};
use crate::sph::PaddleCommand;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// `paddle/cmd` (in): reach displacement `x_m` (m from rest, positive into the flume) with velocity `u_m_s` (m/s)
/// at simulated time `t_s` (s). How a stream of these becomes C¹ paddle motion, and which are rejected, is
/// documented once in `cosim` and `sph::paddle::CommandDrive`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PaddleCmdMsg {
    pub schema: PaddleCmdSchema,
    /// Simulated time the paddle should reach this state (s).
    pub t_s: f64,
    /// Paddle displacement from rest (m), positive into the flume.
    pub x_m: f64,
    /// Paddle velocity (m/s).
    pub u_m_s: f64,
}

impl PaddleCmdMsg {
    pub fn new(t_s: f64, x_m: f64, u_m_s: f64) -> PaddleCmdMsg {
        PaddleCmdMsg {
            schema: PaddleCmdSchema::V1,
            t_s,
            x_m,
            u_m_s,
        }
    }
    pub fn command(&self) -> PaddleCommand {
        PaddleCommand {
            t_s: self.t_s,
            x_m: self.x_m,
            u_m_s: self.u_m_s,
        }
    }
}

/// Longest payload (bytes) a command may have; anything longer is malformed before it is parsed.
pub const MAX_COMMAND_BYTES: usize = 4096;

/// Parse a `paddle/cmd` payload, or say why it is malformed (the reason names the schema and what is wrong).
pub fn parse_command(payload: &[u8]) -> Result<PaddleCmdMsg, String> {
    parse_bounded(payload, MAX_COMMAND_BYTES, PaddleCmdSchema::NAME)
}

/// Recorded (`paddle/cmd/rejected`): a command refused before it reached the component (e.g. malformed JSON).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RejectedMsg {
    pub schema: RejectedSchema,
    /// Simulated time when it arrived (s).
    pub t_s: f64,
    /// Reason code (`malformed`).
    pub code: String,
    pub message: String,
}
