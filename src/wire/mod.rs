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

use crate::cosim::{Outputs, ProbeValue, Status};
use crate::sph::PaddleCommand;
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// A one-value enum whose only value is the schema name: serde refuses any other, schemars writes it as the only
/// allowed value.
macro_rules! schema_tag {
    ($name:ident, $value:literal) => {
        #[doc = concat!("Always `\"", $value, "\"`.")]
        #[derive(
            Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema,
        )]
        pub enum $name {
            #[default]
            #[serde(rename = $value)]
            V1,
        }
        impl $name {
            pub const NAME: &'static str = $value;
        }
    };
}

schema_tag!(PaddleCmdSchema, "sphflume.paddle_cmd.v1");
schema_tag!(GaugesSchema, "sphflume.gauges.v1");
schema_tag!(WallLoadsSchema, "sphflume.wall_loads.v1");
schema_tag!(StatusSchema, "sphflume.status.v1");
schema_tag!(StepRequestSchema, "sphflume.step_request.v1");
schema_tag!(ControlReplySchema, "sphflume.control_reply.v1");
schema_tag!(RejectedSchema, "sphflume.rejected.v1");
schema_tag!(ControlEventSchema, "sphflume.control_event.v1");
schema_tag!(WorkRequestSchema, "sphflume.work_request.v1");
schema_tag!(WorkReplySchema, "sphflume.work_reply.v1");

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
    if payload.len() > MAX_COMMAND_BYTES {
        return Err(format!(
            "{}: payload of {} bytes is over the {MAX_COMMAND_BYTES}-byte limit",
            PaddleCmdSchema::NAME,
            payload.len()
        ));
    }
    serde_json::from_slice(payload).map_err(|e| format!("{}: {e}", PaddleCmdSchema::NAME))
}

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
    /// The component's own counters (time, step, dt, particles, accepted and rejected commands by reason).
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
    /// `step`: the outputs at the new time.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub outputs: Option<Outputs>,
    /// `state`: the scene.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scene: Option<SceneInfo>,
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
    if payload.len() > MAX_WORK_REQUEST_BYTES {
        return Err(format!(
            "{}: payload of {} bytes is over the {MAX_WORK_REQUEST_BYTES}-byte limit",
            WorkRequestSchema::NAME,
            payload.len()
        ));
    }
    serde_json::from_slice(payload).map_err(|e| format!("{}: {e}", WorkRequestSchema::NAME))
}

