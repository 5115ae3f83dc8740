//! The zenoh side of sphflume (cargo feature `bus`): the node (`sphflume serve`), republishing a recording
//! (`sphflume replay`), a small client for controllers, and sweep workers (`sphflume worker`,
//! `sweep --workers`, in [`workers`]). Keys are in [`keys`], the one zenoh configuration in [`config`], the
//! messages in [`crate::wire`].

pub mod client;
pub mod config;
pub mod keys;
pub mod node;
pub mod replay;
mod service;
pub mod workers;

pub use client::Client;
pub use config::{NetOptions, DEFAULT_LISTEN};
pub use keys::Keys;
pub use node::{Node, NodeOptions};
pub use workers::{Spread, Worker, WorkerClient, WorkerOptions};

/// Block until SIGINT or SIGTERM.
pub fn wait_for_signal() -> Result<(), String> {
    let rt = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .map_err(|e| format!("cannot start the signal runtime: {e}"))?;
    rt.block_on(async {
        let mut term = tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate())
            .map_err(|e| format!("cannot watch SIGTERM: {e}"))?;
        tokio::select! {
            r = tokio::signal::ctrl_c() => r.map_err(|e| format!("cannot watch SIGINT: {e}")),
            _ = term.recv() => Ok(()),
        }
    })
}
