//! The thread behind a node or a worker: it owns the zenoh session and ends when it reads its shutdown message.

use std::sync::mpsc::SyncSender;
use std::thread::JoinHandle;

/// A service thread and the channel that stops it; dropping it stops it too, and waits.
pub(crate) struct ServiceThread<M> {
    tx: SyncSender<M>,
    thread: Option<JoinHandle<Result<(), String>>>,
    shutdown: fn() -> M,
    /// Named in the error when the thread panicked ("simulation", "worker").
    what: &'static str,
}

impl<M> ServiceThread<M> {
    pub(crate) fn new(
        tx: SyncSender<M>,
        thread: JoinHandle<Result<(), String>>,
        shutdown: fn() -> M,
        what: &'static str,
    ) -> Self {
        ServiceThread {
            tx,
            thread: Some(thread),
            shutdown,
            what,
        }
    }

    /// Send the shutdown message, wait for the thread and return what it returned.
    pub(crate) fn stop(mut self) -> Result<(), String> {
        self.finish()
    }

    fn finish(&mut self) -> Result<(), String> {
        let Some(t) = self.thread.take() else {
            return Ok(());
        };
        let _ = self.tx.send((self.shutdown)());
        t.join()
            .unwrap_or_else(|_| Err(format!("the {} thread panicked", self.what)))
    }
}

impl<M> Drop for ServiceThread<M> {
    fn drop(&mut self) {
        let _ = self.finish();
    }
}
