//! `RecorderProducer::push`, which runs on the real-time thread, never allocates: not when it
//! queues, not when the ring is full, not when it refuses a push.

use std::io::Cursor;

use publishers::recorder::{Recorder, RecordingWriter};
use test_support::alloc::{CountingAllocator, on_this_thread};

/// Counts the allocations made by each thread (the recorder's writer thread allocates as it likes).
#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

// Named `recorder::…`, so that `cargo test recorder` selects these tests.
mod recorder {
    use super::*;

    #[test]
    fn push_never_allocates() {
        let mut w = RecordingWriter::new(Cursor::new(Vec::new())).unwrap();
        let imu = w.add_topic("imu/base", "swivel::Imu", 48).unwrap();
        let scan = w.add_topic("scan", "swivel::Scan", 2880).unwrap();
        // Small enough that a burst overflows it.
        let (mut producer, handle) = Recorder::spawn(w, 16 * 1024).unwrap();
        let imu_payload = [7u8; 48];
        let scan_payload = [9u8; 2880];

        let ((queued, refused), counts) = on_this_thread(|| {
            let mut queued = 0;
            for seq in 0..2000u64 {
                queued += u64::from(producer.push(imu, seq, seq, &imu_payload));
                if seq % 10 == 0 {
                    queued += u64::from(producer.push(scan, seq, seq, &scan_payload));
                }
            }
            (queued, producer.push(scan, 0, 0, &imu_payload))
        });

        assert_eq!(counts.allocations, 0);
        assert!(!refused);
        let stats = handle.finish().unwrap();
        assert_eq!(stats.written, queued);
        assert_eq!(stats.written + stats.dropped, 2200);
        assert!(stats.dropped > 0, "the burst should overflow a 16 KiB ring");
    }
}
