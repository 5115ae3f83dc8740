//! sphflume as an FMI 2.0 and FMI 3.0 Co-Simulation FMU, over the [`sphflume::cosim::Component`] facade.
//!
//! - [`vars`]: the one table of variables (value references, names, types, units, starts);
//! - [`description`]: both `modelDescription.xml` files, generated from that table;
//! - [`model`]: parameters, inputs and outputs over one component; how inputs become paddle commands;
//! - [`layer`]: the FMI layer, one state machine checking the call order of every function;
//! - [`c_api`]: the C exports, [`c_api::fmi2`] and [`c_api::fmi3`] (arguments in, statuses out, every panic
//!   caught);
//! - [`package`]: zips the FMUs (`cargo run -p sphflume-fmu --bin package-fmu`).
//!
//! `unsafe` is denied but in [`c_api`] and [`fuzzing`] (and the tests of the C exports).
//!
//! The crate depends on `sphflume` without default features, so the FMU never links zenoh or tokio.

#![deny(unsafe_code)]

#[allow(unsafe_code)]
pub mod c_api;
pub mod description;
#[allow(unsafe_code)]
pub mod fuzzing;
pub mod layer;
pub mod model;
pub mod package;
pub mod vars;

#[cfg(test)]
mod tests;
