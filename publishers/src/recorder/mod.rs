//! Append-only MCAP recording of (topic, stamp, payload bytes), written off the real-time thread.
//!
//! A recording is a standard MCAP file, for Foxglove and other MCAP readers (the tests check it
//! against the `mcap` crate's reader): uncompressed chunks with CRCs, one schema per payload type
//! and one channel per topic. Each message's
//! `log_time` and `publish_time` are its stamp; its data is the exact `seq` as a little-endian u64
//! followed by the payload bytes ([`MESSAGE_ENCODING`]), since MCAP's own `sequence` field holds
//! only the low 32 bits. The schema body says this in text ([`SCHEMA_ENCODING`]).
//!
//! - [`RecordingWriter`] writes a recording; equal input and options give equal bytes. Its
//!   `flush` pushes bytes out without closing the open chunk, so a crash loses at most that chunk.
//! - [`read_recording`] reads one back, up to the last intact chunk of a crashed or damaged file,
//!   and says how it ends ([`RecordingEnd`]).
//! - [`Recorder::spawn`] moves a writer to its own thread, fed through a lock-free ring by a
//!   [`RecorderProducer`] that the real-time thread can call.
//! - `add_message_topic`, `write_message` and `push_message` do the same for swivel's own
//!   [`Topic`](crate::topic::Topic)s and [`Message`](crate::message::Message)s.

mod error;
mod frame;
mod producer;
mod reader;
mod records;
mod resume;
mod rewrite;
mod sink;
mod thread;
mod typed;
mod writer;

pub use error::RecordingError;
pub use producer::RecorderProducer;
pub use reader::{MAX_RECORDING_BYTES, RecordedMessage, Recording, RecordingEnd, read_recording};
pub use resume::{earlier_incarnations, incarnation_file, last_recorded, run_messages};
pub use rewrite::write_messages;
pub use thread::{Recorder, RecorderHandle, RecorderStats};
pub use writer::{DEFAULT_CHUNK_SIZE, RecordingOptions, RecordingWriter, TopicId};

/// The Header's `library`: names this framing rather than the mcap crate's version, so that a
/// crate update leaves the bytes unchanged. Bump it when the framing changes.
pub const LIBRARY: &str = "swivel-recorder/1";
/// Encoding of the schema bodies: a line of text describing the message data.
pub const SCHEMA_ENCODING: &str = "swivel-repr-c";
/// Encoding of message data: `seq` (u64 little-endian), then the `#[repr(C)]` payload.
pub const MESSAGE_ENCODING: &str = "swivel-repr-c-le";
/// Bytes of the `seq` that leads each message's data.
pub const SEQ_PREFIX_LEN: usize = 8;
