//! Reads a recording back: every message up to the first damage, then how the file ends.
//!
//! The reader walks the top-level records itself, so that it knows byte offsets, and accepts only
//! the layout the writer produces: magic, Header, chunks each followed by its message indexes,
//! Data End, summary, Footer, magic. Messages are taken a whole chunk at a time, and only from a
//! chunk whose CRC and header agree with its records, so a damaged file still yields a prefix of
//! what was written; the data-section and summary CRCs then vouch for every other byte.

use std::collections::BTreeMap;
use std::io::Read;
use std::path::Path;

use mcap::MAGIC;
use mcap::records::op;

use super::records::{self, Framed, record_at};
use super::{MESSAGE_ENCODING, RecordingError};
use crate::regular_file::open_regular;

/// One message as it was written.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RecordedMessage {
    pub topic: String,
    pub type_name: String,
    pub stamp_ns: u64,
    pub seq: u64,
    pub payload: Vec<u8>,
}

/// How a recording ends.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum RecordingEnd {
    /// Footer and closing magic are in place and every CRC matches.
    Complete,
    /// The file stops before the record (or closing magic) at `at_byte` is complete: what a crash
    /// or an interrupted copy leaves.
    Truncated { at_byte: u64 },
    /// The bytes of the record at `at_byte` are not what the writer wrote.
    Corrupt { at_byte: u64, reason: String },
}

/// The messages of a recording up to its end or first damage.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Recording {
    pub messages: Vec<RecordedMessage>,
    pub end: RecordingEnd,
}

/// Largest recording [`Recording::open`] reads, 4 GiB; it holds the whole file in memory. A
/// 600 s run writes about 90 MB of `control.mcap` and 160 MB of `sim.mcap`, so this leaves room
/// for runs of hours, while a file far larger than any run writes is refused before a byte of it
/// is read or a buffer for it allocated.
pub const MAX_RECORDING_BYTES: u64 = 4 << 30;

impl Recording {
    /// Reads the recording at `path`, which must be a regular file (not a device, FIFO or
    /// directory) of at most [`MAX_RECORDING_BYTES`]. Its magic is checked before the rest is
    /// read, so a file that is not a recording costs 8 bytes of reading whatever its size.
    pub fn open(path: impl AsRef<Path>) -> Result<Self, RecordingError> {
        let path = path.as_ref();
        let open = |source| RecordingError::Open {
            path: path.to_path_buf(),
            source,
        };
        let file = open_regular(path).map_err(open)?;
        let len = file.metadata().map_err(open)?.len();
        let too_large = |len| RecordingError::TooLarge {
            path: path.to_path_buf(),
            len,
            limit: MAX_RECORDING_BYTES,
        };
        if len > MAX_RECORDING_BYTES {
            return Err(too_large(len));
        }
        let mut file = file.take(MAX_RECORDING_BYTES + 1);
        let mut bytes = Vec::new();
        (&mut file)
            .take(MAGIC.len() as u64)
            .read_to_end(&mut bytes)
            .map_err(open)?;
        if bytes != MAGIC {
            // Bad magic, or a file no longer than the magic: the whole walk is over these bytes.
            return Ok(read_recording(&bytes));
        }
        // The rest, as long as the file said it was; more if it grew since, up to the limit.
        bytes.reserve_exact(len.saturating_sub(MAGIC.len() as u64) as usize);
        file.read_to_end(&mut bytes).map_err(open)?;
        if bytes.len() as u64 > MAX_RECORDING_BYTES {
            return Err(too_large(bytes.len() as u64));
        }
        Ok(read_recording(&bytes))
    }
}

/// Reads a recording from its bytes. Never panics, and never allocates on the word of a length
/// field: every length is checked against the bytes present first.
#[must_use]
pub fn read_recording(bytes: &[u8]) -> Recording {
    let mut walk = Walk::default();
    let end = match walk.file(bytes) {
        Ok(()) => RecordingEnd::Complete,
        Err(end) => end,
    };
    Recording {
        messages: walk.messages,
        end,
    }
}

/// A step of the walk, or the end it ran into.
type Walked<T> = Result<T, RecordingEnd>;

fn truncated(at: usize) -> RecordingEnd {
    RecordingEnd::Truncated { at_byte: at as u64 }
}

