//! The contract every message type meets: plain bytes, zero-copy sendable, stamped, self-validating.

use bytemuck::Pod;
use iceoryx2::prelude::ZeroCopySend;

use crate::header::Header;
use crate::validate::Invalid;

/// A message that can travel on a topic.
///
/// `Pod` guarantees a `#[repr(C)]` layout without implicit padding, so a message's bytes are fully
/// defined: it can be recorded, hashed and compared byte for byte. `ZeroCopySend` lets iceoryx2 place
/// it in shared memory. `bytemuck::Zeroable::zeroed()` gives the empty message: every count 0, every
/// flag off.
pub trait Message: Pod + ZeroCopySend + std::fmt::Debug + Send + 'static {
    /// Stable type name, shared by every process (also iceoryx2's type name and the MCAP schema name).
    const TYPE_NAME: &'static str;

    /// The stamp and sequence number.
    fn header(&self) -> &Header;

    /// Mutable header, for publishers that stamp in place.
    fn header_mut(&mut self) -> &mut Header;

    /// Finite numbers, counts within capacity, values in physical range, reserved fields zero.
    fn validate(&self) -> Result<(), Invalid>;

    /// The message's bytes, exactly as they travel and are recorded.
    fn as_bytes(&self) -> &[u8] {
        bytemuck::bytes_of(self)
    }
}

/// Implements [`Message`] for a struct with a `header` field and an inherent `check()`.
macro_rules! impl_message {
    ($ty:ty, $name:literal) => {
        impl $crate::message::Message for $ty {
            const TYPE_NAME: &'static str = $name;
            fn header(&self) -> &$crate::header::Header {
                &self.header
            }
            fn header_mut(&mut self) -> &mut $crate::header::Header {
                &mut self.header
            }
            fn validate(&self) -> Result<(), $crate::validate::Invalid> {
                self.check()
            }
        }
    };
}
pub(crate) use impl_message;
