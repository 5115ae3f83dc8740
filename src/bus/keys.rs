//! Every zenoh key expression of the node, declared once: `sphflume/@v1/<id>/<topic>` for the topics of
//! [`Topic`], `sphflume/@v1/<id>/ctl/<action>` for the control queryables, and the liveliness token
//! `sphflume/@v1/<id>`. Workers (`sphflume worker`) live under [`WORKERS`]: the liveliness token
//! `sphflume/@v1/worker/<id>` and the queryable `sphflume/@v1/worker/<id>/run` (see [`WorkerKeys`]).

use crate::wire::Topic;

/// The versioned prefix of every key.
pub const PREFIX: &str = "sphflume/@v1";

/// The control queryables under `ctl/`.
pub const CONTROL_ACTIONS: [&str; 5] = ["step", "pause", "resume", "reset", "state"];

/// The keys of one node.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Keys {
    id: String,
}

impl Keys {
    /// `id` must be 1–64 characters of `A–Z a–z 0–9 _ -` (no key-expression syntax).
    pub fn new(id: &str) -> Result<Keys, String> {
        let ok = !id.is_empty()
            && id.len() <= 64
            && id
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
        if !ok {
            return Err(format!(
                "--id {id:?}: a node id is 1 to 64 characters of letters, digits, '_' and '-'"
            ));
        }
        Ok(Keys { id: id.to_string() })
    }
    pub fn id(&self) -> &str {
        &self.id
    }
    /// The liveliness token (and the root of every other key).
    pub fn node(&self) -> String {
        format!("{PREFIX}/{}", self.id)
    }
    pub fn topic(&self, t: Topic) -> String {
        format!("{PREFIX}/{}/{}", self.id, t.name())
    }
    pub fn control(&self, action: &str) -> String {
        format!("{PREFIX}/{}/ctl/{action}", self.id)
    }
    /// What the node's one queryable is declared on.
    pub fn control_all(&self) -> String {
        format!("{PREFIX}/{}/ctl/*", self.id)
    }
    /// The action of a control key, if it is one of this node's.
    pub fn action_of<'a>(&self, key: &'a str) -> Option<&'a str> {
        let rest = key.strip_prefix(PREFIX)?.strip_prefix('/')?;
        let rest = rest.strip_prefix(self.id.as_str())?.strip_prefix("/ctl/")?;
        CONTROL_ACTIONS.contains(&rest).then_some(rest)
    }
}

/// Where workers live: `sphflume/@v1/worker/<id>`.
pub const WORKERS: &str = "sphflume/@v1/worker";

/// The keys of one worker.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct WorkerKeys {
    id: String,
}

impl WorkerKeys {
    /// The same rule as a node id.
    pub fn new(id: &str) -> Result<WorkerKeys, String> {
        Keys::new(id).map(|k| WorkerKeys { id: k.id })
    }
    pub fn id(&self) -> &str {
        &self.id
    }
    /// The liveliness token sweeps discover the worker by.
    pub fn token(&self) -> String {
        format!("{WORKERS}/{}", self.id)
    }
    /// The queryable that takes a [`crate::wire::WorkRequest`].
    pub fn run(&self) -> String {
        format!("{WORKERS}/{}/run", self.id)
    }
    /// The liveliness key expression of `--workers PATTERN`: a full key expression (`sphflume/@v1/worker/*`)
    /// as is, otherwise an id pattern under [`WORKERS`] where `*` matches any part of an id (`*`, `gpu-*`,
    /// `w1`; zenoh spells `gpu-*` as `gpu-$*`).
    pub fn discovery(pattern: &str) -> String {
        if pattern.starts_with("sphflume/") {
            pattern.to_string()
        } else if pattern == "*" {
            format!("{WORKERS}/*")
        } else {
            format!(
                "{WORKERS}/{}",
                pattern.replace("$*", "*").replace('*', "$*")
            )
        }
    }
    /// The worker id of a liveliness token key, if it is one.
    pub fn id_of(token: &str) -> Option<&str> {
        let id = token.strip_prefix(WORKERS)?.strip_prefix('/')?;
        Keys::new(id).is_ok().then_some(id)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_are_versioned_and_ids_checked() {
        let k = Keys::new("flume-1").unwrap();
        assert_eq!(k.topic(Topic::PaddleCmd), "sphflume/@v1/flume-1/paddle/cmd");
        assert_eq!(k.topic(Topic::WallLoads), "sphflume/@v1/flume-1/wall/loads");
        assert_eq!(k.control("step"), "sphflume/@v1/flume-1/ctl/step");
        assert_eq!(k.action_of("sphflume/@v1/flume-1/ctl/reset"), Some("reset"));
        assert_eq!(k.action_of("sphflume/@v1/flume-1/ctl/explode"), None);
        assert_eq!(k.action_of("sphflume/@v1/other/ctl/step"), None);
        for bad in ["", "a/b", "a*", "$x", &"x".repeat(65)] {
            assert!(Keys::new(bad).is_err(), "{bad}");
        }
        let w = WorkerKeys::new("w1").unwrap();
        assert_eq!(w.token(), "sphflume/@v1/worker/w1");
        assert_eq!(w.run(), "sphflume/@v1/worker/w1/run");
        assert_eq!(WorkerKeys::discovery("*"), "sphflume/@v1/worker/*");
        assert_eq!(WorkerKeys::discovery("gpu-*"), "sphflume/@v1/worker/gpu-$*");
        assert_eq!(
            WorkerKeys::discovery("sphflume/@v1/worker/**"),
            "sphflume/@v1/worker/**"
        );
        assert_eq!(WorkerKeys::id_of("sphflume/@v1/worker/w1"), Some("w1"));
        assert_eq!(WorkerKeys::id_of("sphflume/@v1/worker/w1/run"), None);
        assert!(WorkerKeys::new("a/b").is_err());
    }
}
