//! The wire contract: every message the node publishes, takes or records, as Rust types with serde and
//! schemars. Each message carries its schema name and version in a `schema` field
//! (e.g. `"schema": "sphflume.paddle_cmd.v1"`); a message naming another schema is malformed. The JSON Schemas in
//! `schemas/` are generated from these types by `sphflume schema --all schemas` (a test checks they are
//! current) and are embedded as the MCAP channel schemas.
//!
//! Topics are declared once, in [`Topic`]: the zenoh key of a topic is `sphflume/@v1/<id>/<topic>` (see
//! `bus::keys`), and the MCAP channel of a recorded topic is the same `<topic>`.
//!
//! Nothing here needs zenoh: the recorder, replay and the FMU use these types without the bus.
//!
//! The files: `tags` (the `schema` field), `command` (`paddle/cmd` in), `outputs` (`gauges`, `wall/loads`),
//! `control` (mode, `status`, `ctl/*`), `work` (sweep workers), `point_cloud` (`particles`), `topic` (every topic
//! and schema, and the `schemas/` files).

mod command;
mod control;
mod outputs;
mod point_cloud;
mod tags;
mod topic;
mod work;

pub use command::{parse_command, PaddleCmdMsg, RejectedMsg, MAX_COMMAND_BYTES};
pub use control::{ControlEvent, ControlReply, Mode, SceneInfo, StatusMsg, StepRequest};
pub use outputs::{GaugesMsg, WallLoadsMsg};
pub use point_cloud::{
    base64, PackedElementField, PointCloud, Pose, Quaternion, Timestamp, Vector3,
};
pub use tags::*;
pub use topic::{all_schemas, write_schemas, Topic};
pub use work::{
    parse_work_request, PointResult, PointSpec, WorkReply, WorkRequest, MAX_WORK_REQUEST_BYTES,
};

#[cfg(test)]
mod tests;
