//! `sphflume serve`: a scene as a zenoh co-simulation node (`sphflume::bus::Node`) until SIGINT or SIGTERM.
//! Only with the `bus` feature; without it the subcommand is refused.

use super::args::ServeArgs;
use super::error::fail;
use std::process::ExitCode;

#[cfg(feature = "bus")]
pub fn serve(a: ServeArgs) -> ExitCode {
    use sphflume::bus::{Node, NodeOptions, DEFAULT_LISTEN};
    use sphflume::wire::Mode;
    let (scene, info) = match sphflume::record::load_scene(&a.scene, &a.set, a.interval) {
        Ok(s) => s,
        Err(e) => return fail(e, 2),
    };
    // The node steps on a thread of its own, whose rayon work runs in the global pool: size that one.
    if let Err(e) = sphflume::run::thread_pool_builder(a.threads)
        .and_then(|b| b.build_global().map_err(|e| e.to_string()))
    {
        return fail(e, 2);
    }
    let mode = match a.mode.as_str() {
        "realtime" => Mode::Realtime,
        "free" => Mode::Free,
        _ => Mode::Lockstep,
    };
    let net = a.net.options(Some(DEFAULT_LISTEN));
    let listen = net.listen.clone();
    let opts = NodeOptions {
        id: a.id.clone(),
        mode,
        net,
        record: a.record.clone(),
        record_particles_s: a.record_particles,
        snapshots: a.snapshots.map(|s| (a.out.clone(), s)),
        start_paused: a.start_paused,
        status_every: std::time::Duration::from_secs(1),
    };
    let node = match Node::start(scene, info, opts) {
        Ok(n) => n,
        Err(e) => return fail(e, 2),
    };
    outln!(
        "sphflume serve: node {} ({}) on {}, keys sphflume/@v1/{}/...{}",
        a.id,
        mode.name(),
        match (listen.is_empty(), &a.net.zenoh_config) {
            (true, Some(f)) => format!("the endpoints of {}", f.display()),
            _ => listen.join(", "),
        },
        a.id,
        a.record
            .as_ref()
            .map(|p| format!(", recording {}", p.display()))
            .unwrap_or_default()
    );
    super::until_signal(|| node.stop())
}

#[cfg(not(feature = "bus"))]
pub fn serve(_: ServeArgs) -> ExitCode {
    fail(
        "serve: this sphflume was built without the `bus` feature (zenoh)",
        2,
    )
}
