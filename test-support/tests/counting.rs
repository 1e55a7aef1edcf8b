//! The counting allocator counts what it should: each thread's own calls, none while uncounted,
//! and every thread's in a process-wide count.

use std::hint::black_box;

use test_support::alloc::{CountingAllocator, Counts, in_process, on_this_thread, uncounted};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

#[test]
fn a_box_is_one_allocation_and_one_free_on_this_thread() {
    let ((), counts) = on_this_thread(|| drop(black_box(Box::new(7u64))));
    assert_eq!(
        counts,
        Counts {
            allocations: 1,
            frees: 1
        }
    );
    assert_eq!(counts.calls(), 2);
}

#[test]
fn growing_a_vector_counts_its_reallocation() {
    let mut v: Vec<u8> = black_box(Vec::with_capacity(1));
    let ((), counts) = on_this_thread(|| v.extend_from_slice(black_box(&[1; 64])));
    assert_eq!(counts.allocations, 1, "{counts:?}");
    let ((), counts) = on_this_thread(|| drop(black_box(vec![0u8; 32])));
    assert_eq!(counts.allocations, 1, "zeroed: {counts:?}");
}

fn hundred_allocations() {
    for _ in 0..100 {
        drop(black_box(vec![1u8; 16]));
    }
}

#[test]
fn uncounted_calls_do_not_count() {
    let ((), counts) = on_this_thread(|| uncounted(hundred_allocations));
    assert_eq!(counts.allocations, 0, "{counts:?}");
}

#[test]
fn each_thread_counts_its_own() {
    let (theirs, ours) = on_this_thread(|| {
        std::thread::spawn(|| on_this_thread(hundred_allocations).1)
            .join()
            .unwrap()
    });
    assert_eq!(theirs.allocations, 100, "{theirs:?}");
    // Spawning and joining allocate a little here; the other thread's hundred do not show.
    assert!(ours.allocations < 50, "{ours:?}");
}

#[test]
fn in_process_counts_other_threads() {
    let ((), counts) = in_process(|| std::thread::spawn(hundred_allocations).join().unwrap());
    assert!(counts.allocations >= 100, "{counts:?}");
    assert!(counts.frees >= 100, "{counts:?}");
}
