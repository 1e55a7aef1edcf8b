//! The MCAP writer: one schema per payload type, one channel per topic, and options pinned so that
//! equal input gives equal bytes.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufWriter, Seek, Write};
use std::path::Path;

use mcap::records::MessageHeader;
use mcap::{WriteOptions, Writer};

use super::sink::SharedSink;
use super::{LIBRARY, MESSAGE_ENCODING, RecordingError, SCHEMA_ENCODING, SEQ_PREFIX_LEN};

/// Default target size of a chunk's records. A crash loses at most the open chunk, so this bounds
/// what a crash can cost.
pub const DEFAULT_CHUNK_SIZE: u64 = 256 * 1024;

/// Default longest span of message stamps in one chunk: 0.25 s. A crash loses at most the open
/// chunk, so this bounds the loss in time as [`DEFAULT_CHUNK_SIZE`] bounds it in bytes (a control
/// recording writes about 145 kB/s, so the size alone let a kill -9 cost 1.8 s of ticks).
pub const DEFAULT_CHUNK_PERIOD_NS: u64 = 250_000_000;

/// How a recording is laid out. Everything else (no compression, CRCs, indexes, the library
/// string) is fixed, so that the bytes depend only on these options and the input.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RecordingOptions {
    /// A chunk is closed once its records exceed this many bytes.
    pub chunk_size: u64,
    /// A chunk is also closed after a message stamped this many nanoseconds or more after the
    /// chunk's first message (`None`: by size only). Stamps, not the writer's clock, decide, so
    /// equal input still gives equal bytes.
    pub chunk_period_ns: Option<u64>,
}

impl Default for RecordingOptions {
    fn default() -> Self {
        Self {
            chunk_size: DEFAULT_CHUNK_SIZE,
            chunk_period_ns: Some(DEFAULT_CHUNK_PERIOD_NS),
        }
    }
}

impl RecordingOptions {
    /// Chunks of at most `chunk_size` bytes and the default period.
    pub fn with_chunk_size(chunk_size: u64) -> Self {
        Self {
            chunk_size,
            ..Self::default()
        }
    }
}

/// A topic registered on a [`RecordingWriter`], in registration order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct TopicId(pub(super) u16);

struct Topic {
    name: String,
    channel: u16,
    payload_size: usize,
}

/// Writes (topic, stamp, seq, payload) records to an MCAP file that Foxglove and the `mcap` tools
/// can open. Dropping it without [`finish`](Self::finish) still finishes the file, but silently.
pub struct RecordingWriter<W: Write + Seek> {
    mcap: Writer<SharedSink<W>>,
    sink: SharedSink<W>,
    topics: Vec<Topic>,
    /// Schema id and payload size of each type, so that a type always has one size.
    types: BTreeMap<String, (u16, usize)>,
    /// The message data being assembled (seq prefix + payload), reused to avoid an allocation per
    /// message.
    data: Vec<u8>,
    chunk_period_ns: Option<u64>,
    /// Stamp of the first message written since this writer last closed a chunk for its period.
    /// A chunk `mcap` closes for its size starts later than this, so it is closed early, never
    /// late.
    chunk_first_ns: Option<u64>,
}

impl RecordingWriter<BufWriter<File>> {
    /// Creates (or truncates) the file at `path` and writes the MCAP header.
    pub fn create(path: impl AsRef<Path>) -> Result<Self, RecordingError> {
        let path = path.as_ref();
        let file =
            crate::regular_file::create_regular(path).map_err(|source| RecordingError::Create {
                path: path.to_path_buf(),
                source,
            })?;
        Self::new(BufWriter::new(file))
    }
}

impl<W: Write + Seek> RecordingWriter<W> {
    /// Starts a recording on `w` with the default options.
    pub fn new(w: W) -> Result<Self, RecordingError> {
        Self::with_options(w, RecordingOptions::default())
    }

    /// Starts a recording on `w`: writes the magic and the header.
    pub fn with_options(w: W, options: RecordingOptions) -> Result<Self, RecordingError> {
        let (sink, mcap_sink) = SharedSink::new(w);
        let mcap_options = WriteOptions::new()
            .compression(None)
            .library(LIBRARY)
            .chunk_size(Some(options.chunk_size))
            .calculate_chunk_crcs(true)
            .calculate_data_section_crc(true)
            .calculate_summary_section_crc(true);
        Ok(Self {
            mcap: Writer::with_options(mcap_sink, mcap_options)?,
            sink,
            topics: Vec::new(),
            types: BTreeMap::new(),
            data: Vec::new(),
            chunk_period_ns: options.chunk_period_ns,
            chunk_first_ns: None,
        })
    }

    /// Registers `topic`, whose payloads are `payload_size`-byte values of `type_name`. The first
    /// topic of a type also writes the type's schema.
    pub fn add_topic(
        &mut self,
        topic: &str,
        type_name: &str,
        payload_size: usize,
    ) -> Result<TopicId, RecordingError> {
        if self.topics.iter().any(|t| t.name == topic) {
            return Err(RecordingError::DuplicateTopic {
                topic: topic.to_owned(),
            });
        }
        let id = TopicId(
            u16::try_from(self.topics.len()).map_err(|_| mcap::McapError::TooManyChannels)?,
        );
        let schema = match self.types.get(type_name) {
            Some(&(schema, registered)) if registered == payload_size => schema,
            Some(&(_, registered)) => {
                return Err(RecordingError::TypeSizeConflict {
                    type_name: type_name.to_owned(),
                    registered,
                    requested: payload_size,
                });
            }
            None => {
                let body = schema_body(type_name, payload_size);
                let schema = self
                    .mcap
                    .add_schema(type_name, SCHEMA_ENCODING, body.as_bytes())?;
                self.types
                    .insert(type_name.to_owned(), (schema, payload_size));
                schema
            }
        };
        let channel = self
            .mcap
            .add_channel(schema, topic, MESSAGE_ENCODING, &BTreeMap::new())?;
        self.topics.push(Topic {
            name: topic.to_owned(),
            channel,
            payload_size,
        });
        Ok(id)
    }

