//! The stamp and sequence number every message starts with.

use bytemuck::{Pod, Zeroable};
use iceoryx2::prelude::ZeroCopySend;

/// Common header of every message.
///
/// `stamp_ns` is the time the content refers to (sensor sampling instant, or the control tick), in
/// nanoseconds of the run's clock: simulated time in lockstep, `CLOCK_MONOTONIC` in real time.
/// `seq` counts messages per publisher from 0; a gap at the subscriber means samples were
/// overwritten before they were read (safe overflow), a decrease means the publisher restarted.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Pod, Zeroable, ZeroCopySend)]
#[type_name("swivel.Header")]
pub struct Header {
    /// Time of the content, ns.
    pub stamp_ns: u64,
    /// Per-publisher message counter.
    pub seq: u64,
}
