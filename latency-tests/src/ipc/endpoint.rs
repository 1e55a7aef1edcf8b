//! One end of a benchmark channel, whatever carries it: send a message, or wait until one arrives
//! or a deadline passes and say when it arrived. The four transports the benchmark compares and
//! how each side of a channel is set up.

use publishers::Header;
use serde::Serialize;

use super::probe::Probe;

/// The transports compared, in report order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum TransportKind {
    /// swivel's path: iceoryx2 through `publishers::transport::ipc`, the reader spinning on
    /// `receive` (what a real-time loop's poll costs when data is there).
    #[serde(rename = "iceoryx2-poll")]
    IceoryxPoll,
    /// The same, with a wake-up event after each send and the reader asleep on it.
    #[serde(rename = "iceoryx2-event")]
    IceoryxEvent,
    /// A Unix domain datagram socket, blocking receive.
    #[serde(rename = "uds")]
    Uds,
    /// UDP on loopback, blocking receive.
    #[serde(rename = "udp")]
    Udp,
}

impl TransportKind {
    pub const ALL: [TransportKind; 4] = [
        TransportKind::IceoryxPoll,
        TransportKind::IceoryxEvent,
        TransportKind::Uds,
        TransportKind::Udp,
    ];

    /// The name in reports, file names and the peer's command line.
    pub fn name(self) -> &'static str {
        match self {
            TransportKind::IceoryxPoll => "iceoryx2-poll",
            TransportKind::IceoryxEvent => "iceoryx2-event",
            TransportKind::Uds => "uds",
            TransportKind::Udp => "udp",
        }
    }

    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|t| t.name() == name)
    }
}

/// A message as it arrived.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Arrival {
    /// `CLOCK_MONOTONIC` when the reader had it, ns.
    pub at_ns: u64,
    pub header: Header,
    pub end: bool,
}

/// One end of a channel carrying `T`.
pub trait Endpoint<T: Probe> {
    /// Sends `msg` (and wakes the reader, where the transport needs that).
    fn send(&mut self, msg: &T) -> Result<(), String>;

    /// The next message, if one arrives before `deadline_ns` (`CLOCK_MONOTONIC`).
    fn receive(&mut self, deadline_ns: u64) -> Result<Option<Arrival>, String>;
}
