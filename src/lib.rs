//! sphflume: a 2D weakly-compressible SPH numerical wave flume after Zheng, Wang, Zhang & Liu (2012), built as a
//! co-simulation component. Layers, each using only those above it:
//! - [`sph`]: the physics core (no I/O, no clocks; `Flume::advance_to(t)` lands exactly on `t`);
//! - [`scene`]: typed scene files, validated once into the core's types;
//! - [`cosim`]: the component facade every outer interface (bus, FMU, replay) drives;
//! - [`cases`]: the seed's validation cases as functions (what the tests assert and the sweeps chart);
//! - [`wire`]: the bus and recording messages, with their schema versions;
//! - [`record`]: MCAP recording, reading and replay (`--drive`);
//! - `bus` (feature `bus`, on by default): the zenoh node;
//! - [`run`]: driving a flume to an end time with outputs (CSV, summary) and progress, for the CLI;
//! - [`sweep`]: speed against accuracy over resolutions and methods, with its chart;
//! - [`accuracy`]: a target error instead of a spacing, chosen from a sweep;
//! - [`stability`]: where methods fail, mapped;
//! - [`bench`]: throughput measurements.

pub mod accuracy;
pub mod bench;
#[cfg(feature = "bus")]
pub mod bus;
pub mod cases;
pub mod cosim;
pub mod fuzzing;
pub mod nnps_bench;
pub mod record;
pub mod run;
pub mod scene;
pub mod sph;
pub mod stability;
pub mod sweep;
pub mod wire;
