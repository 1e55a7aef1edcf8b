//! One small publish/subscribe API over two transports: iceoryx2 shared memory between processes
//! ([`ipc`]) and a deterministic in-process FIFO ([`local`]) for the lockstep executive and tests.
//!
//! A publisher sends messages exactly as given (the caller owns `stamp_ns` and `seq`). A subscriber
//! hands out only messages that pass [`Message::validate`] and whose stamp does not go backwards;
//! everything else is counted in [`SubscriberStats`] by reason and dropped.

mod admission;
mod error;
pub mod ipc;
pub mod local;
pub mod run_files;
mod run_id;

pub use admission::SubscriberStats;
pub use error::TransportError;
pub use run_id::RunId;

use crate::message::Message;
use crate::topic::Topic;

/// The sending end of a topic.
pub trait Publisher<T: Message> {
    /// Copies `msg` into a sample and sends it.
    fn send(&mut self, msg: &T) -> Result<(), TransportError>;

    /// Loans a zeroed sample, lets `fill` write it in place, and sends it: no copy of large payloads.
    fn send_with<F: FnOnce(&mut T)>(&mut self, fill: F) -> Result<(), TransportError>;

    /// Connects subscribers that appeared since the last send and hands them the topic's history.
    /// iceoryx2 has no background thread, so a latched topic that is sent only on change (`plan`)
    /// reaches a restarted subscriber only after this: owning loops call it once per tick.
    fn update_connections(&mut self) -> Result<(), TransportError>;
}

/// The receiving end of a topic. Never blocks.
pub trait Subscriber<T: Message> {
    /// Hands the next valid message to `read` in place and returns what it returns; `None` when
    /// nothing valid is waiting. Invalid messages on the way are counted and skipped.
    fn recv_with<R, F: FnOnce(&T) -> R>(&mut self, read: F) -> Result<Option<R>, TransportError>;

    /// The next valid message, copied out.
    fn try_recv(&mut self) -> Result<Option<T>, TransportError> {
        self.recv_with(|m| *m)
    }

    /// Hands up to `max` waiting valid messages to `read` in FIFO order; returns how many. Bounded so
    /// a flood cannot stretch a real-time tick.
    fn drain<F: FnMut(&T)>(&mut self, max: usize, mut read: F) -> Result<usize, TransportError> {
        let mut n = 0;
        while n < max {
            if self.recv_with(&mut read)?.is_none() {
                break;
            }
            n += 1;
        }
        Ok(n)
    }

    /// The newest valid message waiting, copied out; older ones are consumed (and counted).
    fn latest(&mut self) -> Result<Option<T>, TransportError> {
        let mut last = None;
        while let Some(m) = self.try_recv()? {
            last = Some(m);
        }
        Ok(last)
    }

    /// What this subscriber has received, rejected and lost.
    fn stats(&self) -> &SubscriberStats;
}

/// A factory of publishers and subscribers: what an executive is generic over.
pub trait Transport {
    type Publisher<T: Message>: Publisher<T>;
    type Subscriber<T: Message>: Subscriber<T>;

    /// A publisher on `topic`.
    fn publisher<T: Message>(&self, topic: Topic<T>) -> Result<Self::Publisher<T>, TransportError>;

    /// A subscriber on `topic`.
    fn subscriber<T: Message>(
        &self,
        topic: Topic<T>,
    ) -> Result<Self::Subscriber<T>, TransportError>;
}
