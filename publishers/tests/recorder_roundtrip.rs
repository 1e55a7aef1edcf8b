//! A recording reads back exactly as written, byte-identically for identical input, and opens in
//! the reference MCAP reader.

mod recorder_fixture;

use publishers::recorder::{
    LIBRARY, MESSAGE_ENCODING, Recording, RecordingEnd, RecordingWriter, SEQ_PREFIX_LEN,
    read_recording,
};
use recorder_fixture::{TOPICS, expected, record, register, samples, temp_path};

// Named `recorder::…`, so that `cargo test recorder` selects these tests.
mod recorder {
    use super::*;

    #[test]
    fn messages_read_back_in_order_across_many_chunks() {
        let input = samples(1000);
        let bytes = record(&input, 1024);
        let chunks = mcap::Summary::read(&bytes)
            .unwrap()
            .unwrap()
            .chunk_indexes
            .len();
        assert!(chunks > 50, "only {chunks} chunks");

        let recording = read_recording(&bytes);
        assert_eq!(recording.end, RecordingEnd::Complete);
        assert_eq!(recording.messages, expected(&input));
    }

    #[test]
    fn identical_input_gives_identical_bytes() {
        let input = samples(300);
        assert_eq!(record(&input, 2048), record(&input, 2048));
        assert_ne!(
            record(&input, 2048),
            record(&input, 4096),
            "chunk size is part of the layout"
        );
    }

    #[test]
    fn an_empty_recording_is_complete() {
        assert_eq!(
            read_recording(&record(&[], 1024)),
            Recording {
                messages: Vec::new(),
                end: RecordingEnd::Complete
            }
        );
    }

    #[test]
    fn the_reference_mcap_reader_sees_the_same_messages() {
        let input = samples(200);
        let bytes = record(&input, 1024);
        let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
        assert_eq!(summary.schemas.len(), 3);
        assert!(
            summary
                .channels
                .values()
                .all(|c| c.message_encoding == MESSAGE_ENCODING)
        );

        let messages = mcap::MessageStream::new(&bytes)
            .unwrap()
            .map(Result::unwrap)
            .collect::<Vec<_>>();
        assert_eq!(messages.len(), input.len());
        for (m, s) in messages.iter().zip(&input) {
            assert_eq!(m.channel.topic, TOPICS[s.topic].0);
            assert_eq!(m.channel.schema.as_ref().unwrap().name, TOPICS[s.topic].1);
            assert_eq!((m.log_time, m.publish_time), (s.stamp_ns, s.stamp_ns));
            assert_eq!(m.sequence, s.seq as u32);
            let (seq, payload) = m.data.split_at(SEQ_PREFIX_LEN);
            assert_eq!(seq, s.seq.to_le_bytes());
            assert_eq!(payload, s.payload);
        }
        assert!(
            bytes
                .windows(LIBRARY.len())
                .any(|w| w == LIBRARY.as_bytes())
        );
    }

    #[test]
    fn a_file_round_trips_through_create_and_open() {
        let input = samples(100);
        let path = temp_path("create-open");
        let mut w = RecordingWriter::create(&path).unwrap();
        let ids = register(&mut w);
        for s in &input {
            w.write(ids[s.topic], s.stamp_ns, s.seq, &s.payload)
                .unwrap();
        }
        w.finish().unwrap();

        let recording = Recording::open(&path).unwrap();
        assert_eq!(recording.end, RecordingEnd::Complete);
        assert_eq!(recording.messages, expected(&input));
        assert_eq!(
            std::fs::read(&path).unwrap(),
            record(&input, publishers::recorder::DEFAULT_CHUNK_SIZE)
        );
        std::fs::remove_file(&path).unwrap();

        let missing = Recording::open(&path).unwrap_err().to_string();
        assert!(missing.contains("recorder-create-open"), "{missing}");
    }
}