fn corrupt(at: usize, reason: impl Into<String>) -> RecordingEnd {
    RecordingEnd::Corrupt {
        at_byte: at as u64,
        reason: reason.into(),
    }
}

struct Channel<'a> {
    topic: &'a str,
    type_name: &'a str,
}

#[derive(Default)]
struct Walk<'a> {
    schemas: BTreeMap<u16, &'a str>,
    channels: BTreeMap<u16, Channel<'a>>,
    messages: Vec<RecordedMessage>,
}

impl<'a> Walk<'a> {
    fn file(&mut self, bytes: &'a [u8]) -> Walked<()> {
        let mut pos = magic(bytes, 0)?;
        let header = record_at(bytes, pos).ok_or_else(|| truncated(pos))?;
        if header.opcode != op::HEADER {
            return Err(corrupt(pos, "the first record is not a Header"));
        }
        records::header(header.body).map_err(|r| corrupt(pos, format!("bad Header: {r}")))?;
        pos = header.end;
        // Each message's time and offset per channel of the last chunk, for the indexes that follow it: checking
        // them keeps a chunk whose opcode was damaged from passing as an index and being skipped.
        let mut unindexed = BTreeMap::new();
        loop {
            let record = record_at(bytes, pos).ok_or_else(|| truncated(pos))?;
            match record.opcode {
                op::CHUNK => unindexed = self.chunk(&record)?,
                op::MESSAGE_INDEX => check_index(&record, &mut unindexed)?,
                op::DATA_END => {
                    check_data_end(bytes, &record)?;
                    return summary(bytes, record.end);
                }
                other => {
                    return Err(corrupt(
                        pos,
                        format!("unexpected record 0x{other:02x} in the data section"),
                    ));
                }
            }
            pos = record.end;
        }
    }

    /// Checks one chunk and takes its records; returns, per channel, each message's log time
    /// and offset in the chunk (what its message index must say).
    fn chunk(&mut self, record: &Framed<'a>) -> Walked<BTreeMap<u16, Vec<(u64, u64)>>> {
        let at = record.start;
        let chunk =
            records::chunk(record.body).map_err(|r| corrupt(at, format!("bad Chunk: {r}")))?;
        if !chunk.compression.is_empty() {
            return Err(corrupt(
                at,
                format!("chunk compressed with `{}`", chunk.compression),
            ));
        }
        if chunk.uncompressed_size != chunk.records.len() as u64 {
            return Err(corrupt(at, "chunk sizes disagree"));
        }
        // MCAP lets 0 mean "no CRC", but swivel's writer always computes every CRC: a 0 is taken
        // at its word, so zeroing the CRC of an edited chunk does not pass it (a chunk whose
        // CRC really is 0 still does).
        if crc32fast::hash(chunk.records) != chunk.uncompressed_crc {
            return Err(corrupt(at, "chunk CRC mismatch"));
        }
        let base = record.end - record.body.len() + chunk.records_offset;
        let mut messages = Vec::new();
        let mut counts = BTreeMap::new();
        let mut pos = 0;
        while pos < chunk.records.len() {
            let inner = record_at(chunk.records, pos)
                .ok_or_else(|| corrupt(base + pos, "a record overruns its chunk"))?;
            let taken = match inner.opcode {
                op::SCHEMA => self.schema(inner.body),
                op::CHANNEL => self.channel(inner.body),
                op::MESSAGE => self.message(inner.body).map(|(channel, message)| {
                    counts
                        .entry(channel)
                        .or_insert_with(Vec::new)
                        .push((message.stamp_ns, pos as u64));
                    messages.push(message);
                }),
                other => Err(format!("unexpected record 0x{other:02x} in a chunk")),
            };
            taken.map_err(|reason| corrupt(base + pos, reason))?;
            pos = inner.end;
        }
        let stamps = messages.iter().map(|m: &RecordedMessage| m.stamp_ns);
        let range = stamps.clone().min().zip(stamps.max()).unwrap_or((0, 0));
        if (chunk.message_start_time, chunk.message_end_time) != range {
            return Err(corrupt(at, "chunk time range disagrees with its messages"));
        }
        self.messages.append(&mut messages);
        Ok(counts)
    }

