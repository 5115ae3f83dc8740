//! The schema tags: the `schema` field every message carries, whose only value is its schema name and version;
//! and the parsing of an inbound payload, bounded in size, with errors that name the schema.

use schemars::JsonSchema;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

/// A one-value enum whose only value is the schema name: serde refuses any other, schemars writes it as the only
/// allowed value. The variant names the version (`V1` unless given). A message's version goes up when its fields
/// or their meaning change; the schema file of the old version leaves `schemas/` with it.
macro_rules! schema_tag {
    ($name:ident, $value:literal) => {
        schema_tag!($name, V1, $value);
    };
    ($name:ident, $version:ident, $value:literal) => {
        #[doc = concat!("Always `\"", $value, "\"`.")]
        #[derive(
            Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema,
        )]
        pub enum $name {
            #[default]
            #[serde(rename = $value)]
            $version,
        }
        impl $name {
            pub const NAME: &'static str = $value;
        }
    };
}

schema_tag!(PaddleCmdSchema, "sphflume.paddle_cmd.v1");
schema_tag!(GaugesSchema, V2, "sphflume.gauges.v2");
schema_tag!(WallLoadsSchema, V2, "sphflume.wall_loads.v2");
schema_tag!(StatusSchema, V2, "sphflume.status.v2");
schema_tag!(StepRequestSchema, "sphflume.step_request.v1");
schema_tag!(ControlReplySchema, V2, "sphflume.control_reply.v2");
schema_tag!(RejectedSchema, "sphflume.rejected.v1");
schema_tag!(ControlEventSchema, "sphflume.control_event.v1");
schema_tag!(WorkRequestSchema, "sphflume.work_request.v1");
schema_tag!(WorkReplySchema, "sphflume.work_reply.v1");

/// Parse a payload of at most `max` bytes (anything longer is malformed before it is parsed), or say why it is
/// malformed: the reason names `schema` and what is wrong.
pub(super) fn parse_bounded<T: DeserializeOwned>(
    payload: &[u8],
    max: usize,
    schema: &str,
) -> Result<T, String> {
    if payload.len() > max {
        return Err(format!(
            "{schema}: payload of {} bytes is over the {max}-byte limit",
            payload.len()
        ));
    }
    serde_json::from_slice(payload).map_err(|e| format!("{schema}: {e}"))
}
