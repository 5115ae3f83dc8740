//! The physics core: pure, deterministic, no I/O, no clocks. The caller owns time.

pub mod eos;
pub mod error;
pub mod flume;
pub mod kernel;
pub mod methods;
pub mod nnps;
pub mod paddle;
pub mod pair;
pub mod params;
pub mod particles;
pub mod probes;
pub mod rng;
pub mod runup;
pub mod sensors;
pub mod sponge;

pub use error::{FailureKind, Short, SimError, Stage};
pub use flume::{fnv1a, Flume, FlumeStats, StageObserver, StateError, DEFAULT_MAX_LOST_FRACTION};
pub use kernel::{Kernel, KernelKind};
pub use methods::*;
pub use paddle::{
    CommandError, CommandLimits, PaddleCommand, PaddleDrive, PaddleMotion, PaddleState,
};
pub use params::{FluidBlock, Geometry, PaddleGeom, Params, Tank, WallId};
pub use particles::{ParticleKind, Particles};
pub use probes::{Observation, PressureEstimator, Probe, ProbeGroup, ProbeKind, Sampling, Unit};
pub use runup::Shoreline;
