//! The socket ends of a benchmark channel: a Unix domain datagram socket or a UDP socket on
//! loopback, connected to the other side, each message one datagram, received with a blocking
//! `recv` bounded by the deadline (the usual way to wait on a socket).

use std::io;
use std::net::UdpSocket;
use std::os::unix::net::UnixDatagram;
use std::path::{Path, PathBuf};
use std::time::Duration;

use publishers::process::monotonic_ns;

use super::endpoint::{Arrival, Endpoint};
use super::probe::Probe;

/// What the two socket kinds share.
pub trait Datagram {
    fn send(&self, bytes: &[u8]) -> io::Result<usize>;
    fn recv(&self, bytes: &mut [u8]) -> io::Result<usize>;
    fn set_read_timeout(&self, timeout: Option<Duration>) -> io::Result<()>;
    /// Connects to the other side's address, as [`SocketEndpoint::address`] gave it.
    fn connect_to(&self, address: &str) -> io::Result<()>;
    /// Where the other side sends to.
    fn address(&self) -> io::Result<String>;
}

impl Datagram for UnixDatagram {
    fn send(&self, bytes: &[u8]) -> io::Result<usize> {
        UnixDatagram::send(self, bytes)
    }
    fn recv(&self, bytes: &mut [u8]) -> io::Result<usize> {
        UnixDatagram::recv(self, bytes)
    }
    fn set_read_timeout(&self, timeout: Option<Duration>) -> io::Result<()> {
        UnixDatagram::set_read_timeout(self, timeout)
    }
    fn connect_to(&self, address: &str) -> io::Result<()> {
        self.connect(address)
    }
    fn address(&self) -> io::Result<String> {
        self.local_addr()?
            .as_pathname()
            .and_then(Path::to_str)
            .map(str::to_owned)
            .ok_or_else(|| io::Error::other("the socket has no path"))
    }
}

impl Datagram for UdpSocket {
    fn send(&self, bytes: &[u8]) -> io::Result<usize> {
        UdpSocket::send(self, bytes)
    }
    fn recv(&self, bytes: &mut [u8]) -> io::Result<usize> {
        UdpSocket::recv(self, bytes)
    }
    fn set_read_timeout(&self, timeout: Option<Duration>) -> io::Result<()> {
        UdpSocket::set_read_timeout(self, timeout)
    }
    fn connect_to(&self, address: &str) -> io::Result<()> {
        self.connect(address)
    }
    fn address(&self) -> io::Result<String> {
        Ok(self.local_addr()?.to_string())
    }
}

/// A socket end carrying `T`, one datagram per message.
pub struct SocketEndpoint<S: Datagram, T: Probe> {
    socket: S,
    buffer: Box<T>,
    /// A Unix socket's file, removed on drop.
    path: Option<PathBuf>,
}

impl<T: Probe> SocketEndpoint<UnixDatagram, T> {
    /// A Unix datagram socket bound to `path` (replacing a stale file there).
    pub fn unix(path: &Path) -> Result<Self, String> {
        let _ = std::fs::remove_file(path);
        let socket =
            UnixDatagram::bind(path).map_err(|e| format!("bind {}: {e}", path.display()))?;
        Ok(Self {
            socket,
            buffer: Box::new(T::zeroed()),
            path: Some(path.to_owned()),
        })
    }
}

impl<T: Probe> SocketEndpoint<UdpSocket, T> {
    /// A UDP socket on a free loopback port.
    pub fn udp() -> Result<Self, String> {
        let socket = UdpSocket::bind("127.0.0.1:0").map_err(|e| format!("bind udp: {e}"))?;
        Ok(Self {
            socket,
            buffer: Box::new(T::zeroed()),
            path: None,
        })
    }
}

impl<S: Datagram, T: Probe> SocketEndpoint<S, T> {
    /// Where the other side connects to.
    pub fn address(&self) -> Result<String, String> {
        self.socket.address().map_err(|e| e.to_string())
    }

    /// Sends to, and receives only from, `address`.
    pub fn connect(&mut self, address: &str) -> Result<(), String> {
        self.socket
            .connect_to(address)
            .map_err(|e| format!("connect {address}: {e}"))
    }
}

impl<S: Datagram, T: Probe> Drop for SocketEndpoint<S, T> {
    fn drop(&mut self) {
        if let Some(p) = &self.path {
            let _ = std::fs::remove_file(p);
        }
    }
}

impl<S: Datagram, T: Probe> Endpoint<T> for SocketEndpoint<S, T> {
    fn send(&mut self, msg: &T) -> Result<(), String> {
        let n = self
            .socket
            .send(msg.as_bytes())
            .map_err(|e| format!("send: {e}"))?;
        if n == T::BYTES {
            Ok(())
        } else {
            Err(format!("sent {n} of {} bytes", T::BYTES))
        }
    }

    fn receive(&mut self, deadline_ns: u64) -> Result<Option<Arrival>, String> {
        let now = monotonic_ns();
        if now >= deadline_ns {
            return Ok(None);
        }
        // Set before the wait, so it is not on the path of the message awaited.
        let left = Duration::from_nanos((deadline_ns - now).max(1_000));
        self.socket
            .set_read_timeout(Some(left))
            .map_err(|e| format!("timeout: {e}"))?;
        let bytes = bytemuck::bytes_of_mut(&mut *self.buffer);
        match self.socket.recv(bytes) {
            Ok(n) => {
                let at_ns = monotonic_ns();
                if n != T::BYTES {
                    return Err(format!("a {n}-byte datagram, expected {}", T::BYTES));
                }
                let m = &*self.buffer;
                m.validate().map_err(|e| format!("invalid message: {e}"))?;
                Ok(Some(Arrival {
                    at_ns,
                    header: *m.header(),
                    end: m.is_end(),
                }))
            }
            Err(e)
                if matches!(
                    e.kind(),
                    io::ErrorKind::WouldBlock
                        | io::ErrorKind::TimedOut
                        | io::ErrorKind::Interrupted
                ) =>
            {
                Ok(None)
            }
            Err(e) => Err(format!("recv: {e}")),
        }
    }
}
