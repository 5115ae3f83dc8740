//! The zenoh session a worker and a sweep's client each open, and the wording of zenoh's errors.

use crate::bus::config::{zenoh_config, NetOptions};
use zenoh::Wait;

pub(super) fn zerr(what: &str) -> impl Fn(zenoh::Error) -> String + '_ {
    move |e| format!("zenoh: {what}: {e}")
}

/// Open a session with the one zenoh configuration.
pub(super) fn open(net: &NetOptions) -> Result<zenoh::Session, String> {
    zenoh::open(zenoh_config(net)?).wait().map_err(zerr("open"))
}
