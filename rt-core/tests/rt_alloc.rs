//! The real-time pool allocator on its own: size classes and alignment, exhaustion falling back to
//! the system allocator (counted), frees on another thread, realloc in place and across classes,
//! zero-size requests, arming rules. Each test calls its own `RtAllocator` instance directly (the
//! harness keeps the system allocator), so the counts are exactly the calls made here; the arming
//! is per thread, so the tests may run side by side.

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::mpsc;

use rt_core::executive::rt_alloc::{SIZE_CLASSES, global_allocator_serves_this_thread};
use rt_core::executive::{
    RtAllocCounts, RtAllocError, RtAllocator, arm_current_thread, current_thread_counts,
    system_allocations_on_rt_thread,
};

static RT: RtAllocator<System> = RtAllocator::new(System);

/// The smallest arena: one page per class.
const SMALL: usize = 3 * 4096;

fn layout(size: usize, align: usize) -> Layout {
    Layout::from_size_align(size, align).unwrap()
}

fn alloc(l: Layout) -> *mut u8 {
    // SAFETY: `RT` implements zero-size requests too (a smallest block).
    let p = unsafe { RT.alloc(l) };
    assert!(!p.is_null(), "{l:?}: no memory");
    p
}

fn free(p: *mut u8, l: Layout) {
    // SAFETY: every pointer given here came from `RT` with this layout and is freed once.
    unsafe { RT.dealloc(p, l) }
}

fn counts() -> RtAllocCounts {
    current_thread_counts().expect("armed")
}

#[test]
fn each_class_serves_its_sizes_aligned_to_the_class_and_larger_ones_go_to_the_system() {
    // Two 4-KiB blocks: two cases take one.
    let _arena = arm_current_thread(2 * SMALL).unwrap();
    // What iceoryx2 and Clarabel ask for, each class's largest, and one over the last.
    let cases = [
        (layout(48, 8), Some(64)),
        (layout(404, 16), Some(512)),
        (layout(64, 64), Some(64)),
        (layout(65, 1), Some(512)),
        (layout(512, 8), Some(512)),
        (layout(4096, 8), Some(4096)),
        (layout(8, 128), Some(512)),
        (layout(1, 4096), Some(4096)),
        (layout(4097, 8), None),
        (layout(8, 8192), None),
    ];
    let mut held = Vec::new();
    for (i, &(l, class)) in cases.iter().enumerate() {
        let before = counts();
        let p = alloc(l);
        let d = counts().since(&before);
        assert_eq!(p as usize % l.align(), 0, "{l:?} misaligned");
        match class {
            Some(size) => {
                assert_eq!(
                    (d.pool_allocations, d.system_allocations),
                    (1, 0),
                    "case {i}: {l:?}"
                );
                assert_eq!(p as usize % size, 0, "{l:?}: not a block of {size}");
            }
            None => assert_eq!(
                (d.pool_allocations, d.system_allocations),
                (0, 1),
                "case {i}: {l:?}"
            ),
        }
        // SAFETY: `p` holds `l.size()` writable bytes.
        unsafe { p.write_bytes(i as u8, l.size()) };
        held.push((p, l));
    }
    for &(p, l) in &held {
        // No two blocks overlap: each still holds its own fill.
        let i = held.iter().position(|&(q, _)| q == p).unwrap() as u8;
        // SAFETY: `p` is live and holds `l.size()` initialised bytes.
        let bytes = unsafe { std::slice::from_raw_parts(p, l.size()) };
        assert!(bytes.iter().all(|&b| b == i), "{l:?} was overwritten");
    }
    let before = counts();
    for (p, l) in held {
        free(p, l);
    }
    let d = counts().since(&before);
    assert_eq!(
        d.system_frees, 2,
        "the two system blocks went back to the system"
    );
    assert_eq!(system_allocations_on_rt_thread(), 2);
}

#[test]
fn an_exhausted_class_falls_back_to_the_system_and_counts_it_until_a_block_returns() {
    let arena = arm_current_thread(SMALL).unwrap();
    let blocks = arena.blocks_per_class()[0];
    let l = layout(48, 8);
    let mut held: Vec<_> = (0..blocks).map(|_| alloc(l)).collect();
    assert_eq!(arena.counts().pool_allocations, blocks as u64);
    assert_eq!(arena.counts().system_allocations, 0);
    let extra = alloc(l);
    assert_eq!(
        arena.counts().system_allocations,
        1,
        "the fall-back is counted"
    );
    // The other classes are not touched by one's exhaustion.
    let other = alloc(layout(100, 8));
    assert_eq!(arena.counts().pool_allocations, blocks as u64 + 1);
    free(other, layout(100, 8));
    free(extra, l);
    assert_eq!(arena.counts().system_frees, 1);
    // A returned block is served again, the most recently freed first.
    let back = held.pop().unwrap();
    free(back, l);
    assert_eq!(alloc(l), back);
    assert_eq!(arena.counts().system_allocations, 1);
    held.push(back);
    for p in held {
        free(p, l);
    }
}

