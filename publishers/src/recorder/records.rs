//! Bounds-checked parsing of the MCAP records a swivel recording is made of.
//!
//! `mcap::parse_record` reads strings through binrw, which reserves a string's declared length
//! before reading it, so one damaged length byte could ask for 4 GiB. These parsers only borrow
//! from the input and fail on any length that overruns it.

/// Why a record body does not parse.
pub(super) type Parse<T> = Result<T, &'static str>;

/// Bytes of a record's opcode and length prefix.
const PREFIX_LEN: usize = 9;
/// Bytes of one message index entry: log time and offset.
const INDEX_ENTRY_LEN: usize = 16;
const OVERRUN: &str = "a field runs past the end of its record";

/// One record of an enclosing byte range (the file, or a chunk's records).
pub(super) struct Framed<'a> {
    pub opcode: u8,
    pub body: &'a [u8],
    /// Offset of the opcode in the enclosing range.
    pub start: usize,
    /// Offset just past the body.
    pub end: usize,
}

/// The record starting at `start`, or `None` if `bytes` ends before the record does.
pub(super) fn record_at(bytes: &[u8], start: usize) -> Option<Framed<'_>> {
    let mut prefix = Body(bytes.get(start..start.checked_add(PREFIX_LEN)?)?);
    let opcode = prefix.u8().ok()?;
    let len = length(prefix.u64().ok()?).ok()?;
    let body_start = start + PREFIX_LEN;
    let end = body_start.checked_add(len)?;
    Some(Framed {
        opcode,
        body: bytes.get(body_start..end)?,
        start,
        end,
    })
}

/// The Header record: profile and library, neither of which the reader needs.
pub(super) fn header(body: &[u8]) -> Parse<()> {
    let mut b = Body(body);
    b.string()?;
    b.string()?;
    b.end()
}

pub(super) struct Schema<'a> {
    pub id: u16,
    pub name: &'a str,
}

pub(super) fn schema(body: &[u8]) -> Parse<Schema<'_>> {
    let mut b = Body(body);
    let id = b.u16()?;
    let name = b.string()?;
    b.string()?; // encoding: the name is what a recording needs
    let data_len = length(b.u32()?.into())?;
    b.bytes(data_len)?;
    b.end()?;
    Ok(Schema { id, name })
}

pub(super) struct Channel<'a> {
    pub id: u16,
    pub schema_id: u16,
    pub topic: &'a str,
    pub message_encoding: &'a str,
}

pub(super) fn channel(body: &[u8]) -> Parse<Channel<'_>> {
    let mut b = Body(body);
    let id = b.u16()?;
    let schema_id = b.u16()?;
    let topic = b.string()?;
    let message_encoding = b.string()?;
    let metadata_len = length(b.u32()?.into())?;
    let mut metadata = Body(b.bytes(metadata_len)?);
    while !metadata.0.is_empty() {
        metadata.string()?;
        metadata.string()?;
    }
    b.end()?;
    Ok(Channel {
        id,
        schema_id,
        topic,
        message_encoding,
    })
}

pub(super) struct Message<'a> {
    pub channel_id: u16,
    pub log_time: u64,
    pub data: &'a [u8],
}

pub(super) fn message(body: &[u8]) -> Parse<Message<'_>> {
    let mut b = Body(body);
    let channel_id = b.u16()?;
    b.u32()?; // sequence: the exact seq is in the data
    let log_time = b.u64()?;
    b.u64()?; // publish time: equal to the log time in a swivel recording
    Ok(Message {
        channel_id,
        log_time,
        data: b.0,
    })
}

pub(super) struct Chunk<'a> {
    pub message_start_time: u64,
    pub message_end_time: u64,
    pub uncompressed_size: u64,
    pub uncompressed_crc: u32,
    pub compression: &'a str,
    pub records: &'a [u8],
    /// Offset of `records` in the chunk's body.
    pub records_offset: usize,
}

pub(super) fn chunk(body: &[u8]) -> Parse<Chunk<'_>> {
    let mut b = Body(body);
    let message_start_time = b.u64()?;
    let message_end_time = b.u64()?;
    let uncompressed_size = b.u64()?;
    let uncompressed_crc = b.u32()?;
    let compression = b.string()?;
    let compressed_size = length(b.u64()?)?;
    let records_offset = body.len() - b.0.len();
    let records = b.bytes(compressed_size)?;
    b.end()?;
    Ok(Chunk {
        message_start_time,
        message_end_time,
        uncompressed_size,
        uncompressed_crc,
        compression,
        records,
        records_offset,
    })
}

pub(super) struct MessageIndex {
    pub channel_id: u16,
    /// (log time, offset of the message record in the chunk's records), as written.
    pub entries: Vec<(u64, u64)>,
}

