//! `RecorderProducer::push`, which runs on the real-time thread, never allocates: not when it
//! queues, not when the ring is full, not when it refuses a push.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::io::Cursor;
use std::sync::atomic::{AtomicUsize, Ordering};

use publishers::recorder::{Recorder, RecordingWriter};

/// Counts the allocations made by threads that opted in.
struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    static COUNTED: Cell<bool> = const { Cell::new(false) };
}

// SAFETY: forwards every call to the system allocator unchanged.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTED.try_with(Cell::get).unwrap_or(false) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        // SAFETY: the caller upholds `alloc`'s contract.
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: the caller upholds `dealloc`'s contract.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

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

        COUNTED.with(|c| c.set(true));
        let mut queued = 0;
        for seq in 0..2000u64 {
            queued += u64::from(producer.push(imu, seq, seq, &imu_payload));
            if seq % 10 == 0 {
                queued += u64::from(producer.push(scan, seq, seq, &scan_payload));
            }
        }
        let refused = producer.push(scan, 0, 0, &imu_payload);
        COUNTED.with(|c| c.set(false));

        assert_eq!(ALLOCATIONS.load(Ordering::Relaxed), 0);
        assert!(!refused);
        let stats = handle.finish().unwrap();
        assert_eq!(stats.written, queued);
        assert_eq!(stats.written + stats.dropped, 2200);
        assert!(stats.dropped > 0, "the burst should overflow a 16 KiB ring");
    }
}
