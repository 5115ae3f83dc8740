//! The wording of zenoh's errors, for the worker and the sweep's client.

pub(super) fn zerr(what: &str) -> impl Fn(zenoh::Error) -> String + '_ {
    move |e| format!("zenoh: {what}: {e}")
}