    fn schema(&mut self, body: &'a [u8]) -> Result<(), String> {
        let schema = records::schema(body).map_err(|r| format!("bad Schema: {r}"))?;
        if schema.id == 0 {
            return Err("schema id 0 is reserved".into());
        }
        self.schemas.insert(schema.id, schema.name);
        Ok(())
    }

    fn channel(&mut self, body: &'a [u8]) -> Result<(), String> {
        let channel = records::channel(body).map_err(|r| format!("bad Channel: {r}"))?;
        if channel.message_encoding != MESSAGE_ENCODING {
            return Err(format!(
                "channel `{}` has message encoding `{}`, not `{MESSAGE_ENCODING}`",
                channel.topic, channel.message_encoding
            ));
        }
        let type_name = self.schemas.get(&channel.schema_id).ok_or_else(|| {
            format!(
                "channel `{}` refers to unknown schema {}",
                channel.topic, channel.schema_id
            )
        })?;
        self.channels.insert(
            channel.id,
            Channel {
                topic: channel.topic,
                type_name,
            },
        );
        Ok(())
    }

    fn message(&self, body: &[u8]) -> Result<(u16, RecordedMessage), String> {
        let message = records::message(body).map_err(|r| format!("bad Message: {r}"))?;
        let channel = self
            .channels
            .get(&message.channel_id)
            .ok_or_else(|| format!("message on unknown channel {}", message.channel_id))?;
        let (seq, payload) = message
            .data
            .split_first_chunk()
            .ok_or("message data is shorter than its seq")?;
        let recorded = RecordedMessage {
            topic: channel.topic.to_owned(),
            type_name: channel.type_name.to_owned(),
            stamp_ns: message.log_time,
            seq: u64::from_le_bytes(*seq),
            payload: payload.to_vec(),
        };
        Ok((message.channel_id, recorded))
    }
}

fn check_index(record: &Framed<'_>, unindexed: &mut BTreeMap<u16, Vec<(u64, u64)>>) -> Walked<()> {
    let mut index = records::message_index(record.body)
        .map_err(|r| corrupt(record.start, format!("bad Message Index: {r}")))?;
    // Entry for entry, in either order (a writer may sort them by time): a message index has no
    // CRC of its own, so a byte flipped in it is found here, not only by the data section's CRC.
    index.entries.sort_unstable();
    let chunk = unindexed.remove(&index.channel_id).map(|mut e| {
        e.sort_unstable();
        e
    });
    if chunk.as_ref() != Some(&index.entries) {
        return Err(corrupt(
            record.start,
            "message index does not match the chunk before it",
        ));
    }
    Ok(())
}

fn check_data_end(bytes: &[u8], record: &Framed<'_>) -> Walked<()> {
    let crc = records::data_end(record.body)
        .map_err(|r| corrupt(record.start, format!("bad Data End: {r}")))?;
    // As the chunks': swivel always writes the CRC, so 0 is not "none".
    if crc32fast::hash(&bytes[..record.start]) != crc {
        return Err(corrupt(record.start, "data section CRC mismatch"));
    }
    Ok(())
}

/// Walks the summary, which starts at `start`, to the footer and the closing magic.
fn summary(bytes: &[u8], start: usize) -> Walked<()> {
    let mut pos = start;
    loop {
        let record = record_at(bytes, pos).ok_or_else(|| truncated(pos))?;
        if record.opcode == op::FOOTER {
            let crc = records::footer(record.body)
                .map_err(|r| corrupt(pos, format!("bad Footer: {r}")))?;
            // The CRC covers the summary and the footer up to the CRC, its last 4 bytes.
            if crc32fast::hash(&bytes[start..record.end - 4]) != crc {
                return Err(corrupt(pos, "summary CRC mismatch"));
            }
            let end = magic(bytes, record.end)?;
            if end != bytes.len() {
                return Err(corrupt(end, "bytes after the closing magic"));
            }
            return Ok(());
        }
        // Summary records repeat what the data section said; the footer's CRC vouches for them.
        pos = record.end;
    }
}

/// Checks the magic at `at` and returns the offset after it.
fn magic(bytes: &[u8], at: usize) -> Walked<usize> {
    let rest = &bytes[at..];
    if rest.starts_with(MAGIC) {
        Ok(at + MAGIC.len())
    } else if MAGIC.starts_with(rest) {
        Err(truncated(at))
    } else {
        Err(corrupt(at, "bad magic"))
    }
}
