//! `replay --drive`: a new simulation fed a recording's commands and control events, advanced to each recorded
//! output's time, and compared with the recorded outputs value by value.

use super::reader::{read, Recorded};
use super::scene::SCENE_METADATA;
use crate::cosim::{Component, Outputs};
use crate::wire::{ControlEvent, GaugesMsg, PaddleCmdMsg, RejectedMsg, Topic, WallLoadsMsg};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// A recorded message decoded by its topic, as `replay --drive` reads it.
#[derive(Clone, Debug)]
pub enum Decoded {
    Command(PaddleCmdMsg),
    Rejected(RejectedMsg),
    Event(ControlEvent),
    Gauges(GaugesMsg),
    Loads(WallLoadsMsg),
    /// A topic `replay --drive` does not read (status, particles, another program's).
    Other,
}

/// Decode one recorded message by its topic.
pub fn decode(m: &Recorded) -> Result<Decoded, serde_json::Error> {
    let d = &m.data;
    Ok(match Topic::from_name(&m.topic) {
        Some(Topic::PaddleCmd) => Decoded::Command(serde_json::from_slice(d)?),
        Some(Topic::Rejected) => Decoded::Rejected(serde_json::from_slice(d)?),
        Some(Topic::ControlEvents) => Decoded::Event(serde_json::from_slice(d)?),
        Some(Topic::Gauges) => Decoded::Gauges(serde_json::from_slice(d)?),
        Some(Topic::WallLoads) => Decoded::Loads(serde_json::from_slice(d)?),
        _ => Decoded::Other,
    })
}

/// What `replay --drive` found.
#[derive(Clone, Debug, Serialize)]
pub struct DriveReport {
    pub recording: PathBuf,
    pub recorded_version: String,
    pub commands: u64,
    pub rejected_before_component: u64,
    pub resets: u64,
    /// Recorded output messages compared (`gauges` and `wall/loads`).
    pub outputs_compared: u64,
    pub values_compared: u64,
    /// Largest |recorded − replayed| over every compared value (paddle state, gauges, loads).
    pub max_abs_difference: f64,
    /// Where it was: topic, probe name, time.
    pub max_difference_at: Option<String>,
    /// Whether every compared value was bit-identical.
    pub bit_identical: bool,
    /// Compared messages whose step or probe list differed from the replay's.
    pub mismatched_messages: u64,
    pub truncated: Option<String>,
    /// The replay's own failure, if it blew up.
    pub failure: Option<String>,
}

/// Run a new simulation from a recording's scene, commands and control events, and compare its outputs with
/// the recorded ones.
pub fn drive(path: &Path) -> Result<DriveReport, String> {
    let rec = read(path)?;
    let Some(rs) = rec.scene.clone() else {
        return Err(format!(
            "{}: no `{SCENE_METADATA}` metadata: not a sphflume recording",
            path.display()
        ));
    };
    let scene = rs.scene()?;
    let mut c = Component::new(scene);
    let mut report = DriveReport {
        recording: path.to_path_buf(),
        recorded_version: rs.version.clone(),
        commands: 0,
        rejected_before_component: 0,
        resets: 0,
        outputs_compared: 0,
        values_compared: 0,
        max_abs_difference: 0.0,
        max_difference_at: None,
        bit_identical: true,
        mismatched_messages: 0,
        truncated: rec.truncated.clone(),
        failure: None,
    };
    let note = |report: &mut DriveReport, what: String, a: f64, b: f64| {
        report.values_compared += 1;
        if a.to_bits() != b.to_bits() {
            report.bit_identical = false;
            let d = (a - b).abs();
            let d = if d.is_nan() { f64::INFINITY } else { d };
            if d >= report.max_abs_difference {
                report.max_abs_difference = d;
                report.max_difference_at = Some(what);
            }
        }
    };
    let bad = |m: &Recorded, e: serde_json::Error| {
        format!(
            "{}: a `{}` message at log time {} ns does not parse: {e}",
            path.display(),
            m.topic,
            m.log_time_ns
        )
    };
    for m in &rec.messages {
        match decode(m).map_err(|e| bad(m, e))? {
            Decoded::Command(cmd) => {
                report.commands += 1;
                let _ = c.command(cmd.command());
            }
            Decoded::Rejected(r) => {
                report.rejected_before_component += 1;
                c.count_rejection(&r.code, r.message);
            }
            Decoded::Event(e) => {
                if e.action == "reset" {
                    report.resets += 1;
                    c.reset();
                }
            }
            Decoded::Gauges(g) => {
                let o = advance(&mut c, g.t_s, &mut report);
                report.outputs_compared += 1;
                let mine = GaugesMsg::from_outputs(&g.id, &o);
                if mine.step != g.step || mine.gauges.len() != g.gauges.len() {
                    report.mismatched_messages += 1;
                }
                let at = |what: &str| format!("gauges {what} at t = {} s", g.t_s);
                note(&mut report, at("paddle_x_m"), g.paddle_x_m, mine.paddle_x_m);
                note(
                    &mut report,
                    at("paddle_u_m_s"),
                    g.paddle_u_m_s,
                    mine.paddle_u_m_s,
                );
                for (a, b) in g.gauges.iter().zip(&mine.gauges) {
                    note(&mut report, at(&a.name), a.value, b.value);
                }
            }
            Decoded::Loads(w) => {
                let o = advance(&mut c, w.t_s, &mut report);
                report.outputs_compared += 1;
                let mine = WallLoadsMsg::from_outputs(&w.id, &o);
                if mine.step != w.step || mine.loads.len() != w.loads.len() {
                    report.mismatched_messages += 1;
                }
                for (a, b) in w.loads.iter().zip(&mine.loads) {
                    note(
                        &mut report,
                        format!("wall/loads {} at t = {} s", a.name, w.t_s),
                        a.value,
                        b.value,
                    );
                }
            }
            Decoded::Other => {}
        }
    }
    if report.mismatched_messages > 0 {
        report.bit_identical = false;
    }
    Ok(report)
}

fn advance(c: &mut Component, t_s: f64, report: &mut DriveReport) -> Outputs {
    match c.advance_to(t_s) {
        Ok(o) => o,
        Err(e) => {
            report.failure.get_or_insert_with(|| e.to_string());
            c.outputs().clone()
        }
    }
}
