//! sphflume as an FMI 2.0 and FMI 3.0 Co-Simulation FMU, over the [`sphflume::cosim::Component`] facade.
//!
//! - [`vars`]: the one table of variables (value references, names, types, units, starts);
//! - [`description`]: both `modelDescription.xml` files, generated from that table;
//! - [`model`]: parameters, inputs and outputs over one component; how inputs become paddle commands;
//! - [`layer`]: the FMI layer, one state machine checking the call order of every function;
//! - [`fmi2`], [`fmi3`]: the C exports (arguments in, statuses out, every panic caught);
//! - [`package`]: zips the FMUs (`cargo run -p sphflume-fmu --bin package-fmu`).
//!
//! The crate depends on `sphflume` without default features, so the FMU never links zenoh or tokio.

pub mod description;
pub mod ffi;
pub mod fmi2;
pub mod fmi3;
pub mod fuzzing;
pub mod layer;
pub mod model;
pub mod package;
pub mod vars;

#[cfg(test)]
mod tests;
