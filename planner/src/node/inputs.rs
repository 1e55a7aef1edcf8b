//! Admission of input messages: a repeated sample is ignored, one that fails `validate()` or whose
//! stamp goes backwards is rejected, and sequence gaps count as dropped.

use publishers::Message;
use publishers::header::Header;
use publishers::msg::diagnostics::{Diagnostics, NodeId};

/// Counts over every input of a node, as its diagnostics report them.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct InputCounters {
    pub received: u64,
    pub rejected: u64,
    pub dropped: u64,
}

impl InputCounters {
    /// The planner's `diagnostics` message reporting these counts, with `header`.
    pub fn diagnostics(&self, header: Header) -> Diagnostics {
        let mut msg: Diagnostics = bytemuck::Zeroable::zeroed();
        msg.header = header;
        msg.node = NodeId::Planner as u32;
        msg.received = self.received;
        msg.rejected = self.rejected;
        msg.dropped = self.dropped;
        msg
    }
}

/// Outcome of offering a message to an input.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Admit {
    Accepted,
    /// The same sample as the last one accepted (its header is equal): ignored, not counted.
    Repeated,
    Rejected,
}

/// The acceptance bookkeeping of one input.
#[derive(Debug, Clone, Copy, Default)]
pub struct InputGate {
    last: Option<Header>,
}

impl InputGate {
    /// Offers `msg`; counts the outcome into `counters`.
    pub fn admit<M: Message>(&mut self, msg: &M, counters: &mut InputCounters) -> Admit {
        let header = *msg.header();
        if self.last == Some(header) {
            return Admit::Repeated;
        }
        let backwards = self
            .last
            .is_some_and(|last| header.stamp_ns < last.stamp_ns);
        if backwards || msg.validate().is_err() {
            counters.rejected += 1;
            return Admit::Rejected;
        }
        if let Some(last) = self.last
            && header.seq > last.seq + 1
        {
            counters.dropped += header.seq - last.seq - 1;
        }
        self.last = Some(header);
        counters.received += 1;
        Admit::Accepted
    }

    /// The header of the last accepted message.
    pub fn last(&self) -> Option<Header> {
        self.last
    }
}
