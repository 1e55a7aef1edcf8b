//! What can go wrong while recording: one typed error, displayed on one line.

use std::io;
use std::path::PathBuf;

use thiserror::Error;

/// An error from writing or opening a recording.
#[derive(Debug, Error)]
pub enum RecordingError {
    #[error("cannot create recording {}: {source}", path.display())]
    Create { path: PathBuf, source: io::Error },
    #[error("cannot read recording {}: {source}", path.display())]
    Open { path: PathBuf, source: io::Error },
    #[error(
        "recording {} is {len} bytes, more than the {limit} a recording may have",
        path.display()
    )]
    TooLarge { path: PathBuf, len: u64, limit: u64 },
    #[error("recording I/O failed: {0}")]
    Io(#[from] io::Error),
    #[error("MCAP writer failed: {0}")]
    Mcap(mcap::McapError),
    #[error("topic `{topic}` is already registered")]
    DuplicateTopic { topic: String },
    #[error("type `{type_name}` is registered with {registered} bytes, not {requested}")]
    TypeSizeConflict {
        type_name: String,
        registered: usize,
        requested: usize,
    },
    #[error("topic id {id} was not registered on this writer")]
    UnknownTopic { id: u16 },
    #[error("payload for topic `{topic}` is {actual} bytes, the topic's type has {expected}")]
    PayloadSize {
        topic: String,
        expected: usize,
        actual: usize,
    },
    #[error(
        "a recorder ring of {ring_bytes} bytes cannot hold one {frame_bytes}-byte frame of topic `{topic}`"
    )]
    RingTooSmall {
        ring_bytes: usize,
        frame_bytes: usize,
        topic: String,
    },
    #[error("the recorder's writer thread panicked")]
    ThreadPanicked,
}

impl From<mcap::McapError> for RecordingError {
    /// Keeps I/O failures as `Io`: mcap's own message for them drops the underlying cause.
    fn from(err: mcap::McapError) -> Self {
        match err {
            mcap::McapError::Io(err) => Self::Io(err),
            err => Self::Mcap(err),
        }
    }
}
