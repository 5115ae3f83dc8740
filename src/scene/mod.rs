//! Scene files: what to simulate. The file's types are in `schema`; the rest is being split by section and for
//! now lives in `validate`.

mod schema;
mod validate;

pub use schema::*;
pub use validate::*;

#[cfg(test)]
mod tests;
