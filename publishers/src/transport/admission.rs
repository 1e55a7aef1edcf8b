//! The gate every received message passes, and the counters it keeps, shared by both transports.

use crate::message::Message;
use crate::validate::{Invalid, RejectKind};

/// Largest forward step between consecutive accepted stamps on one subscriber: one hour. Even a
/// topic sent on change (`loc/fix`) is not silent that long in a run.
const MAX_STAMP_JUMP_NS: u64 = 3_600_000_000_000;

/// Counters of one subscriber since it was created.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SubscriberStats {
    /// Messages taken off the transport, valid or not.
    pub received: u64,
    /// Messages handed to the reader.
    pub accepted: u64,
    /// Rejected messages, indexed by [`RejectKind`].
    pub rejected: [u64; RejectKind::COUNT],
    /// Messages the publisher sent that never arrived: overwritten in a full queue (safe overflow),
    /// counted from gaps in `seq`.
    pub dropped: u64,
    /// Times `seq` went down: the publisher restarted.
    pub publisher_restarts: u64,
    /// The most recent rejection.
    pub last_rejection: Option<Invalid>,
    last_seq: Option<u64>,
    last_stamp_ns: Option<u64>,
}

impl SubscriberStats {
    /// All rejections, whatever the reason.
    pub fn rejected_total(&self) -> u64 {
        self.rejected.iter().sum()
    }

    /// Rejections of one kind.
    pub fn rejected(&self, kind: RejectKind) -> u64 {
        self.rejected[kind as usize]
    }

    /// Counts `msg` and decides whether the reader may see it.
    ///
    /// Sequence bookkeeping uses only messages whose content is valid, so one corrupt `seq` cannot
    /// fake a burst of drops. A decreasing `seq` means the publisher restarted: its clock may have
    /// restarted too (simulated time), so the stamp order starts afresh.
    pub(crate) fn admit<T: Message>(&mut self, msg: &T) -> bool {
        self.received += 1;
        let header = *msg.header();
        if let Err(reason) = msg.validate() {
            return self.reject(reason);
        }
        match self.last_seq {
            Some(last) if header.seq > last => self.dropped += header.seq - last - 1,
            Some(last) if header.seq < last => {
                self.publisher_restarts += 1;
                self.last_stamp_ns = None;
            }
            _ => {}
        }
        self.last_seq = Some(header.seq);
        if let Some(previous_ns) = self.last_stamp_ns {
            if header.stamp_ns < previous_ns {
                return self.reject(Invalid::StampBackwards {
                    stamp_ns: header.stamp_ns,
                    previous_ns,
                });
            }
            // A stamp far in the future would otherwise lock every later message out.
            if header.stamp_ns - previous_ns > MAX_STAMP_JUMP_NS {
                return self.reject(Invalid::StampJump {
                    stamp_ns: header.stamp_ns,
                    previous_ns,
                });
            }
        }
        self.accepted += 1;
        self.last_stamp_ns = Some(header.stamp_ns);
        true
    }

    fn reject(&mut self, reason: Invalid) -> bool {
        self.rejected[reason.kind() as usize] += 1;
        self.last_rejection = Some(reason);
        false
    }
}
