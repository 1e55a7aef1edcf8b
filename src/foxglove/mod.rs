//! A run as Foxglove sees it, through the official Foxglove SDK (`foxglove` crate): a companion
//! MCAP of a finished run, and a live view of a running one, both under Foxglove's well-known
//! schemas (transforms, poses, laser scan, occupancy grid, plan, obstacles) and swivel's own
//! records for the rest, protobuf-encoded by the SDK.
//!
//! - [`convert`]: swivel message → SDK message, one pure function each;
//! - [`records`]: swivel's own records (motor command, status, headings, diagnostics);
//! - [`sources`]: finding and reading a run's recordings, damaged ones up to their damage;
//! - [`export`]: which source feeds which channel, and writing the file with the SDK's writer;
//! - [`live`]: `swivel run --foxglove`: the SDK's WebSocket server fed from the run's topics.

pub mod convert;
pub mod export;
pub mod live;
pub mod records;
pub mod sources;

pub use export::{ExportError, export_run};

/// An SDK message's bytes as the SDK encodes them for its channels (protobuf).
pub fn encode<T: foxglove::Encode>(message: &T) -> Vec<u8> {
    let mut buf = Vec::with_capacity(message.encoded_len().unwrap_or(256));
    message
        .encode(&mut buf)
        .expect("encoding into a growable buffer cannot run out of space");
    buf
}
