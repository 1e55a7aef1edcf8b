//! A cut, damaged or crashed recording reads back as a prefix of what was written, ends in a typed
//! `Truncated` or `Corrupt`, and never panics.

mod recorder_fixture;

use std::fs::File;
use std::io::BufWriter;
use std::ops::Range;

use publishers::recorder::{
    RecordedMessage, RecordingEnd, RecordingOptions, RecordingWriter, read_recording,
};
use recorder_fixture::{Sample, expected, record, register, samples, temp_path};

/// A chunk of a finished recording, located by the reference MCAP reader.
struct Chunk {
    record: Range<usize>,
    messages: usize,
}

fn chunks(bytes: &[u8]) -> Vec<Chunk> {
    let summary = mcap::Summary::read(bytes).unwrap().unwrap();
    summary
        .chunk_indexes
        .iter()
        .map(|index| {
            let start = index.chunk_start_offset as usize;
            Chunk {
                record: start..start + index.chunk_length as usize,
                messages: summary.stream_chunk(bytes, index).unwrap().count(),
            }
        })
        .collect()
}

/// Messages in the chunks that end at or before `offset`.
fn messages_before(chunks: &[Chunk], offset: usize) -> usize {
    chunks
        .iter()
        .take_while(|c| c.record.end <= offset)
        .map(|c| c.messages)
        .sum()
}

fn at_byte(end: &RecordingEnd) -> usize {
    match end {
        RecordingEnd::Truncated { at_byte } | RecordingEnd::Corrupt { at_byte, .. } => {
            *at_byte as usize
        }
        RecordingEnd::Complete => panic!("a damaged recording reads as complete"),
    }
}

/// Reads `bytes` cut to `cut` bytes and checks it against the whole recording.
fn check_cut(bytes: &[u8], chunks: &[Chunk], all: &[RecordedMessage], cut: usize) {
    let recording = read_recording(&bytes[..cut]);
    let complete = messages_before(chunks, cut);
    assert_eq!(recording.messages, all[..complete], "cut at {cut}");
    if cut == bytes.len() {
        assert_eq!(recording.end, RecordingEnd::Complete);
        return;
    }
    let RecordingEnd::Truncated { at_byte } = recording.end else {
        panic!("cut at {cut}: {:?}", recording.end);
    };
    assert!(
        at_byte as usize <= cut,
        "cut at {cut}, truncated at {at_byte}"
    );
    if let Some(open) = chunks.iter().find(|c| c.record.contains(&cut)) {
        assert_eq!(at_byte as usize, open.record.start, "cut at {cut}");
    }
}

// Named `recorder::…`, so that `cargo test recorder` selects these tests.
mod recorder {
    use super::*;

    #[test]
    fn a_cut_anywhere_reads_the_complete_chunks_before_it() {
        let input = samples(60);
        let bytes = record(&input, 512);
        let chunks = chunks(&bytes);
        assert!(chunks.len() > 10);
        let all = expected(&input);
        for cut in 0..=bytes.len() {
            check_cut(&bytes, &chunks, &all, cut);
        }
    }

    #[test]
    fn cuts_at_pseudo_random_offsets_of_a_large_recording() {
        let input = samples(3000);
        let bytes = record(&input, 8192);
        let chunks = chunks(&bytes);
        let all = expected(&input);
        // SplitMix64, fixed seed: the same 45 offsets every run.
        let mut state = 0x5157_1BE1_u64;
        let mut next = || {
            state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = state;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^ (z >> 31)
        };
        let len = bytes.len();
        let mut cuts = vec![0, 1, 7, 8, len - 1];
        cuts.extend((0..45).map(|_| (next() % len as u64) as usize));
        for cut in cuts {
            check_cut(&bytes, &chunks, &all, cut);
        }
    }

    #[test]
    fn a_flipped_byte_anywhere_yields_a_prefix_and_never_reads_complete() {
        let input = samples(60);
        let bytes = record(&input, 512);
        let chunks = chunks(&bytes);
        let all = expected(&input);
        for offset in 0..bytes.len() {
            for mask in [0xFF, 0x01] {
                let mut damaged = bytes.clone();
                damaged[offset] ^= mask;
                let recording = read_recording(&damaged);
                let at = at_byte(&recording.end);
                match chunks.iter().find(|c| c.record.contains(&offset)) {
                    // Inside a chunk (framing, header or records): the chunk and all after it are lost.
                    Some(hit) => {
                        let before = messages_before(&chunks, hit.record.start);
                        assert_eq!(recording.messages, all[..before], "flip at {offset}");
                        assert_eq!(at, hit.record.start, "flip at {offset}");
                    }
                    None => {
                        let n = recording.messages.len();
                        assert_eq!(recording.messages, all[..n], "flip at {offset}");
                    }
                }
            }
        }
    }

    #[test]
    fn a_flipped_byte_in_a_chunk_is_reported_as_corrupt_there() {
        let input = samples(200);
        let bytes = record(&input, 1024);
        let chunks = chunks(&bytes);
        let all = expected(&input);
        for hit in chunks.iter().step_by(3) {
            // Past the 9 bytes of opcode and length, every byte is covered by a check.
            for offset in [
                hit.record.start + 9,
                hit.record.start + 40,
                hit.record.end - 1,
            ] {
                let mut damaged = bytes.clone();
                damaged[offset] ^= 0x20;
                let recording = read_recording(&damaged);
                let before = messages_before(&chunks, hit.record.start);
                assert_eq!(recording.messages, all[..before], "flip at {offset}");
                assert!(
                    matches!(recording.end, RecordingEnd::Corrupt { at_byte, .. } if at_byte as usize == hit.record.start),
                    "flip at {offset}: {:?}",
                    recording.end
                );
            }
        }
    }

