//! MCAP recording and replay, without zenoh.
//!
//! A recording holds, on channels named by [`Topic`](crate::wire::Topic) and described by the JSON Schemas of
//! [`crate::wire`]: every paddle command received (`paddle/cmd`, at the simulated time it was applied), every
//! command refused before the component (`paddle/cmd/rejected`), every output (`gauges`, `wall/loads`),
//! `status`, control events that change the simulation (`ctl/events`), and, if asked, the particles
//! (`particles`, as `foxglove.PointCloud`; topics are spelt `/gauges`, see [`Topic::mcap_topic`](crate::wire::Topic::mcap_topic)). The scene (file text, overrides, fingerprint) is the metadata record
//! [`SCENE_METADATA`]; the scene file and the paddle time series it names are attachments, which `replay
//! --drive` reads when present. Log time is simulated time in ns and never goes back: after a `ctl/reset` it goes on
//! from the last log time written (a new episode, which `status` counts; the messages' `t_s` starts again from 0). Chunks are zstd-compressed and finished at least every
//! [`FLUSH_INTERVAL`] of wall time, so a killed process leaves a file readable up to its last finished chunk.
//!
//! [`drive`] runs a new simulation with a recording's commands and control events, advancing to each recorded
//! output's time, and reports the largest difference from the recorded outputs: zero (bit-identical) when the
//! recording was made by the same version.
//!
//! The files: `writer` (the MCAP writer), `batch` (what `run --record` records), `scene` (the scene a recording
//! carries), `reader` (reading back, tolerant of damage), `drive` (`replay --drive`), `tests` (every probe kind
//! recorded and replayed).

mod batch;
mod drive;
mod reader;
mod scene;
mod writer;

pub use batch::RunRecorder;
pub use drive::{decode, drive, Decoded, DriveReport};
pub use reader::{read, read_bytes, Recorded, Recording, MAX_CHUNK_EXPANSION};
pub use scene::{
    load_scene, referenced_files, relative_name, RecordedScene, TempDir, SCENE_METADATA,
};
pub use writer::{log_time_ns, Recorder, CHUNK_BYTES, FLUSH_INTERVAL};

#[cfg(test)]
mod tests;