/// Foxglove's `foxglove.PointCloud` (JSON encoding: `data` is base64), so a recording opens in Foxglove as is.
/// Recorded on `particles`: one point per particle with `x`, `y`, `z` (= 0), `vx`, `vy` (m/s), `p` (Pa) and
/// `fluid` (1 fluid, 0 boundary), all float32.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[schemars(rename = "foxglove.PointCloud")]
pub struct PointCloud {
    pub timestamp: Timestamp,
    pub frame_id: String,
    pub pose: Pose,
    /// Bytes per point.
    pub point_stride: u32,
    pub fields: Vec<PackedElementField>,
    /// Points, little-endian, base64.
    #[schemars(extend("contentEncoding" = "base64"))]
    pub data: String,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Timestamp {
    pub sec: u32,
    pub nsec: u32,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Vector3 {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Quaternion {
    pub x: f64,
    pub y: f64,
    pub z: f64,
    pub w: f64,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct Pose {
    pub position: Vector3,
    pub orientation: Quaternion,
}

/// A field of each point: name, byte offset, and type (Foxglove's numeric type: 7 = FLOAT32, 8 = FLOAT64).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct PackedElementField {
    pub name: String,
    pub offset: u32,
    #[serde(rename = "type")]
    pub type_: u32,
}

impl PointCloud {
    /// The particles now, at simulated time `t_s`.
    pub fn of(t_s: f64, ps: &crate::sph::Particles) -> PointCloud {
        const NAMES: [&str; 7] = ["x", "y", "z", "vx", "vy", "p", "fluid"];
        let mut bytes = Vec::with_capacity(ps.len() * 4 * NAMES.len());
        for i in 0..ps.len() {
            let fluid = matches!(ps.kind(i), crate::sph::ParticleKind::Fluid);
            for v in [
                ps.x[i],
                ps.y[i],
                0.0,
                ps.vx[i],
                ps.vy[i],
                ps.p[i],
                fluid as u8 as f64,
            ] {
                bytes.extend_from_slice(&(v as f32).to_le_bytes());
            }
        }
        let ns = (t_s.max(0.0) * 1e9).round() as u64;
        PointCloud {
            timestamp: Timestamp {
                sec: (ns / 1_000_000_000) as u32,
                nsec: (ns % 1_000_000_000) as u32,
            },
            frame_id: "flume".into(),
            pose: Pose {
                position: Vector3 {
                    x: 0.0,
                    y: 0.0,
                    z: 0.0,
                },
                orientation: Quaternion {
                    x: 0.0,
                    y: 0.0,
                    z: 0.0,
                    w: 1.0,
                },
            },
            point_stride: 4 * NAMES.len() as u32,
            fields: NAMES
                .iter()
                .enumerate()
                .map(|(k, n)| PackedElementField {
                    name: n.to_string(),
                    offset: 4 * k as u32,
                    type_: 7,
                })
                .collect(),
            data: base64(&bytes),
        }
    }
}

/// Standard base64 with padding.
pub fn base64(bytes: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for c in bytes.chunks(3) {
        let n = (c[0] as u32) << 16
            | (*c.get(1).unwrap_or(&0) as u32) << 8
            | *c.get(2).unwrap_or(&0) as u32;
        for k in 0..4 {
            if k <= c.len() {
                s.push(A[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                s.push('=');
            }
        }
    }
    s
}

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
    /// Key suffix under `sphflume/@v1/<id>/`, and MCAP topic.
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn committed_message_schemas_are_current() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("schemas");
        for (name, text) in all_schemas() {
            let committed = std::fs::read_to_string(dir.join(&name))
                .unwrap_or_else(|e| panic!("schemas/{name}: {e}"));
            assert!(
                committed == text,
                "schemas/{name} is stale: run `cargo run -- schema --all schemas`"
            );
        }
    }

    #[test]
    fn commands_parse_or_say_why_not() {
        let ok = parse_command(
            br#"{"schema":"sphflume.paddle_cmd.v1","t_s":0.1,"x_m":0.01,"u_m_s":0.0}"#,
        )
        .unwrap();
        assert_eq!(ok, PaddleCmdMsg::new(0.1, 0.01, 0.0));
        for (bad, why) in [
            (
                &br#"{"schema":"sphflume.paddle_cmd.v2","t_s":0.1,"x_m":0.0,"u_m_s":0.0}"#[..],
                "unknown variant",
            ),
            (
                br#"{"schema":"sphflume.paddle_cmd.v1","t_s":"soon","x_m":0.0,"u_m_s":0.0}"#,
                "invalid type",
            ),
            (
                br#"{"schema":"sphflume.paddle_cmd.v1","t_s":0.1,"x_m":0.0}"#,
                "missing field `u_m_s`",
            ),
            (
                br#"{"schema":"sphflume.paddle_cmd.v1","t_s":1e999,"x_m":0.0,"u_m_s":0.0}"#,
                "number out of range",
            ),
            (b"\xff\xfe", "expected value"),
        ] {
            let e = parse_command(bad).unwrap_err();
            assert!(e.contains(why), "{e}");
        }
        assert!(parse_command(&vec![b' '; MAX_COMMAND_BYTES + 1])
            .unwrap_err()
            .contains("limit"));
    }

    #[test]
    fn base64_matches_the_rfc_examples() {
        for (i, o) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(i.as_bytes()), o);
        }
    }
}
