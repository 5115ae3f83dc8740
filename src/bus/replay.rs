//! `sphflume replay FILE.mcap`: republish a recording onto zenoh, under the recorded node id (or another), at
//! the recorded pace scaled by `speed` (0: as fast as possible). Messages go out in file order; the pause before
//! each is its log-time advance over the one before (none where log time went back, in a recording made before
//! log time went on across resets).

use super::config::{zenoh_config, NetOptions};
use super::keys::Keys;
use crate::wire::Topic;
use serde::Serialize;
use std::path::Path;
use std::time::{Duration, Instant};
use zenoh::Wait;

/// What a republication did.
#[derive(Clone, Debug, Serialize)]
pub struct ReplaySummary {
    pub id: String,
    pub published: u64,
    pub skipped: u64,
    /// Whether a subscriber of `gauges` was found before publishing started.
    pub subscriber_found: bool,
    pub wall_s: f64,
    pub truncated: Option<String>,
}

pub fn republish(
    path: &Path,
    id: Option<&str>,
    speed: f64,
    net: &NetOptions,
    wait_for_subscriber: Duration,
) -> Result<ReplaySummary, String> {
    if !(speed.is_finite() && speed >= 0.0) {
        return Err(format!("--speed {speed}: not a finite speed ≥ 0"));
    }
    let rec = crate::record::read(path)?;
    let recorded_id = rec.scene.as_ref().map(|s| s.id.clone()).unwrap_or_default();
    let id = id.map(str::to_string).unwrap_or(if recorded_id.is_empty() {
        "replay".into()
    } else {
        recorded_id
    });
    let keys = Keys::new(&id)?;
    let session = zenoh::open(zenoh_config(net)?)
        .wait()
        .map_err(|e| format!("zenoh: open: {e}"))?;
    let mut publishers = std::collections::BTreeMap::new();
    for t in Topic::ALL {
        let p = session
            .declare_publisher(keys.topic(t))
            .encoding(zenoh::bytes::Encoding::APPLICATION_JSON)
            .congestion_control(zenoh::qos::CongestionControl::Block)
            .wait()
            .map_err(|e| format!("zenoh: declare a publisher: {e}"))?;
        publishers.insert(t, p);
    }
    let deadline = Instant::now() + wait_for_subscriber;
    let subscriber_found = loop {
        let m = publishers[&Topic::Gauges]
            .matching_status()
            .wait()
            .map(|m| m.matching())
            .unwrap_or(false);
        if m || Instant::now() >= deadline {
            break m;
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let t0 = Instant::now();
    let (mut published, mut skipped) = (0u64, 0u64);
    let mut prev: Option<u64> = None;
    let mut pace_wall = Duration::ZERO;
    for m in &rec.messages {
        let Some(p) = Topic::from_mcap_topic(&m.topic).and_then(|t| publishers.get(&t)) else {
            skipped += 1;
            continue;
        };
        if speed > 0.0 {
            if let Some(prev) = prev {
                let dt_ns = m.log_time_ns.saturating_sub(prev);
                pace_wall += Duration::from_secs_f64(dt_ns as f64 * 1e-9 / speed);
                let due = t0 + pace_wall;
                let now = Instant::now();
                if due > now {
                    std::thread::sleep(due - now);
                }
            }
        }
        prev = Some(m.log_time_ns);
        p.put(m.data.clone())
            .wait()
            .map_err(|e| format!("zenoh: publish {}: {e}", m.topic))?;
        published += 1;
    }
    // Let the last samples leave before the session closes.
    std::thread::sleep(Duration::from_millis(200));
    let _ = session.close().wait();
    Ok(ReplaySummary {
        id,
        published,
        skipped,
        subscriber_found,
        wall_s: t0.elapsed().as_secs_f64(),
        truncated: rec.truncated,
    })
}
