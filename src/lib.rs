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
//! - [`vtk`]: particle snapshots for ParaView (`.vtu` files and their `.pvd` time series), outside the core;
//! - [`studies`]: speed against accuracy over resolutions and methods (`sweep`), a target error instead of a
//!   spacing (`accuracy`), where methods fail (`stability`), throughput (`bench`, `nnps_bench`), with their charts.

// Unsafe code only where a module allows it and says why (the pair loop's AVX2 gather).
#![deny(unsafe_code)]

#[cfg(feature = "bus")]
pub mod bus;
pub mod cases;
pub mod cosim;
pub mod fuzzing;
pub mod plot;
pub mod record;
pub mod run;
pub mod scene;
pub mod sph;
pub mod studies;
pub mod vtk;
pub mod wire;
