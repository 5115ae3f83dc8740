//! The seed's validation cases as functions of a scene: each runs the flume and measures what its validation
//! test asserts, against the reference data (`data/reference/`, built in). The tests in `tests/validation.rs` and the speed–accuracy sweeps
//! call the same functions, so a sweep's error is the test's metric.
//!
//! One file per case (`dam_break`, `wall_pressure`, `solitary`, `regular`, `irregular`, `sloshing`, `runup`, `beach`), over `measure` (the
//! reference data, [`CaseError`], the probes sampled) and [`analysis`] (the signal processing and fits).

pub mod analysis;
mod beach;
mod curves;
mod dam_break;
mod irregular;
mod measure;
mod regular;
mod runup;
mod sloshing;
mod solitary;
mod wall_pressure;

pub use beach::{beach, Beach};
pub use curves::{reference_curves, ScaledCurve};
pub use dam_break::{
    dam_break, dam_break_sampled, martin_moyce, DamBreak, GATE_DELAY_RANGE_S, MARTIN_MOYCE_A_M,
    MARTIN_MOYCE_GATE_DELAY_S,
};
pub use irregular::{
    irregular, Irregular, IrregularBand, IrregularGauge, LinearWavemaker, BAND_EDGES,
};
pub use measure::{reference, sample, sample_with, CaseError, EMBEDDED};
pub use regular::{regular, Regular};
pub use runup::{max_runup, su_mirie};
pub use sloshing::{sloshing, Sloshing};
pub use solitary::{solitary, Solitary};
pub use wall_pressure::{
    digitised_curve, wall_pressure, ImpactFigures, SensorImpact, WallPressure,
};