    #[test]
    fn a_chunk_edited_with_its_crc_zeroed_is_corrupt_there() {
        // MCAP lets 0 mean "no CRC"; swivel always writes one, so an edited chunk whose CRC was
        // set to 0 must not pass (issue 18 item 9).
        let input = samples(200);
        let bytes = record(&input, 1024);
        let chunks = chunks(&bytes);
        let all = expected(&input);
        for hit in chunks.iter().step_by(3) {
            let mut damaged = bytes.clone();
            damaged[hit.record.end - 1] ^= 0x20;
            // opcode 1, length 8, start time 8, end time 8, uncompressed size 8, then the CRC.
            let crc = hit.record.start + 33;
            damaged[crc..crc + 4].fill(0);
            let recording = read_recording(&damaged);
            let before = messages_before(&chunks, hit.record.start);
            assert_eq!(recording.messages, all[..before]);
            assert!(
                matches!(recording.end, RecordingEnd::Corrupt { at_byte, .. } if at_byte as usize == hit.record.start),
                "{:?}",
                recording.end
            );
        }
    }

    #[test]
    fn a_chunk_whose_damaged_opcode_passes_for_a_message_index_is_not_skipped() {
        let input = samples(1000);
        let mut bytes = record(&input, 1024);
        let chunks = chunks(&bytes);
        // A Message Index body is channel (u16), entries length (u32), 16-byte entries. Make chunk k
        // parse as one: opcode 0x07, and bytes 2..6 of its body (inside its start time) set to the
        // body length less 6, which must be a multiple of 16.
        let (k, hit) = chunks
            .iter()
            .enumerate()
            .skip(1)
            .find(|(_, c)| (c.record.len() - 9 - 6) % 16 == 0)
            .expect("some chunk has a suitable length");
        let body = hit.record.start + 9;
        bytes[hit.record.start] = 0x07;
        let entries_len = (hit.record.len() - 9 - 6) as u32;
        bytes[body + 2..body + 6].copy_from_slice(&entries_len.to_le_bytes());

        let recording = read_recording(&bytes);
        let before: usize = chunks[..k].iter().map(|c| c.messages).sum();
        assert_eq!(recording.messages, expected(&input)[..before]);
        assert!(
            matches!(recording.end, RecordingEnd::Corrupt { at_byte, .. } if at_byte as usize == hit.record.start),
            "{:?}",
            recording.end
        );
    }

    /// Writes `input` to a file with `options` and flushes it: what the disk holds if the
    /// process dies then, and the file once finished.
    fn crash_after_flush(
        label: &str,
        options: RecordingOptions,
        input: &[Sample],
    ) -> (Vec<u8>, Vec<u8>) {
        let path = temp_path(label);
        let file = BufWriter::new(File::create(&path).unwrap());
        let mut w = RecordingWriter::with_options(file, options).unwrap();
        let ids = register(&mut w);
        for s in input {
            w.write(ids[s.topic], s.stamp_ns, s.seq, &s.payload)
                .unwrap();
        }
        w.flush().unwrap();
        let crashed = std::fs::read(&path).unwrap();
        w.finish().unwrap();
        let finished = std::fs::read(&path).unwrap();
        std::fs::remove_file(&path).unwrap();
        (crashed, finished)
    }

    #[test]
    fn a_crash_after_flush_keeps_every_closed_chunk() {
        let input = samples(200);
        let options = RecordingOptions {
            chunk_size: 1024,
            chunk_period_ns: None,
        };
        let (crashed, finished) = crash_after_flush("crash", options, &input);

        let chunks = chunks(&finished);
        let open = chunks.last().unwrap();
        // The open chunk's records were flushed too; only its header is not written yet.
        assert_eq!(crashed.len(), open.record.end);
        assert_eq!(crashed[..open.record.start], finished[..open.record.start]);

        let recording = read_recording(&crashed);
        let closed = input.len() - open.messages;
        assert_eq!(recording.messages, expected(&input)[..closed]);
        assert_eq!(
            recording.end,
            RecordingEnd::Truncated {
                at_byte: open.record.start as u64
            }
        );
    }

    /// Issue 18 item 8: the chunk period bounds a crash's loss in stamps, whatever the size.
    #[test]
    fn a_crash_loses_at_most_one_chunk_period_of_stamps() {
        // 1 ms apart, 3000 messages: 3 s of stamps, about 500 kB, in one chunk by size alone.
        let input = samples(3000);
        let period = 250_000_000;
        let options = RecordingOptions {
            chunk_size: u64::MAX,
            chunk_period_ns: Some(period),
        };
        let (crashed, finished) = crash_after_flush("crash-period", options, &input);

        let recovered = read_recording(&crashed).messages;
        let last_written = input.last().unwrap().stamp_ns;
        let last_recovered = recovered.last().unwrap().stamp_ns;
        assert_eq!(recovered, expected(&input)[..recovered.len()]);
        assert!(
            last_written - last_recovered < period,
            "lost {} ns of stamps",
            last_written - last_recovered
        );
        // Every chunk spans less than one period plus one message.
        let summary = mcap::Summary::read(&finished).unwrap().unwrap();
        assert!(
            summary.chunk_indexes.len() >= 12,
            "{}",
            summary.chunk_indexes.len()
        );
        for c in &summary.chunk_indexes {
            assert!(c.message_end_time - c.message_start_time <= period, "{c:?}");
        }
    }

    #[test]
    fn garbage_is_corrupt_at_byte_zero() {
        let recording = read_recording(b"not an MCAP file at all");
        assert!(recording.messages.is_empty());
        assert!(matches!(
            recording.end,
            RecordingEnd::Corrupt { at_byte: 0, .. }
        ));
    }
}