    /// Appends one message. `payload` must have the size registered for the topic's type.
    pub fn write(
        &mut self,
        topic: TopicId,
        stamp_ns: u64,
        seq: u64,
        payload: &[u8],
    ) -> Result<(), RecordingError> {
        let t = self
            .topics
            .get(usize::from(topic.0))
            .ok_or(RecordingError::UnknownTopic { id: topic.0 })?;
        if payload.len() != t.payload_size {
            return Err(RecordingError::PayloadSize {
                topic: t.name.clone(),
                expected: t.payload_size,
                actual: payload.len(),
            });
        }
        self.data.clear();
        self.data.extend_from_slice(&seq.to_le_bytes());
        self.data.extend_from_slice(payload);
        let header = MessageHeader {
            channel_id: t.channel,
            // MCAP's field is 32 bits: tools see the low half, the exact value leads the data.
            sequence: seq as u32,
            log_time: stamp_ns,
            publish_time: stamp_ns,
        };
        self.mcap.write_to_known_channel(&header, &self.data)?;
        if let Some(period) = self.chunk_period_ns {
            let first = *self.chunk_first_ns.get_or_insert(stamp_ns);
            if stamp_ns.saturating_sub(first) >= period {
                // `mcap`'s flush ends the open chunk (and flushes the sink, which the writer
                // thread does after each drain anyway).
                self.mcap.flush()?;
                self.chunk_first_ns = None;
            }
        }
        Ok(())
    }

    /// Hands everything written so far to the underlying writer and flushes it, leaving the open
    /// chunk open: the file's layout never depends on when this is called. After a crash the file
    /// reads back up to the last closed chunk.
    pub fn flush(&mut self) -> Result<(), RecordingError> {
        self.sink.flush()?;
        Ok(())
    }

    /// Closes the open chunk, writes the summary, footer and closing magic, and returns the
    /// underlying writer (flushed).
    pub fn finish(mut self) -> Result<W, RecordingError> {
        self.mcap.finish()?;
        drop(self.mcap.into_inner());
        Ok(self.sink.into_inner())
    }

    /// Each registered topic's name and payload size, in [`TopicId`] order.
    pub(super) fn topics(&self) -> impl Iterator<Item = (&str, usize)> {
        self.topics
            .iter()
            .map(|t| (t.name.as_str(), t.payload_size))
    }
}

/// The schema of a payload type: a text that says how to read the message data, since no MCAP
/// tool knows `#[repr(C)]`.
fn schema_body(type_name: &str, payload_size: usize) -> String {
    format!(
        "{type_name}: message data is seq (u64, little-endian, {SEQ_PREFIX_LEN} bytes) followed by \
         the payload, a #[repr(C)] value without padding, little-endian, {payload_size} bytes\n"
    )
}

#[cfg(test)]
mod tests {
    use std::io::Cursor;

    use super::*;

    fn writer() -> RecordingWriter<Cursor<Vec<u8>>> {
        RecordingWriter::new(Cursor::new(Vec::new())).unwrap()
    }

    #[test]
    fn a_payload_of_the_wrong_size_is_refused() {
        let mut w = writer();
        let imu = w.add_topic("imu/base", "swivel::Imu", 16).unwrap();
        let err = w.write(imu, 1, 1, &[0; 15]).unwrap_err();
        assert!(matches!(
            err,
            RecordingError::PayloadSize {
                expected: 16,
                actual: 15,
                ..
            }
        ));
    }

    #[test]
    fn a_topic_registers_once_and_a_type_has_one_size() {
        let mut w = writer();
        w.add_topic("imu/base", "swivel::Imu", 16).unwrap();
        assert!(matches!(
            w.add_topic("imu/base", "swivel::Imu", 16),
            Err(RecordingError::DuplicateTopic { .. })
        ));
        assert!(matches!(
            w.add_topic("imu/camera", "swivel::Imu", 24),
            Err(RecordingError::TypeSizeConflict {
                registered: 16,
                requested: 24,
                ..
            })
        ));
        w.add_topic("imu/camera", "swivel::Imu", 16).unwrap();
    }

    #[test]
    fn a_topic_id_of_another_writer_is_refused() {
        let mut other = writer();
        other.add_topic("a", "A", 1).unwrap();
        let foreign = other.add_topic("b", "B", 1).unwrap();
        let mut w = writer();
        w.add_topic("a", "A", 1).unwrap();
        assert!(matches!(
            w.write(foreign, 0, 0, &[0]),
            Err(RecordingError::UnknownTopic { id: 1 })
        ));
    }

    #[test]
    fn topics_of_one_type_share_one_schema() {
        let mut w = writer();
        w.add_topic("imu/base", "swivel::Imu", 16).unwrap();
        w.add_topic("imu/camera", "swivel::Imu", 16).unwrap();
        w.add_topic("scan", "swivel::Scan", 64).unwrap();
        let bytes = w.finish().unwrap().into_inner();
        let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
        assert_eq!(summary.schemas.len(), 2);
        assert_eq!(summary.channels.len(), 3);
    }
}
