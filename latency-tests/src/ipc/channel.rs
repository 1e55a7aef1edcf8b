//! Opening one end of a benchmark channel on any of the four transports, and the handshake that
//! joins the two ends: each side opens its end, tells the other its address, and connects to the
//! other's (for iceoryx2 the address is the run's service names, and connecting is updating the
//! publisher's connections).

use std::net::UdpSocket;
use std::os::unix::net::UnixDatagram;
use std::path::Path;

use publishers::transport::RunId;

use super::endpoint::{Arrival, Endpoint, TransportKind};
use super::iceoryx::{IceoryxEndpoint, Side};
use super::probe::Probe;
use super::socket::SocketEndpoint;

/// The address iceoryx2 ends give: the run id names their services.
const SERVICES: &str = "services";

/// One end on whichever transport.
pub enum AnyEndpoint<T: Probe> {
    /// Boxed: its ports are kilobytes, the sockets a few words.
    Iceoryx(Box<IceoryxEndpoint<T>>),
    Unix(SocketEndpoint<UnixDatagram, T>),
    Udp(SocketEndpoint<UdpSocket, T>),
}

impl<T: Probe> AnyEndpoint<T> {
    /// `side`'s end on `kind`: iceoryx2 services of `run`, or a socket (Unix ones in
    /// `socket_dir`).
    pub fn open(
        kind: TransportKind,
        side: Side,
        run: &RunId,
        socket_dir: &Path,
    ) -> Result<Self, String> {
        Ok(match kind {
            TransportKind::IceoryxPoll => {
                Self::Iceoryx(Box::new(IceoryxEndpoint::open(run, side, false)?))
            }
            TransportKind::IceoryxEvent => {
                Self::Iceoryx(Box::new(IceoryxEndpoint::open(run, side, true)?))
            }
            TransportKind::Uds => {
                let name = match side {
                    Side::Sender => "s.sock",
                    Side::Peer => "p.sock",
                };
                Self::Unix(SocketEndpoint::unix(&socket_dir.join(name))?)
            }
            TransportKind::Udp => Self::Udp(SocketEndpoint::udp()?),
        })
    }

    /// What the other side passes to [`connect`](Self::connect).
    pub fn address(&self) -> Result<String, String> {
        match self {
            Self::Iceoryx(_) => Ok(SERVICES.to_owned()),
            Self::Unix(s) => s.address(),
            Self::Udp(s) => s.address(),
        }
    }

    /// Joins the other side, which gave `address`.
    pub fn connect(&mut self, address: &str) -> Result<(), String> {
        match self {
            Self::Iceoryx(e) => e.connect(),
            Self::Unix(s) => s.connect(address),
            Self::Udp(s) => s.connect(address),
        }
    }
}

impl<T: Probe> Endpoint<T> for AnyEndpoint<T> {
    fn send(&mut self, msg: &T) -> Result<(), String> {
        match self {
            Self::Iceoryx(e) => e.send(msg),
            Self::Unix(s) => s.send(msg),
            Self::Udp(s) => s.send(msg),
        }
    }

    fn receive(&mut self, deadline_ns: u64) -> Result<Option<Arrival>, String> {
        match self {
            Self::Iceoryx(e) => e.receive(deadline_ns),
            Self::Unix(s) => s.receive(deadline_ns),
            Self::Udp(s) => s.receive(deadline_ns),
        }
    }
}
