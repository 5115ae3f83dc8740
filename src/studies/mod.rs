//! The studies: measurements made by driving the core many times, each with its own clock
//! (`std::time::Instant`, the caller's, not the core's) and its outputs and charts, for the CLI:
//! - [`sweep`]: speed against accuracy over resolutions and methods, with its chart;
//! - [`accuracy`]: a target error instead of a spacing, chosen from a sweep;
//! - [`stability`]: where methods fail, mapped;
//! - [`bench`]: the solver's throughput;
//! - [`nnps_bench`]: the neighbour searches' time against N, with its chart (after the seed's Figure 2);
//! - [`chart`]: the one log–log chart frame of `sweep` and `nnps_bench`.

pub mod accuracy;
pub mod bench;
pub mod chart;
pub mod nnps_bench;
pub mod stability;
pub mod sweep;