#[test]
fn blocks_freed_on_another_thread_return_to_the_arena() {
    let arena = arm_current_thread(SMALL).unwrap();
    let blocks = arena.blocks_per_class()[0];
    let l = layout(64, 8);
    for round in 0..3 {
        // Take every block, free them all on another thread while this one keeps allocating and
        // freeing from the same class, then take every block again: none may be lost.
        let held: Vec<usize> = (0..blocks - 1).map(|_| alloc(l) as usize).collect();
        let (tx, rx) = mpsc::channel::<()>();
        let freer = std::thread::spawn(move || {
            assert!(
                current_thread_counts().is_none(),
                "that thread is not armed"
            );
            rx.recv().unwrap();
            for p in held {
                free(p as *mut u8, l);
            }
        });
        tx.send(()).unwrap();
        for _ in 0..10_000 {
            let p = alloc(l);
            free(p, l);
        }
        freer.join().unwrap();
        let before = arena.counts();
        let again: Vec<_> = (0..blocks).map(|_| alloc(l)).collect();
        let d = arena.counts().since(&before);
        assert_eq!(
            (d.pool_allocations, d.system_allocations),
            (blocks as u64, 0),
            "round {round}: blocks lost"
        );
        let mut sorted: Vec<usize> = again.iter().map(|&p| p as usize).collect();
        sorted.sort_unstable();
        sorted.dedup();
        assert_eq!(
            sorted.len(),
            blocks,
            "round {round}: a block handed out twice"
        );
        for p in again {
            free(p, l);
        }
    }
    assert_eq!(arena.counts().system_allocations, 0);
}

#[test]
fn realloc_stays_in_its_block_moves_across_classes_and_keeps_the_contents() {
    // A system block from before arming.
    let early = alloc(layout(40, 8));
    // SAFETY: `early` holds 40 writable bytes.
    unsafe { early.write_bytes(7, 40) };
    let arena = arm_current_thread(SMALL).unwrap();
    let realloc = |p: *mut u8, old: Layout, new: usize| {
        // SAFETY: `p` came from `RT` with `old`; `new` is non-zero and small.
        let q = unsafe { RT.realloc(p, old, new) };
        assert!(!q.is_null());
        q
    };
    let filled = |p: *const u8, n: usize, v: u8| {
        // SAFETY: the callers pass live blocks with at least `n` initialised bytes.
        unsafe { std::slice::from_raw_parts(p, n) }
            .iter()
            .all(|&b| b == v)
    };

    // System block into the pool: a move, and the old block goes back to the system.
    let p = realloc(early, layout(40, 8), 48);
    assert!(filled(p, 40, 7));
    assert_eq!(
        arena.counts(),
        RtAllocCounts {
            pool_allocations: 1,
            system_allocations: 0,
            system_frees: 1
        }
    );
    // Within its 64-B block: in place.
    // SAFETY: `p` holds 48 writable bytes.
    unsafe { p.write_bytes(1, 48) };
    assert_eq!(realloc(p, layout(48, 8), 64), p);
    // Up a class: moved, contents kept.
    let q = realloc(p, layout(64, 8), 400);
    assert_ne!(q, p);
    assert!(filled(q, 48, 1));
    assert_eq!(arena.counts().pool_allocations, 2);
    // Shrinking stays in place; the block is then freed with its new, smaller layout.
    assert_eq!(realloc(q, layout(400, 8), 10), q);
    // Beyond the last class: to the system, counted, contents kept.
    let r = realloc(q, layout(10, 8), 10_000);
    assert!(filled(r, 10, 1));
    assert_eq!(arena.counts().system_allocations, 1);
    // A system block that stays too large for the pool: the system's realloc, counted.
    let s = realloc(r, layout(10_000, 8), 20_000);
    assert!(filled(s, 10, 1));
    assert_eq!(arena.counts().system_allocations, 2);
    free(s, layout(20_000, 8));
    assert_eq!(arena.counts().system_frees, 2);
    // The 64-B block freed by the move is the one served next.
    assert_eq!(alloc(layout(8, 8)), p);
    free(p, layout(8, 8));
}

#[test]
fn zero_size_requests_get_distinct_smallest_blocks_and_zeroed_blocks_are_zero() {
    let arena = arm_current_thread(SMALL).unwrap();
    let zero = layout(0, 1);
    let (a, b) = (alloc(zero), alloc(zero));
    assert_ne!(a, b);
    assert_eq!(a as usize % SIZE_CLASSES[0], 0);
    assert_eq!(arena.counts().pool_allocations, 2);
    free(a, zero);
    free(b, zero);
    // A dirty block comes back zeroed from `alloc_zeroed`.
    let l = layout(400, 16);
    let p = alloc(l);
    // SAFETY: `p` holds 400 writable bytes.
    unsafe { p.write_bytes(0xAB, 400) };
    free(p, l);
    // SAFETY: a non-zero layout.
    let z = unsafe { RT.alloc_zeroed(l) };
    assert_eq!(z, p, "the same block, reused");
    // SAFETY: `z` holds 400 initialised bytes.
    assert!(
        unsafe { std::slice::from_raw_parts(z, 400) }
            .iter()
            .all(|&b| b == 0)
    );
    free(z, l);
    assert_eq!(arena.counts().system_allocations, 0);
}

#[test]
fn arming_is_once_per_thread_needs_a_block_per_class_and_ends_with_the_guard() {
    assert!(current_thread_counts().is_none());
    assert!(!global_allocator_serves_this_thread());
    assert!(matches!(
        arm_current_thread(4096),
        Err(RtAllocError::TooSmall { .. })
    ));
    let arena = arm_current_thread(SMALL).unwrap();
    assert!(matches!(
        arm_current_thread(SMALL),
        Err(RtAllocError::AlreadyArmed)
    ));
    // This test binary's global allocator is the system's, not an `RtAllocator`.
    assert!(!global_allocator_serves_this_thread());
    assert!(arena.blocks_per_class().iter().all(|&n| n > 0));
    let p = alloc(layout(32, 8));
    assert_eq!(arena.counts().pool_allocations, 1);
    drop(arena);
    // Disarmed: a pass-through, and a block from the arena may still be freed.
    assert!(current_thread_counts().is_none());
    let q = alloc(layout(32, 8));
    free(q, layout(32, 8));
    free(p, layout(32, 8));
    // Armed again, possibly on the same arena, with fresh counts.
    let again = arm_current_thread(SMALL).unwrap();
    assert_eq!(again.counts(), RtAllocCounts::default());
}
