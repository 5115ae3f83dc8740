//! The sweep's side: find workers by their liveliness tokens and ask one of them, telling a refusal from a failure.

use super::session::open;
use crate::bus::config::NetOptions;
use crate::bus::keys::WorkerKeys;
use crate::wire::{WorkReply, WorkRequest};
use std::collections::BTreeSet;
use std::time::{Duration, Instant};
use zenoh::Wait;

/// Why a worker did not answer with a result.
#[derive(Debug)]
pub enum AskError {
    /// The worker refused the request (busy, malformed, invalid): its reply says why.
    Refused(WorkReply),
    /// No usable answer (timeout, transport, an answer that does not parse).
    Failed(String),
}

impl std::fmt::Display for AskError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            AskError::Refused(r) => write!(
                f,
                "worker {} refused: {}",
                r.worker,
                r.error.as_deref().unwrap_or("(no reason)")
            ),
            AskError::Failed(e) => write!(f, "{e}"),
        }
    }
}

/// A session that finds workers and asks them.
pub struct WorkerClient {
    session: zenoh::Session,
}

impl WorkerClient {
    pub fn connect(net: &NetOptions) -> Result<WorkerClient, String> {
        let session = open(net)?;
        Ok(WorkerClient { session })
    }

    /// The ids of the workers whose liveliness tokens match `pattern` (see [`WorkerKeys::discovery`]), sorted.
    /// Looks for up to `window`, and stops early once what it finds has not changed for half a second.
    pub fn discover(&self, pattern: &str, window: Duration) -> Result<Vec<String>, String> {
        let key = WorkerKeys::discovery(pattern);
        let deadline = Instant::now() + window;
        let mut ids = BTreeSet::new();
        let mut stable_since = Instant::now();
        loop {
            let replies = self
                .session
                .liveliness()
                .get(&key)
                .timeout(Duration::from_millis(300))
                .wait()
                .map_err(|e| format!("--workers {pattern}: {key}: {e}"))?;
            let before = ids.len();
            while let Ok(r) = replies.recv() {
                if let Ok(s) = r.into_result() {
                    if let Some(id) = WorkerKeys::id_of(s.key_expr().as_str()) {
                        ids.insert(id.to_string());
                    }
                }
            }
            if ids.len() != before {
                stable_since = Instant::now();
            }
            let now = Instant::now();
            if now >= deadline
                || (!ids.is_empty()
                    && now.duration_since(stable_since) >= Duration::from_millis(500))
            {
                return Ok(ids.into_iter().collect());
            }
            std::thread::sleep(Duration::from_millis(100));
        }
    }

    /// Send `payload` to worker `id` and wait up to `timeout` for its answer.
    pub fn ask_raw(
        &self,
        id: &str,
        payload: Vec<u8>,
        timeout: Duration,
    ) -> Result<WorkReply, AskError> {
        let key = WorkerKeys::new(id).map_err(AskError::Failed)?.run();
        let replies = self
            .session
            .get(&key)
            .payload(payload)
            .timeout(timeout)
            .wait()
            .map_err(|e| AskError::Failed(format!("{key}: {e}")))?;
        let reply = replies
            .recv_timeout(timeout)
            .map_err(|e| {
                AskError::Failed(format!("{key}: no answer ({e}): the worker went away?"))
            })?
            .ok_or_else(|| AskError::Failed(format!("{key}: no answer within {timeout:?}")))?;
        let parse = |b: &[u8]| serde_json::from_slice::<WorkReply>(b);
        match reply.into_result() {
            Ok(s) => parse(&s.payload().to_bytes())
                .map_err(|e| AskError::Failed(format!("{key}: the answer does not parse: {e}"))),
            Err(e) => {
                let b = e.payload().to_bytes();
                Err(match parse(&b) {
                    Ok(r) => AskError::Refused(r),
                    Err(_) => AskError::Failed(format!("{key}: {}", String::from_utf8_lossy(&b))),
                })
            }
        }
    }

    pub fn ask(
        &self,
        id: &str,
        req: &WorkRequest,
        timeout: Duration,
    ) -> Result<WorkReply, AskError> {
        self.ask_raw(
            id,
            serde_json::to_vec(req).expect("a request serialises"),
            timeout,
        )
    }
}
