//! The IPC benchmark's messages: one `#[repr(C)]` type per payload size (64 B, 4 KB, 64 KB; the
//! whole message is that size), a stamped header, an end flag and filler, so that every transport
//! carries exactly the same bytes. 64 KB is 64 000 B: UDP carries at most 65 507 B in one datagram.

use bytemuck::{Pod, Zeroable};
use iceoryx2::prelude::ZeroCopySend;
use publishers::topic::{ServiceSizing, Topic};
use publishers::{Header, Invalid, Message};

/// Bytes before the filler: the header and the end flag.
const HEAD_BYTES: usize = 24;

/// A benchmark message.
pub trait Probe: Message {
    /// The message's size, bytes.
    const BYTES: usize;
    /// sender → peer.
    const PING: Topic<Self>;
    /// peer → sender.
    const PONG: Topic<Self>;

    /// A message with a deterministic, non-zero filler (so no transport can shortcut zeros).
    fn filled() -> Self;
    fn is_end(&self) -> bool;
    fn set_end(&mut self, end: bool);
}

/// The services' capacities: one publisher and one subscriber per direction, a queue that rides
/// out a 16-message stall of the reader before the oldest is overwritten (and counted lost).
pub const SIZING: ServiceSizing = ServiceSizing {
    max_publishers: 1,
    max_subscribers: 1,
    history: 0,
    subscriber_buffer: 16,
    subscriber_borrowed: 1,
    publisher_loaned: 1,
};

macro_rules! probe {
    ($name:ident, $type_name:literal, $bytes:expr, $ping:literal, $pong:literal) => {
        #[doc = concat!("A ", stringify!($bytes), "-byte benchmark message.")]
        #[repr(C)]
        #[derive(Debug, Clone, Copy, Pod, Zeroable, ZeroCopySend)]
        #[type_name($type_name)]
        pub struct $name {
            pub header: Header,
            /// 1 on the message that ends the run, else 0.
            pub end: u64,
            pub fill: [u8; $bytes - HEAD_BYTES],
        }

        impl Message for $name {
            const TYPE_NAME: &'static str = $type_name;
            fn header(&self) -> &Header {
                &self.header
            }
            fn header_mut(&mut self) -> &mut Header {
                &mut self.header
            }
            fn validate(&self) -> Result<(), Invalid> {
                if self.end > 1 {
                    return Err(Invalid::UnknownVariant {
                        field: "end",
                        value: self.end,
                    });
                }
                Ok(())
            }
        }

        impl Probe for $name {
            const BYTES: usize = $bytes;
            const PING: Topic<Self> = Topic::new($ping, 0.0, SIZING);
            const PONG: Topic<Self> = Topic::new($pong, 0.0, SIZING);

            fn filled() -> Self {
                let mut m = Self::zeroed();
                for (i, b) in m.fill.iter_mut().enumerate() {
                    *b = (i % 251) as u8 + 1;
                }
                m
            }
            fn is_end(&self) -> bool {
                self.end == 1
            }
            fn set_end(&mut self, end: bool) {
                self.end = u64::from(end);
            }
        }
    };
}

probe!(
    Probe64,
    "swivel.bench.Probe64",
    64,
    "bench/64/ping",
    "bench/64/pong"
);
probe!(
    Probe4k,
    "swivel.bench.Probe4k",
    4_000,
    "bench/4k/ping",
    "bench/4k/pong"
);
probe!(
    Probe64k,
    "swivel.bench.Probe64k",
    64_000,
    "bench/64k/ping",
    "bench/64k/pong"
);

/// The payload sizes the benchmark runs, bytes.
pub const SIZES: [usize; 3] = [Probe64::BYTES, Probe4k::BYTES, Probe64k::BYTES];

/// `$f::<P>($args)` for the probe type `P` of `$bytes` bytes; an `Err` for any other size.
macro_rules! for_size {
    ($bytes:expr, $f:ident ( $($arg:expr),* )) => {
        match $bytes {
            64 => $f::<$crate::ipc::probe::Probe64>($($arg),*),
            4_000 => $f::<$crate::ipc::probe::Probe4k>($($arg),*),
            64_000 => $f::<$crate::ipc::probe::Probe64k>($($arg),*),
            other => Err(format!(
                "no {other}-byte probe; the sizes are {:?}",
                $crate::ipc::probe::SIZES
            )),
        }
    };
}
pub(crate) use for_size;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_message_is_exactly_its_nominal_size() {
        assert_eq!(std::mem::size_of::<Probe64>(), 64);
        assert_eq!(std::mem::size_of::<Probe4k>(), 4_000);
        assert_eq!(std::mem::size_of::<Probe64k>(), 64_000);
        let mut m = Probe4k::filled();
        assert!(m.fill.iter().all(|&b| b != 0));
        assert_eq!(m.validate(), Ok(()));
        m.set_end(true);
        assert!(m.is_end());
        m.end = 2;
        assert!(m.validate().is_err());
    }
}
