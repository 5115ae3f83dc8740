//! `replay --drive`: a new simulation fed a recording's commands and control events, advanced to each recorded
//! output's time, and compared with the recorded outputs value by value: every probe of every `gauges` and
//! `wall/loads` message (whatever its kind), and the paddle's state.

use super::reader::{read, Recorded};
use super::scene::SCENE_METADATA;
use crate::cosim::{Component, Outputs, ProbeValue};
use crate::wire::{ControlEvent, GaugesMsg, PaddleCmdMsg, RejectedMsg, Topic, WallLoadsMsg};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// A recorded message decoded by its topic, as `replay --drive` reads it.
#[derive(Clone, Debug)]
pub enum Decoded {
    Command(PaddleCmdMsg),
    Rejected(RejectedMsg),
    Event(ControlEvent),
    Gauges(GaugesMsg),
    Loads(WallLoadsMsg),
    /// An output message of an older version of its schema (a recording of an earlier sphflume): replay advances
    /// to its time but cannot compare it.
    Outdated {
        topic: Topic,
        schema: String,
        t_s: f64,
    },
    /// A topic `replay --drive` does not read (status, particles, another program's).
    Other,
}

/// Decode one recorded message by its topic.
pub fn decode(m: &Recorded) -> Result<Decoded, serde_json::Error> {
    let d = &m.data;
    let topic = Topic::from_mcap_topic(&m.topic);
    let outputs = |r: Result<Decoded, serde_json::Error>, topic: Topic| {
        r.or_else(|e| outdated(d, topic).ok_or(e))
    };
    Ok(match topic {
        Some(Topic::PaddleCmd) => Decoded::Command(serde_json::from_slice(d)?),
        Some(Topic::Rejected) => Decoded::Rejected(serde_json::from_slice(d)?),
        Some(Topic::ControlEvents) => Decoded::Event(serde_json::from_slice(d)?),
        Some(t @ Topic::Gauges) => outputs(serde_json::from_slice(d).map(Decoded::Gauges), t)?,
        Some(t @ Topic::WallLoads) => outputs(serde_json::from_slice(d).map(Decoded::Loads), t)?,
        _ => Decoded::Other,
    })
}

/// `data` as an output message of another version of `topic`'s schema (same name up to the version), if it is.
fn outdated(data: &[u8], topic: Topic) -> Option<Decoded> {
    #[derive(Deserialize)]
    struct Tagged {
        schema: String,
        t_s: f64,
    }
    let m: Tagged = serde_json::from_slice(data).ok()?;
    let stem = |s: &str| s.rsplit_once('.').map(|(a, _)| a.to_string());
    (m.schema != topic.schema_name() && stem(&m.schema) == stem(topic.schema_name())).then_some(
        Decoded::Outdated {
            topic,
            schema: m.schema,
            t_s: m.t_s,
        },
    )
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
    /// Recorded output messages of an older schema version, advanced to but not compared (each makes the
    /// replay not bit-identical: nothing says it is).
    pub outputs_outdated: u64,
    pub values_compared: u64,
    /// Largest |recorded − replayed| over every compared value (paddle state, every probe).
    pub max_abs_difference: f64,
    /// Where it was: topic, probe name, time.
    pub max_difference_at: Option<String>,
    /// Whether every compared value was bit-identical.
    pub bit_identical: bool,
    /// Compared messages whose step or probes (names, kinds, units, in order) differed from the replay's.
    pub mismatched_messages: u64,
    pub truncated: Option<String>,
    /// The replay's own failure, if it blew up.
    pub failure: Option<String>,
}

impl DriveReport {
    fn note(&mut self, what: String, a: f64, b: f64) {
        self.values_compared += 1;
        if a.to_bits() != b.to_bits() {
            self.bit_identical = false;
            let d = (a - b).abs();
            let d = if d.is_nan() { f64::INFINITY } else { d };
            if d >= self.max_abs_difference {
                self.max_abs_difference = d;
                self.max_difference_at = Some(what);
            }
        }
    }

    /// Compare one recorded message's probes with the replay's message of the same topic.
    fn compare(
        &mut self,
        topic: Topic,
        t_s: f64,
        (step, recorded): (u64, &[ProbeValue]),
        (my_step, mine): (u64, &[ProbeValue]),
    ) {
        self.outputs_compared += 1;
        let same = |a: &ProbeValue, b: &ProbeValue| {
            (&a.name, &a.kind, &a.unit) == (&b.name, &b.kind, &b.unit)
        };
        if step != my_step
            || recorded.len() != mine.len()
            || !recorded.iter().zip(mine).all(|(a, b)| same(a, b))
        {
            self.mismatched_messages += 1;
        }
        for (a, b) in recorded.iter().zip(mine) {
            let at = format!("{} {} at t = {t_s} s", topic.name(), a.name);
            self.note(at, a.value, b.value);
        }
    }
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
    let scene = rs.scene_from(&rec.attachments)?;
    let mut c = Component::new(scene);
    let mut report = DriveReport {
        recording: path.to_path_buf(),
        recorded_version: rs.version.clone(),
        commands: 0,
        rejected_before_component: 0,
        resets: 0,
        outputs_compared: 0,
        outputs_outdated: 0,
        values_compared: 0,
        max_abs_difference: 0.0,
        max_difference_at: None,
        bit_identical: true,
        mismatched_messages: 0,
        truncated: rec.truncated.clone(),
        failure: None,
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
                let mine = GaugesMsg::from_outputs(&g.id, &c.scene().probes, &o);
                let at = |what: &str| format!("gauges {what} at t = {} s", g.t_s);
                report.note(at("paddle_x_m"), g.paddle_x_m, mine.paddle_x_m);
                report.note(at("paddle_u_m_s"), g.paddle_u_m_s, mine.paddle_u_m_s);
                report.compare(
                    Topic::Gauges,
                    g.t_s,
                    (g.step, &g.gauges),
                    (mine.step, &mine.gauges),
                );
            }
            Decoded::Loads(w) => {
                let o = advance(&mut c, w.t_s, &mut report);
                let mine = WallLoadsMsg::from_outputs(&w.id, &c.scene().probes, &o);
                report.compare(
                    Topic::WallLoads,
                    w.t_s,
                    (w.step, &w.loads),
                    (mine.step, &mine.loads),
                );
            }
            Decoded::Outdated { t_s, .. } => {
                advance(&mut c, t_s, &mut report);
                report.outputs_outdated += 1;
                report.bit_identical = false;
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
