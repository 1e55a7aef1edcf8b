//! The threaded recorder: pushes from the real-time thread reach the file in order, a full ring
//! drops instead of blocking, idle time is used to flush, and the bytes match the plain writer's.

mod recorder_fixture;

use std::fs::File;
use std::io::BufWriter;
use std::path::Path;
use std::thread;
use std::time::{Duration, Instant};

use publishers::recorder::{
    Recorder, RecorderStats, RecordingEnd, RecordingError, RecordingOptions, RecordingWriter,
    TopicId, read_recording,
};
use recorder_fixture::{Sample, TOPICS, expected, record, register, samples, temp_path};

const CHUNK: u64 = 1024;
/// The ring's per-message frame header, documented on `Recorder::spawn`.
const FRAME_HEADER: usize = 32;

fn file_writer(path: &Path) -> (RecordingWriter<BufWriter<File>>, Vec<TopicId>) {
    let file = BufWriter::new(File::create(path).unwrap());
    let options = RecordingOptions {
        chunk_size: CHUNK,
        chunk_period_ns: None,
    };
    let mut w = RecordingWriter::with_options(file, options).unwrap();
    let ids = register(&mut w);
    (w, ids)
}

/// Waits (up to a generous bound, so as not to hang) until `done` holds.
fn wait_for(what: &str, mut done: impl FnMut() -> bool) {
    let deadline = Instant::now() + Duration::from_secs(20);
    while !done() {
        assert!(Instant::now() < deadline, "timed out waiting for {what}");
        thread::sleep(Duration::from_millis(5));
    }
}

// Named `recorder::…`, so that `cargo test recorder` selects these tests.
mod recorder {
    use super::*;

    #[test]
    fn pushes_from_another_thread_are_all_written_with_the_plain_writers_bytes() {
        let input = samples(2000);
        let path = temp_path("thread-all");
        let (w, ids) = file_writer(&path);
        let (mut producer, handle) = Recorder::spawn(w, 1 << 20).unwrap();
        let pusher = thread::spawn(move || {
            for s in &input {
                assert!(producer.push(ids[s.topic], s.stamp_ns, s.seq, &s.payload));
            }
            (producer, input)
        });
        let (producer, input) = pusher.join().unwrap();
        let stats = handle.finish().unwrap();
        drop(producer);

        let bytes = std::fs::read(&path).unwrap();
        std::fs::remove_file(&path).unwrap();
        assert_eq!(
            stats,
            RecorderStats {
                written: input.len() as u64,
                dropped: 0,
                rejected: 0,
                bytes: bytes.len() as u64,
            }
        );
        let recording = read_recording(&bytes);
        assert_eq!(recording.end, RecordingEnd::Complete);
        assert_eq!(recording.messages, expected(&input));
        assert_eq!(bytes, record(&input, CHUNK));
    }

    #[test]
    fn a_full_ring_drops_without_blocking_and_counts_every_message() {
        let input = samples(500);
        let path = temp_path("thread-drops");
        let (w, ids) = file_writer(&path);
        let largest = TOPICS.iter().map(|t| t.2).max().unwrap();
        let (mut producer, handle) = Recorder::spawn(w, FRAME_HEADER + largest).unwrap();
        let queued: Vec<bool> = input
            .iter()
            .map(|s| producer.push(ids[s.topic], s.stamp_ns, s.seq, &s.payload))
            .collect();
        let lost = queued.iter().filter(|&&q| !q).count() as u64;
        assert!(lost > 0, "a one-frame ring took a burst of {}", input.len());
        assert_eq!(producer.dropped(), lost);
        let stats = handle.finish().unwrap();
        assert_eq!(stats.dropped, lost);
        assert_eq!(stats.written + stats.dropped, input.len() as u64);

        let recording = read_recording(&std::fs::read(&path).unwrap());
        std::fs::remove_file(&path).unwrap();
        let kept: Vec<Sample> = input
            .into_iter()
            .zip(queued)
            .filter_map(|(s, q)| q.then_some(s))
            .collect();
        assert_eq!(recording.end, RecordingEnd::Complete);
        assert_eq!(recording.messages, expected(&kept));
    }

    #[test]
    fn a_ring_that_cannot_hold_the_largest_frame_is_refused() {
        let path = temp_path("thread-small-ring");
        let (w, _) = file_writer(&path);
        let largest = TOPICS.iter().map(|t| t.2).max().unwrap();
        let err = Recorder::spawn(w, FRAME_HEADER + largest - 1)
            .err()
            .unwrap();
        assert!(matches!(err, RecordingError::RingTooSmall { ref topic, .. } if topic == "scan"));
        std::fs::remove_file(&path).unwrap();
    }

    #[test]
    fn a_malformed_push_is_rejected_not_dropped() {
        let path = temp_path("thread-rejected");
        let (w, ids) = file_writer(&path);
        let (mut producer, handle) = Recorder::spawn(w, 1 << 16).unwrap();
        assert!(!producer.push(ids[0], 1, 1, &[0; 3]));
        assert_eq!((producer.rejected(), producer.dropped()), (1, 0));
        let stats = handle.finish().unwrap();
        assert_eq!((stats.written, stats.dropped, stats.rejected), (0, 0, 1));
        std::fs::remove_file(&path).unwrap();
    }

    #[test]
    fn the_writer_thread_flushes_when_idle_without_closing_the_chunk() {
        let input = samples(300);
        // What the plain writer leaves on disk after writing and flushing the same input.
        let plain_path = temp_path("thread-idle-plain");
        let (mut plain, ids) = file_writer(&plain_path);
        for s in &input {
            plain
                .write(ids[s.topic], s.stamp_ns, s.seq, &s.payload)
                .unwrap();
        }
        plain.flush().unwrap();
        let flushed = std::fs::read(&plain_path).unwrap();
        drop(plain);
        std::fs::remove_file(&plain_path).unwrap();

        let path = temp_path("thread-idle");
        let (w, ids) = file_writer(&path);
        let (mut producer, handle) = Recorder::spawn(w, 1 << 20).unwrap();
        for s in &input {
            assert!(producer.push(ids[s.topic], s.stamp_ns, s.seq, &s.payload));
        }
        wait_for("the flushed prefix on disk", || {
            std::fs::read(&path).unwrap() == flushed
        });
        let on_disk = read_recording(&flushed);
        assert!(matches!(on_disk.end, RecordingEnd::Truncated { .. }));
        assert!(!on_disk.messages.is_empty());
        handle.finish().unwrap();
        std::fs::remove_file(&path).unwrap();
    }

    #[test]
    fn dropping_the_producer_finishes_the_recording() {
        let input = samples(100);
        let path = temp_path("thread-producer-drop");
        let (w, ids) = file_writer(&path);
        let (mut producer, handle) = Recorder::spawn(w, 1 << 20).unwrap();
        for s in &input {
            assert!(producer.push(ids[s.topic], s.stamp_ns, s.seq, &s.payload));
        }
        drop(producer);
        wait_for("a complete recording", || {
            read_recording(&std::fs::read(&path).unwrap()).end == RecordingEnd::Complete
        });
        let recording = read_recording(&std::fs::read(&path).unwrap());
        assert_eq!(recording.messages, expected(&input));
        assert_eq!(handle.finish().unwrap().written, input.len() as u64);
        std::fs::remove_file(&path).unwrap();
    }
}
