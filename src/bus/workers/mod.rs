//! Sweeps over more than one machine: `sphflume worker` serves runs over zenoh, and `sphflume sweep --workers`
//! spreads a sweep's points over every worker it finds ([`Spread`]), falling back to local runs.
//!
//! A worker declares the liveliness token `sphflume/@v1/worker/<id>` and the queryable
//! `sphflume/@v1/worker/<id>/run`, which takes a [`WorkRequest`](crate::wire::WorkRequest) (the scene as text,
//! with the files it names, so that a worker needs no shared filesystem; only the reference data of the
//! validation cases are the worker's own, `--reference`) and answers a [`WorkReply`](crate::wire::WorkReply). A
//! sweep point runs through [`crate::studies::sweep::point_from_text`], the code a local sweep runs, so its error,
//! particle count and status are bit-identical to a local run (the core is deterministic at any thread count);
//! only the wall time differs.
//!
//! A worker runs one request at a time, on its own thread: a request that arrives while it is running one is
//! refused as busy. Malformed or invalid requests are refused with the reason (a zenoh error reply carrying a
//! [`WorkReply`](crate::wire::WorkReply)), counted, and the worker keeps serving.
//!
//! The files: `worker` (the session, queryable and run thread of `sphflume worker`), `serving` (one request
//! carried out), `request` (a request made from a scene file), `client` (finding and asking workers), `spread`
//! (a sweep over them), `session` (the zenoh session both sides open).

mod client;
mod request;
mod serving;
mod session;
mod spread;
mod worker;

pub use client::{AskError, WorkerClient};
pub use request::{referenced_files, request, request_from_text};
pub use spread::Spread;
pub use worker::{Worker, WorkerOptions};
