//! What goes out at every publication: the `gauges` and `wall/loads` messages, made from the component's outputs.

use super::tags::{GaugesSchema, WallLoadsSchema};
use crate::cosim::{Outputs, ProbeValue};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// `gauges` (out): every free-surface gauge at one time, with the paddle's state.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct GaugesMsg {
    pub schema: GaugesSchema,
    /// The node's id.
    pub id: String,
    /// Simulated time (s).
    pub t_s: f64,
    /// Steps taken so far.
    pub step: u64,
    /// Paddle displacement from rest (m) and velocity (m/s); 0 without a paddle.
    pub paddle_x_m: f64,
    pub paddle_u_m_s: f64,
    /// The `surface_elevation` probes in scene order: `value` is the elevation above still water (m) at `x_m`.
    pub gauges: Vec<ProbeValue>,
}

/// `wall/loads` (out): pressure probes (Pa) and the force on each wall and on the paddle (N per metre of width).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct WallLoadsMsg {
    pub schema: WallLoadsSchema,
    pub id: String,
    /// Simulated time (s).
    pub t_s: f64,
    pub step: u64,
    /// `pressure`, `wall_force` and `paddle_force` probes in scene order.
    pub loads: Vec<ProbeValue>,
}

impl GaugesMsg {
    pub fn from_outputs(id: &str, o: &Outputs) -> GaugesMsg {
        GaugesMsg {
            schema: GaugesSchema::V1,
            id: id.to_string(),
            t_s: o.t_s,
            step: o.step,
            paddle_x_m: o.paddle_x_m,
            paddle_u_m_s: o.paddle_u_m_s,
            gauges: o.gauges().cloned().collect(),
        }
    }
}

impl WallLoadsMsg {
    pub fn from_outputs(id: &str, o: &Outputs) -> WallLoadsMsg {
        WallLoadsMsg {
            schema: WallLoadsSchema::V1,
            id: id.to_string(),
            t_s: o.t_s,
            step: o.step,
            loads: o.loads().cloned().collect(),
        }
    }
}
