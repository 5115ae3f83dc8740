//! `sphflume replay`: with `--drive`, a new run driven by a recording's paddle commands and compared with its
//! outputs (no zenoh needed); without, the recording republished onto zenoh (the `bus` feature).

use super::args::ReplayArgs;
use super::error::fail;
use std::process::ExitCode;

pub fn replay(a: ReplayArgs) -> ExitCode {
    if a.drive {
        drive(a)
    } else {
        republish(a)
    }
}

/// `--drive`: exit code 4 when the outputs are not bit-identical to the recorded ones.
fn drive(a: ReplayArgs) -> ExitCode {
    let pool = match super::pool(a.threads) {
        Ok(p) => p,
        Err(code) => return code,
    };
    match pool.install(|| sphflume::record::drive(&a.file)) {
        Ok(r) => {
            outln!(
                "{}",
                serde_json::to_string_pretty(&r).expect("a report serialises")
            );
            if r.bit_identical {
                ExitCode::SUCCESS
            } else {
                ExitCode::from(4)
            }
        }
        Err(e) => fail(e, 2),
    }
}

#[cfg(feature = "bus")]
fn republish(a: ReplayArgs) -> ExitCode {
    let net = a.net.options(None);
    let wait = std::time::Duration::from_secs_f64(if a.wait.is_finite() {
        a.wait.clamp(0.0, 3600.0)
    } else {
        0.0
    });
    match sphflume::bus::replay::republish(&a.file, a.id.as_deref(), a.speed, &net, wait) {
        Ok(s) => {
            outln!(
                "{}",
                serde_json::to_string_pretty(&s).expect("a summary serialises")
            );
            ExitCode::SUCCESS
        }
        Err(e) => fail(e, 2),
    }
}

#[cfg(not(feature = "bus"))]
fn republish(_: ReplayArgs) -> ExitCode {
    fail("replay onto the bus: this sphflume was built without the `bus` feature (zenoh); --drive works without it", 2)
}
