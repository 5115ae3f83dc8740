//! Scene files: what to simulate. The code is being split by section; for now it all lives in `validate`.

mod validate;

pub use validate::*;

#[cfg(test)]
mod tests;
