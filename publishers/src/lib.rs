//! swivel's wire: the message types every node meets through, their topics, the transports that carry
//! them (iceoryx2 shared memory between processes, an in-process FIFO for lockstep runs and tests) and
//! the recorder that writes them to MCAP.
//!
//! Messages are plain `#[repr(C)]` structs of scalars and fixed-size arrays with no implicit padding
//! (`bytemuck::Pod`), so they can be sent zero-copy, recorded byte for byte and compared bit for bit.
//! Convert to nalgebra at the edges ([`convert`]).

pub mod convert;
pub mod header;
pub mod lockstep;
pub mod message;
pub mod msg;
pub mod process;
pub mod recorder;
// The one text of `model::regular_file`, compiled here too (DESIGN §1: no dependency between them).
#[path = "../../model/src/regular_file.rs"]
#[allow(dead_code)] // `publishers` needs only what opens and creates its recordings.
mod regular_file;
pub mod topic;
pub mod transport;
pub mod validate;

pub use header::Header;
pub use message::Message;
pub use topic::{Topic, TopicInfo};
pub use validate::{Invalid, RejectKind};
