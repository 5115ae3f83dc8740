//! What a sweep worker takes and answers: the `worker/<id>/run` request (the scene as text, or one sweep point),
//! its parser with its size limit, and the reply.

use super::tags::{parse_bounded, WorkReplySchema, WorkRequestSchema};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// Longest `worker/<id>/run` request (bytes); anything longer is refused before it is parsed.
pub const MAX_WORK_REQUEST_BYTES: usize = 4 << 20;

/// `sphflume/@v1/worker/<id>/run` (the query of `sphflume worker`): run a scene, sent as its text so that a
/// worker needs no shared filesystem. Without `point`, the scene runs to its end time as `sphflume run` runs it
/// and the reply carries its summary and series; with `point`, the worker evaluates one sweep point (the case's
/// error at `dx_m` with `variant`, exactly as `sphflume sweep` does locally) and the reply carries the point.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct WorkRequest {
    pub schema: WorkRequestSchema,
    /// Chosen by the sender, echoed in the reply.
    pub id: String,
    /// The scene file's name, without directories (`.json`: JSON, otherwise TOML), e.g. `dam_break_zheng2012.toml`.
    pub scene_name: String,
    /// The scene file's text.
    pub scene_text: String,
    /// Files the scene refers to (a `paddle.motion.file` time series), by the relative name the scene uses, as
    /// text. A scene naming a file that is not here is refused.
    #[serde(default, skip_serializing_if = "std::collections::BTreeMap::is_empty")]
    pub files: std::collections::BTreeMap<String, String>,
    /// `--set` overrides (`key.path=value`, TOML values), applied in order.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub overrides: Vec<String>,
    /// Evaluate one sweep point instead of running the scene to its end.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub point: Option<PointSpec>,
}

/// A sweep point: the case, the particle spacing and the method variant (see `sphflume sweep --help`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PointSpec {
    /// `dam-break`, `solitary`, `regular` or `beach`.
    pub case: String,
    /// Particle spacing (m).
    pub dx_m: f64,
    /// Method variant, e.g. `defaults`, `wendland_c2`.
    pub variant: String,
}

/// One sweep point as a worker measured it (the columns of `sweep.csv`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PointResult {
    pub case: String,
    pub variant: String,
    pub dx_m: f64,
    /// The length resolution is counted in (`wave height H`, `still water depth d` or `water column height`)
    /// and particles per it.
    pub scale: String,
    pub per_scale: f64,
    pub particles: u64,
    /// Wall time of the run on the worker (s).
    pub wall_s: f64,
    /// Time steps the run took; absent when it failed (or from a worker older than this field).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub steps: Option<u64>,
    /// The case's error (relative); null when the run failed.
    pub error: Option<f64>,
    /// `ok`, or the typed failure the core reported.
    pub status: String,
}

/// The answer of a worker: `ok` with the point, or the summary and series; otherwise `error` says why (a
/// refused request is answered as a zenoh error reply carrying this message).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct WorkReply {
    pub schema: WorkReplySchema,
    /// The request's id (empty when the request did not parse).
    pub id: String,
    /// The worker's id.
    pub worker: String,
    pub ok: bool,
    pub error: Option<String>,
    /// Refused because the worker was running another request; ask again or elsewhere.
    pub busy: bool,
    /// Requests this worker has answered with a result, and refused (malformed, invalid or busy), both
    /// counting this one.
    pub served: u64,
    pub refused: u64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub point: Option<PointResult>,
    /// The run's `summary.json`, as `sphflume run` writes it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub summary: Option<serde_json::Value>,
    /// The run's `series.csv`, byte for byte.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub series_csv: Option<String>,
}

/// Parse a `worker/<id>/run` payload, or say why it is malformed.
pub fn parse_work_request(payload: &[u8]) -> Result<WorkRequest, String> {
    parse_bounded(payload, MAX_WORK_REQUEST_BYTES, WorkRequestSchema::NAME)
}
