//! `sphflume worker`: serve sweep points and runs to other machines over zenoh (`sphflume::bus::Worker`) until
//! SIGINT or SIGTERM. Only with the `bus` feature; without it the subcommand is refused.

use super::args::WorkerArgs;
use super::error::fail;
use std::process::ExitCode;

/// The default endpoint of `sphflume worker`.
#[cfg(feature = "bus")]
const WORKER_LISTEN: &str = "tcp/127.0.0.1:7460";

#[cfg(feature = "bus")]
pub fn worker(a: WorkerArgs) -> ExitCode {
    use sphflume::bus::{Worker, WorkerOptions};
    let net = a.net.options(Some(WORKER_LISTEN));
    let listen = net.listen.clone();
    let (id, id_log) = (a.id.clone(), a.id.clone());
    let w = Worker::start(
        WorkerOptions {
            id: a.id,
            net,
            reference_dir: a.reference,
            threads: a.threads,
        },
        move |line| outln!("worker {id_log}: {line}"),
    );
    let w = match w {
        Ok(w) => w,
        Err(e) => return fail(e, 2),
    };
    outln!(
        "sphflume worker: ready on {}, keys sphflume/@v1/worker/{}/run",
        listen.join(", "),
        id
    );
    super::until_signal(|| w.stop())
}

#[cfg(not(feature = "bus"))]
pub fn worker(_: WorkerArgs) -> ExitCode {
    fail(
        "worker: this sphflume was built without the `bus` feature (zenoh)",
        2,
    )
}
