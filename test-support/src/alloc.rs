//! A global allocator that counts the calls made into the system allocator, per thread, so that a
//! test can show that a step allocates nothing (DESIGN §10) while the harness's other threads
//! allocate as they like.
//!
//! A test binary installs it itself:
//!
//! ```
//! #[global_allocator]
//! static GLOBAL: test_support::alloc::CountingAllocator = test_support::alloc::CountingAllocator;
//! # fn main() {}
//! ```
//!
//! (or under another allocator that takes a system allocator, as rt-core's `RtAllocator`). Every
//! thread counts its own calls from its start: `alloc`, `alloc_zeroed` and `realloc` as
//! allocations, `dealloc` as frees; [`this_thread`] reads them, [`on_this_thread`] counts one call,
//! [`uncounted`] leaves one out. [`in_process`] counts every thread's calls over one call, for a
//! binary whose single test must also see what other threads do. Without the allocator installed
//! every count stays zero, so a test should also show that its counter sees an allocation.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

/// The system allocator, counting the calls made into it.
#[derive(Debug, Clone, Copy, Default)]
pub struct CountingAllocator;

/// Calls into the allocator.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Counts {
    /// `alloc`, `alloc_zeroed` and `realloc` calls.
    pub allocations: u64,
    /// `dealloc` calls.
    pub frees: u64,
}

impl Counts {
    /// The calls made since `earlier` (a reading of the same counter).
    pub fn since(&self, earlier: &Counts) -> Counts {
        Counts {
            allocations: self.allocations - earlier.allocations,
            frees: self.frees - earlier.frees,
        }
    }

    /// Every call: allocations and frees.
    pub fn calls(&self) -> u64 {
        self.allocations + self.frees
    }
}

thread_local! {
    // Const-initialised and without destructors, so that reaching them never allocates; a thread
    // that is being torn down no longer counts (`try_with`).
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
    static FREES: Cell<u64> = const { Cell::new(0) };
    static PAUSED: Cell<bool> = const { Cell::new(false) };
}

/// Whether [`in_process`] is counting.
static PROCESS_ARMED: AtomicBool = AtomicBool::new(false);
static PROCESS_ALLOCATIONS: AtomicU64 = AtomicU64::new(0);
static PROCESS_FREES: AtomicU64 = AtomicU64::new(0);
/// Held by [`in_process`] while it counts, so that two counts never overlap.
static PROCESS_COUNT: Mutex<()> = Mutex::new(());

fn count(thread: &'static std::thread::LocalKey<Cell<u64>>, process: &AtomicU64) {
    if PROCESS_ARMED.load(Ordering::Relaxed) {
        process.fetch_add(1, Ordering::Relaxed);
    }
    if !PAUSED.try_with(Cell::get).unwrap_or(true) {
        let _ = thread.try_with(|n| n.set(n.get() + 1));
    }
}

// SAFETY: forwards every call to the system allocator unchanged; the counters are atomics and
// const-initialised thread locals, which do not allocate.
unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count(&ALLOCATIONS, &PROCESS_ALLOCATIONS);
        // SAFETY: the caller upholds `alloc`'s contract.
        unsafe { System.alloc(layout) }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        count(&ALLOCATIONS, &PROCESS_ALLOCATIONS);
        // SAFETY: the caller upholds `alloc_zeroed`'s contract.
        unsafe { System.alloc_zeroed(layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count(&ALLOCATIONS, &PROCESS_ALLOCATIONS);
        // SAFETY: the caller upholds `realloc`'s contract.
        unsafe { System.realloc(ptr, layout, new_size) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        count(&FREES, &PROCESS_FREES);
        // SAFETY: the caller upholds `dealloc`'s contract.
        unsafe { System.dealloc(ptr, layout) }
    }
}

/// The calls this thread has made so far, outside [`uncounted`].
pub fn this_thread() -> Counts {
    Counts {
        allocations: ALLOCATIONS.with(Cell::get),
        frees: FREES.with(Cell::get),
    }
}

/// Runs `f` and returns what it returned with the calls this thread made meanwhile.
pub fn on_this_thread<R>(f: impl FnOnce() -> R) -> (R, Counts) {
    let before = this_thread();
    let r = f();
    (r, this_thread().since(&before))
}

/// Runs `f` with this thread's counting paused (a test's own work inside a counted call).
pub fn uncounted<R>(f: impl FnOnce() -> R) -> R {
    let was = PAUSED.with(|p| p.replace(true));
    let r = f();
    PAUSED.with(|p| p.set(was));
    r
}

/// Runs `f` and returns what it returned with the calls every thread made meanwhile. The count is
/// process-wide, so it includes whatever the test harness's other threads do meanwhile (it suits a
/// test binary with a single test); two such calls take turns.
pub fn in_process<R>(f: impl FnOnce() -> R) -> (R, Counts) {
    let _turn = PROCESS_COUNT.lock().unwrap_or_else(|e| e.into_inner());
    PROCESS_ALLOCATIONS.store(0, Ordering::Relaxed);
    PROCESS_FREES.store(0, Ordering::Relaxed);
    PROCESS_ARMED.store(true, Ordering::SeqCst);
    let r = f();
    PROCESS_ARMED.store(false, Ordering::SeqCst);
    let counts = Counts {
        allocations: PROCESS_ALLOCATIONS.load(Ordering::Relaxed),
        frees: PROCESS_FREES.load(Ordering::Relaxed),
    };
    (r, counts)
}
