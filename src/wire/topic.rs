//! Every topic and schema, declared once: topic names, schema names, the schema text of each message, and the
//! committed `schemas/` files.

use super::command::{PaddleCmdMsg, RejectedMsg};
use super::control::{ControlEvent, ControlReply, StatusMsg, StepRequest};
use super::outputs::{GaugesMsg, WallLoadsMsg};
use super::point_cloud::PointCloud;
use super::tags::*;
use super::work::{WorkReply, WorkRequest};
use schemars::JsonSchema;

/// Everything that travels on the bus or into a recording, declared once: topic (the key suffix and the MCAP
/// channel), schema name and schema.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Topic {
    PaddleCmd,
    Gauges,
    WallLoads,
    Status,
    Rejected,
    ControlEvents,
    Particles,
}

impl Topic {
    pub const ALL: [Topic; 7] = [
        Topic::PaddleCmd,
        Topic::Gauges,
        Topic::WallLoads,
        Topic::Status,
        Topic::Rejected,
        Topic::ControlEvents,
        Topic::Particles,
    ];
    /// Key suffix under `sphflume/@v1/<id>/` (the MCAP topic is [`Topic::mcap_topic`]).
    pub fn name(self) -> &'static str {
        match self {
            Topic::PaddleCmd => "paddle/cmd",
            Topic::Gauges => "gauges",
            Topic::WallLoads => "wall/loads",
            Topic::Status => "status",
            Topic::Rejected => "paddle/cmd/rejected",
            Topic::ControlEvents => "ctl/events",
            Topic::Particles => "particles",
        }
    }
    pub fn from_name(name: &str) -> Option<Topic> {
        Topic::ALL.into_iter().find(|t| t.name() == name)
    }
    /// MCAP topic: the key suffix with a leading `/`, as Foxglove and ROS spell topics (`/gauges`).
    pub fn mcap_topic(self) -> &'static str {
        match self {
            Topic::PaddleCmd => "/paddle/cmd",
            Topic::Gauges => "/gauges",
            Topic::WallLoads => "/wall/loads",
            Topic::Status => "/status",
            Topic::Rejected => "/paddle/cmd/rejected",
            Topic::ControlEvents => "/ctl/events",
            Topic::Particles => "/particles",
        }
    }
    /// The topic of a recorded channel: `/gauges`, or `gauges` as earlier recordings spelt it.
    pub fn from_mcap_topic(topic: &str) -> Option<Topic> {
        Topic::from_name(topic.strip_prefix('/').unwrap_or(topic))
    }
    pub fn schema_name(self) -> &'static str {
        match self {
            Topic::PaddleCmd => PaddleCmdSchema::NAME,
            Topic::Gauges => GaugesSchema::NAME,
            Topic::WallLoads => WallLoadsSchema::NAME,
            Topic::Status => StatusSchema::NAME,
            Topic::Rejected => RejectedSchema::NAME,
            Topic::ControlEvents => ControlEventSchema::NAME,
            Topic::Particles => "foxglove.PointCloud",
        }
    }
    /// The JSON Schema text (as committed in `schemas/`).
    pub fn schema_json(self) -> String {
        match self {
            Topic::PaddleCmd => schema_text::<PaddleCmdMsg>(),
            Topic::Gauges => schema_text::<GaugesMsg>(),
            Topic::WallLoads => schema_text::<WallLoadsMsg>(),
            Topic::Status => schema_text::<StatusMsg>(),
            Topic::Rejected => schema_text::<RejectedMsg>(),
            Topic::ControlEvents => schema_text::<ControlEvent>(),
            Topic::Particles => schema_text::<PointCloud>(),
        }
    }
}

fn schema_text<T: JsonSchema>() -> String {
    serde_json::to_string_pretty(&schemars::schema_for!(T)).expect("a schema serialises") + "\n"
}

/// Every committed schema file: (file name in `schemas/`, text). Messages are named by their schema name;
/// the scene's schema is `scene.schema.json`.
pub fn all_schemas() -> Vec<(String, String)> {
    let mut v: Vec<(String, String)> = Topic::ALL
        .into_iter()
        .map(|t| (format!("{}.schema.json", t.schema_name()), t.schema_json()))
        .collect();
    v.push((
        format!("{}.schema.json", StepRequestSchema::NAME),
        schema_text::<StepRequest>(),
    ));
    v.push((
        format!("{}.schema.json", ControlReplySchema::NAME),
        schema_text::<ControlReply>(),
    ));
    v.push((
        format!("{}.schema.json", WorkRequestSchema::NAME),
        schema_text::<WorkRequest>(),
    ));
    v.push((
        format!("{}.schema.json", WorkReplySchema::NAME),
        schema_text::<WorkReply>(),
    ));
    v.push(("scene.schema.json".into(), crate::scene::schema_json()));
    v
}

/// Write [`all_schemas`] into `dir`.
pub fn write_schemas(dir: &std::path::Path) -> Result<Vec<std::path::PathBuf>, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let mut written = Vec::new();
    for (name, text) in all_schemas() {
        let p = dir.join(name);
        std::fs::write(&p, text).map_err(|e| format!("{}: {e}", p.display()))?;
        written.push(p);
    }
    Ok(written)
}
