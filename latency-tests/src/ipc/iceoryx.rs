//! The iceoryx2 ends of a benchmark channel, through swivel's own transport
//! (`publishers::transport::ipc`: loan, copy the message in, send; the reader validates it and reads
//! it in place), either spinning on the subscriber or asleep on a wake-up event the writer
//! notifies after each send.

use iceoryx2::port::listener::{Listener, ListenerWaitError};
use iceoryx2::port::notifier::Notifier;
use iceoryx2::prelude::ipc;
use publishers::lockstep::{listener_of, notifier_of};
use publishers::process::monotonic_ns;
use publishers::transport::ipc::{IpcPublisher, IpcSubscriber, IpcTransport};
use publishers::transport::{Publisher, RunId, Subscriber, Transport};

use super::endpoint::{Arrival, Endpoint};
use super::probe::Probe;

/// Which end of the channel.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// Publishes `ping`, reads `pong`.
    Sender,
    /// Reads `ping`, publishes `pong`.
    Peer,
}

const PING_WAKE: &str = "bench/ping/wake";
const PONG_WAKE: &str = "bench/pong/wake";

/// An iceoryx2 end: a publisher, a subscriber and, event-woken, a notifier and a listener.
pub struct IceoryxEndpoint<T: Probe> {
    publisher: IpcPublisher<T>,
    subscriber: IpcSubscriber<T>,
    wake: Option<(Notifier<ipc::Service>, Listener<ipc::Service>)>,
    // Last: the ports above go before their node.
    _transport: IpcTransport,
}

impl<T: Probe> IceoryxEndpoint<T> {
    /// `side`'s ports on the services of `run`; `event` adds the wake-up events.
    pub fn open(run: &RunId, side: Side, event: bool) -> Result<Self, String> {
        let node = match side {
            Side::Sender => "bench-sender",
            Side::Peer => "bench-peer",
        };
        let transport = IpcTransport::new(run, node).map_err(|e| e.to_string())?;
        let (out, inp, notify, listen) = match side {
            Side::Sender => (T::PING, T::PONG, PING_WAKE, PONG_WAKE),
            Side::Peer => (T::PONG, T::PING, PONG_WAKE, PING_WAKE),
        };
        let subscriber = transport.subscriber(inp).map_err(|e| e.to_string())?;
        let publisher = transport.publisher(out).map_err(|e| e.to_string())?;
        let wake = if event {
            Some((
                notifier_of(&transport, notify).map_err(|e| e.to_string())?,
                listener_of(&transport, listen).map_err(|e| e.to_string())?,
            ))
        } else {
            None
        };
        Ok(Self {
            publisher,
            subscriber,
            wake,
            _transport: transport,
        })
    }

    /// Connects to the other side's subscriber, which may have appeared after this publisher
    /// (iceoryx2 has no background thread to do it).
    pub fn connect(&mut self) -> Result<(), String> {
        self.publisher
            .update_connections()
            .map_err(|e| e.to_string())
    }
}

impl<T: Probe> Endpoint<T> for IceoryxEndpoint<T> {
    fn send(&mut self, msg: &T) -> Result<(), String> {
        self.publisher.send(msg).map_err(|e| e.to_string())?;
        if let Some((notifier, _)) = &self.wake {
            notifier.notify().map_err(|e| format!("notify: {e:?}"))?;
        }
        Ok(())
    }

    fn receive(&mut self, deadline_ns: u64) -> Result<Option<Arrival>, String> {
        loop {
            let got = self
                .subscriber
                .recv_with(|m| Arrival {
                    at_ns: monotonic_ns(),
                    header: *m.header(),
                    end: m.is_end(),
                })
                .map_err(|e| e.to_string())?;
            if got.is_some() {
                return Ok(got);
            }
            let now = monotonic_ns();
            if now >= deadline_ns {
                return Ok(None);
            }
            match &self.wake {
                None => std::hint::spin_loop(),
                // Wake-ups for samples already read leave the event set: the next wait then
                // returns at once and finds nothing, which costs a loop, never a sample.
                Some((_, listener)) => {
                    let left = std::time::Duration::from_nanos(deadline_ns - now);
                    match listener.timed_wait(|_| {}, left) {
                        Ok(_) | Err(ListenerWaitError::InterruptSignal) => {}
                        Err(e) => return Err(format!("wait: {e:?}")),
                    }
                }
            }
        }
    }
}
