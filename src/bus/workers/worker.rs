//! `sphflume worker`: the session, the queryable and liveliness token, and the one run thread; a request that
//! arrives while another runs is refused as busy, from zenoh's thread.

use super::serving::{Counters, Serving};
use super::session::{open, zerr};
use crate::bus::config::NetOptions;
use crate::bus::keys::WorkerKeys;
use crate::bus::service::ServiceThread;
use crate::wire::WorkReply;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc;
use std::sync::Arc;
use std::time::Instant;
use zenoh::Wait;

/// How to run a worker.
#[derive(Clone, Debug)]
pub struct WorkerOptions {
    pub id: String,
    pub net: NetOptions,
    /// Where the validation cases' reference data are (a sweep point's error is measured against them); `None`:
    /// the copy built into sphflume.
    pub reference_dir: Option<PathBuf>,
    /// Threads per run (all cores when `None`).
    pub threads: Option<usize>,
}

enum Inbound {
    Query(zenoh::query::Query),
    Shutdown,
}

/// A running worker; [`Worker::stop`] ends it.
pub struct Worker {
    service: ServiceThread<Inbound>,
}

impl Worker {
    /// Open the session, declare the queryable and the liveliness token, and start the run thread.
    /// `log` gets a line per request answered.
    pub fn start(
        o: WorkerOptions,
        log: impl Fn(&str) + Send + Sync + 'static,
    ) -> Result<Worker, String> {
        let keys = WorkerKeys::new(&o.id)?;
        let pool = crate::run::thread_pool(o.threads)?;
        let session = open(&o.net)?;
        let (tx, rx) = mpsc::sync_channel::<Inbound>(1);
        let busy = Arc::new(AtomicBool::new(false));
        let counters = Arc::new(Counters::default());
        let log = Arc::new(log);

        let (tx_q, busy_q, counters_q, id_q, log_q) = (
            tx.clone(),
            busy.clone(),
            counters.clone(),
            keys.id().to_string(),
            log.clone(),
        );
        let queryable = session
            .declare_queryable(keys.run())
            .callback(move |query| {
                let refuse_busy = |q: zenoh::query::Query| {
                    let r = refusal(
                        &id_q,
                        "",
                        "busy: running another request",
                        true,
                        &counters_q,
                    );
                    let _ = q.reply_err(r).wait();
                };
                // Busy: refuse at once, from zenoh's thread, without reading the payload.
                if busy_q.swap(true, Ordering::AcqRel) {
                    log_q(&format!(
                        "refused (busy) a request from {}",
                        query.key_expr()
                    ));
                    refuse_busy(query);
                    return;
                }
                if let Err(e) = tx_q.try_send(Inbound::Query(query)) {
                    busy_q.store(false, Ordering::Release);
                    if let mpsc::TrySendError::Full(Inbound::Query(q))
                    | mpsc::TrySendError::Disconnected(Inbound::Query(q)) = e
                    {
                        refuse_busy(q);
                    }
                }
            })
            .wait()
            .map_err(zerr("declare the worker queryable"))?;
        let token = session
            .liveliness()
            .declare_token(keys.token())
            .wait()
            .map_err(zerr("declare the worker liveliness token"))?;

        let thread = std::thread::Builder::new()
            .name("sphflume-worker".into())
            .spawn(move || {
                let serving = Serving {
                    id: keys.id().to_string(),
                    reference_dir: o.reference_dir,
                    pool,
                    counters,
                    requests: AtomicU64::new(0),
                };
                while let Ok(Inbound::Query(query)) = rx.recv() {
                    let payload = query
                        .payload()
                        .map(|p| p.to_bytes().into_owned())
                        .unwrap_or_default();
                    let t0 = Instant::now();
                    let answer = serving.handle(&payload);
                    // Free before answering, so that the asker's next request, sent as soon as it has the
                    // answer, is taken (the queue holds one).
                    busy.store(false, Ordering::Release);
                    match answer {
                        Ok((reply, what)) => {
                            log(&format!(
                                "served {} (request {}) in {:.2} s",
                                what,
                                reply.id,
                                t0.elapsed().as_secs_f64()
                            ));
                            let bytes = serde_json::to_vec(&reply).expect("a reply serialises");
                            let _ = query
                                .reply(keys.run(), bytes)
                                .encoding(zenoh::bytes::Encoding::APPLICATION_JSON)
                                .wait();
                        }
                        Err((req_id, reason)) => {
                            log(&format!("refused request {req_id:?}: {reason}"));
                            let r =
                                refusal(&serving.id, &req_id, &reason, false, &serving.counters);
                            let _ = query.reply_err(r).wait();
                        }
                    }
                }
                drop(queryable);
                drop(token);
                session.close().wait().map_err(zerr("close"))
            })
            .map_err(|e| format!("cannot start the worker thread: {e}"))?;
        Ok(Worker {
            service: ServiceThread::new(tx, thread, || Inbound::Shutdown, "worker"),
        })
    }

    /// End the worker (after the request it is running, if any) and close its session.
    pub fn stop(self) -> Result<(), String> {
        self.service.stop()
    }
}

/// The JSON of a refusal, counted.
fn refusal(worker: &str, id: &str, reason: &str, busy: bool, c: &Counters) -> Vec<u8> {
    let refused = c.refused.fetch_add(1, Ordering::AcqRel) + 1;
    let r = WorkReply {
        schema: Default::default(),
        id: id.to_string(),
        worker: worker.to_string(),
        ok: false,
        error: Some(reason.to_string()),
        busy,
        served: c.served.load(Ordering::Acquire),
        refused,
        point: None,
        summary: None,
        series_csv: None,
    };
    serde_json::to_vec(&r).expect("a reply serialises")
}