pub(super) fn message_index(body: &[u8]) -> Parse<MessageIndex> {
    let mut b = Body(body);
    let channel_id = b.u16()?;
    let entries_len = length(b.u32()?.into())?;
    let raw = b.bytes(entries_len)?;
    b.end()?;
    if entries_len % INDEX_ENTRY_LEN != 0 {
        return Err("message index entries are not 16 bytes each");
    }
    let entries = raw
        .chunks_exact(INDEX_ENTRY_LEN)
        .map(|e| {
            let word = |i: usize| {
                u64::from_le_bytes(e[i..i + 8].try_into().expect("an entry is 16 bytes"))
            };
            (word(0), word(8))
        })
        .collect();
    Ok(MessageIndex {
        channel_id,
        entries,
    })
}

/// The Data End record: the CRC of every byte before it.
pub(super) fn data_end(body: &[u8]) -> Parse<u32> {
    let mut b = Body(body);
    let data_section_crc = b.u32()?;
    b.end()?;
    Ok(data_section_crc)
}

/// The Footer record: the CRC of the summary section and the footer up to the CRC itself.
pub(super) fn footer(body: &[u8]) -> Parse<u32> {
    let mut b = Body(body);
    b.u64()?; // summary start: the reader finds the summary by walking
    b.u64()?; // summary offset start: likewise
    let summary_crc = b.u32()?;
    b.end()?;
    Ok(summary_crc)
}

fn length(declared: u64) -> Parse<usize> {
    usize::try_from(declared).map_err(|_| OVERRUN)
}

/// The unread rest of a record body.
struct Body<'a>(&'a [u8]);

impl<'a> Body<'a> {
    fn bytes(&mut self, n: usize) -> Parse<&'a [u8]> {
        if n > self.0.len() {
            return Err(OVERRUN);
        }
        let (head, tail) = self.0.split_at(n);
        self.0 = tail;
        Ok(head)
    }

    fn array<const N: usize>(&mut self) -> Parse<[u8; N]> {
        let (head, tail) = self.0.split_first_chunk::<N>().ok_or(OVERRUN)?;
        self.0 = tail;
        Ok(*head)
    }

    fn u8(&mut self) -> Parse<u8> {
        self.array().map(u8::from_le_bytes)
    }

    fn u16(&mut self) -> Parse<u16> {
        self.array().map(u16::from_le_bytes)
    }

    fn u32(&mut self) -> Parse<u32> {
        self.array().map(u32::from_le_bytes)
    }

    fn u64(&mut self) -> Parse<u64> {
        self.array().map(u64::from_le_bytes)
    }

    fn string(&mut self) -> Parse<&'a str> {
        let len = length(self.u32()?.into())?;
        std::str::from_utf8(self.bytes(len)?).map_err(|_| "a string is not UTF-8")
    }

    fn end(self) -> Parse<()> {
        if self.0.is_empty() {
            Ok(())
        } else {
            Err("a record has bytes after its last field")
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_huge_declared_length_is_an_error_not_an_allocation() {
        // A Header whose profile claims u32::MAX bytes.
        let mut body = u32::MAX.to_le_bytes().to_vec();
        body.extend_from_slice(b"short");
        assert_eq!(header(&body), Err(OVERRUN));
        // A record whose length claims u64::MAX bytes.
        let mut file = vec![0x06];
        file.extend_from_slice(&u64::MAX.to_le_bytes());
        assert!(record_at(&file, 0).is_none());
    }

    #[test]
    fn a_record_is_framed_by_its_length() {
        let mut bytes = vec![0xAA, 0x0F, 4, 0, 0, 0, 0, 0, 0, 0, 1, 2, 3, 4, 0xBB];
        let framed = record_at(&bytes, 1).unwrap();
        assert_eq!(
            (framed.opcode, framed.body, framed.end),
            (0x0F, &[1, 2, 3, 4][..], 14)
        );
        assert_eq!(data_end(framed.body), Ok(0x0403_0201));
        bytes.truncate(13);
        assert!(record_at(&bytes, 1).is_none());
    }

    #[test]
    fn malformed_bodies_are_errors() {
        assert!(data_end(&[1, 2, 3, 4, 5]).is_err());
        let mut index = vec![1, 0, 15, 0, 0, 0];
        index.extend([0; 15]);
        assert!(message_index(&index).is_err());
        index[2] = 16;
        index.push(0);
        index[6] = 7; // log time 7
        index[14] = 3; // offset 3
        assert_eq!(message_index(&index).map(|i| i.entries), Ok(vec![(7, 3)]));
    }
}
