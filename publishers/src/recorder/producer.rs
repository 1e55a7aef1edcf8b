//! The real-time side of the recorder: copies one message into the ring, or counts it as lost.

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use rtrb::Producer;

use super::TopicId;
use super::frame::{self, FrameHeader};

/// Messages the producer could not hand to the writer thread, shared with the [`RecorderHandle`]
/// for its final statistics.
///
/// [`RecorderHandle`]: super::RecorderHandle
#[derive(Debug, Default)]
pub(super) struct Lost {
    /// The ring was full.
    pub dropped: AtomicU64,
    /// Unknown topic, or a payload of the wrong size.
    pub rejected: AtomicU64,
}

/// Hands messages to the recorder's writer thread. Owned by the real-time thread: `push` never
/// allocates, locks, blocks or makes a syscall.
pub struct RecorderProducer {
    ring: Producer<u8>,
    /// Payload size of each topic, indexed by [`TopicId`].
    payload_sizes: Box<[usize]>,
    lost: Arc<Lost>,
    lossless: bool,
}

impl RecorderProducer {
    pub(super) fn new(ring: Producer<u8>, payload_sizes: Box<[usize]>, lost: Arc<Lost>) -> Self {
        Self {
            ring,
            payload_sizes,
            lost,
            lossless: false,
        }
    }

    /// Makes [`push`](Self::push) wait for room instead of dropping when the ring is full. For
    /// lockstep executives, whose recording must be complete and which have no deadline to keep;
    /// never on a real-time thread. A ring whose writer thread is gone still drops (and counts).
    pub fn set_lossless(&mut self, lossless: bool) {
        self.lossless = lossless;
    }

    /// Queues one message for recording. Returns `false`, and counts the message, if the ring has
    /// no room for it ([`dropped`](Self::dropped)) or if the topic is unknown or the payload has
    /// the wrong size ([`rejected`](Self::rejected)).
    pub fn push(&mut self, topic: TopicId, stamp_ns: u64, seq: u64, payload: &[u8]) -> bool {
        if self.payload_sizes.get(usize::from(topic.0)) != Some(&payload.len()) {
            self.lost.rejected.fetch_add(1, Ordering::Relaxed);
            return false;
        }
        let header = FrameHeader {
            topic: topic.0,
            stamp_ns,
            seq,
        };
        let mut queued = frame::push(&mut self.ring, header, payload);
        while !queued && self.lossless && !self.ring.is_abandoned() {
            std::thread::sleep(std::time::Duration::from_micros(100));
            queued = frame::push(&mut self.ring, header, payload);
        }
        if !queued {
            self.lost.dropped.fetch_add(1, Ordering::Relaxed);
        }
        queued
    }

    /// Messages lost so far because the ring was full.
    pub fn dropped(&self) -> u64 {
        self.lost.dropped.load(Ordering::Relaxed)
    }

    /// Messages refused so far for an unknown topic or a payload of the wrong size.
    pub fn rejected(&self) -> u64 {
        self.lost.rejected.load(Ordering::Relaxed)
    }
}
