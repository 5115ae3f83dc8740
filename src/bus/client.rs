//! A controller's side of the node, kept behind a few plain functions so that a controller (the Rust example,
//! the bus tests) does not instantiate zenoh's generics itself.

use super::config::{zenoh_config, NetOptions};
use super::keys::Keys;
use crate::wire::{ControlReply, PaddleCmdMsg, StepRequest, Topic};
use std::sync::mpsc;
use std::time::{Duration, Instant};
use zenoh::Wait;

fn zerr(what: &str) -> impl Fn(zenoh::Error) -> String + '_ {
    move |e| format!("zenoh: {what}: {e}")
}

/// A session talking to node `id`.
pub struct Client {
    keys: Keys,
    session: zenoh::Session,
    cmd: zenoh::pubsub::Publisher<'static>,
}

/// Messages of one topic, as bytes, through a bounded queue (what does not fit is dropped).
pub struct Subscription {
    _sub: zenoh::pubsub::Subscriber<()>,
    pub rx: mpsc::Receiver<Vec<u8>>,
}

impl Client {
    pub fn connect(id: &str, net: &NetOptions) -> Result<Client, String> {
        let keys = Keys::new(id)?;
        let session = zenoh::open(zenoh_config(net)?)
            .wait()
            .map_err(zerr("open"))?;
        let cmd = session
            .declare_publisher(keys.topic(Topic::PaddleCmd))
            .encoding(zenoh::bytes::Encoding::APPLICATION_JSON)
            .congestion_control(zenoh::qos::CongestionControl::Block)
            .wait()
            .map_err(zerr("declare the paddle/cmd publisher"))?;
        Ok(Client { keys, session, cmd })
    }

    pub fn keys(&self) -> &Keys {
        &self.keys
    }

    /// Wait until the node's liveliness token is seen and its `paddle/cmd` subscriber matches ours.
    pub fn wait_for_node(&self, timeout: Duration) -> Result<(), String> {
        let deadline = Instant::now() + timeout;
        loop {
            let alive = self
                .session
                .liveliness()
                .get(self.keys.node())
                .timeout(Duration::from_millis(500))
                .wait()
                .map_err(zerr("liveliness get"))?
                .recv()
                .is_ok();
            let matching = self
                .cmd
                .matching_status()
                .wait()
                .map(|m| m.matching())
                .unwrap_or(false);
            if alive && matching {
                return Ok(());
            }
            if Instant::now() >= deadline {
                return Err(format!(
                    "node {} not found within {timeout:?} (alive: {alive}, subscriber: {matching})",
                    self.keys.id()
                ));
            }
            std::thread::sleep(Duration::from_millis(50));
        }
    }

    pub fn command(&self, cmd: &PaddleCmdMsg) -> Result<(), String> {
        self.put_raw(&serde_json::to_vec(cmd).expect("a command serialises"))
    }

    /// Put any bytes on `paddle/cmd` (for tests of malformed input).
    pub fn put_raw(&self, bytes: &[u8]) -> Result<(), String> {
        self.cmd
            .put(bytes.to_vec())
            .wait()
            .map_err(zerr("put paddle/cmd"))
    }

    /// Ask `ctl/<action>` and return the node's reply.
    pub fn control(
        &self,
        action: &str,
        payload: Option<Vec<u8>>,
        timeout: Duration,
    ) -> Result<ControlReply, String> {
        let key = self.keys.control(action);
        let mut get = self.session.get(&key).timeout(timeout);
        if let Some(p) = payload {
            get = get.payload(p);
        }
        let replies = get.wait().map_err(zerr("get"))?;
        let reply = replies
            .recv_timeout(timeout)
            .map_err(|e| format!("{key}: {e}"))?
            .ok_or_else(|| format!("{key}: no reply within {timeout:?}"))?;
        match reply.into_result() {
            Ok(sample) => serde_json::from_slice(&sample.payload().to_bytes())
                .map_err(|e| format!("{key}: reply does not parse: {e}")),
            Err(e) => Err(format!(
                "{key}: {}",
                String::from_utf8_lossy(&e.payload().to_bytes())
            )),
        }
    }

    /// `ctl/step` by `h_s` (the node's interval if `None`).
    pub fn step(&self, h_s: Option<f64>, timeout: Duration) -> Result<ControlReply, String> {
        let req = StepRequest {
            schema: Default::default(),
            h_s,
        };
        self.control(
            "step",
            Some(serde_json::to_vec(&req).expect("a request serialises")),
            timeout,
        )
    }

    /// Subscribe to one of the node's topics.
    pub fn subscribe(&self, topic: Topic, capacity: usize) -> Result<Subscription, String> {
        let (tx, rx) = mpsc::sync_channel(capacity);
        let sub = self
            .session
            .declare_subscriber(self.keys.topic(topic))
            .callback(move |s| {
                let _ = tx.try_send(s.payload().to_bytes().into_owned());
            })
            .wait()
            .map_err(zerr("declare a subscriber"))?;
        Ok(Subscription { _sub: sub, rx })
    }
}
