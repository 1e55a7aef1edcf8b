//! A global allocator that serves the real-time thread's small allocations from a preallocated
//! pool, so that a tick never calls into the system allocator (no lock, no `brk`/`mmap`, no page
//! fault) even where a dependency allocates per call: iceoryx2 0.10 boxes each loaned sample's
//! shared state (48 B, align 8) and Clarabel 0.11 rebuilds a timer map per solve (404 B, align 16);
//! neither has a setting or API that avoids it.
//!
//! [`RtAllocator`] wraps another allocator (the system one) and is a pass-through on every thread
//! that has not armed an arena. [`arm_current_thread`] gives the calling thread one contiguous
//! anonymous mapping, cut into fixed size classes ([`SIZE_CLASSES`]) of naturally aligned blocks on
//! lock-free free lists. While armed, an allocation that fits a class takes a block in O(1); one
//! that does not, or finds its class exhausted, falls through to the wrapped allocator and is
//! counted ([`RtAllocCounts::system_allocations`]), as is a free of a foreign block
//! ([`RtAllocCounts::system_frees`]), so a test can assert that a tick made no system call.
//!
//! Why this is safe across threads: a block is recognised by its address (every arena is one
//! range in a static registry), so a free on any thread returns it to its arena. Each class is a
//! Treiber stack that any thread may push onto but only the arena's owner pops from; with a single
//! popper a pushed-and-popped block cannot reappear under a pop in progress, so there is no ABA.
//! Arenas are never unmapped: blocks outlive the run that allocated them (Clarabel keeps its last
//! map), and a disarmed arena is reused by the next [`arm_current_thread`] that fits in it.
//!
//! Written here rather than taken from a crate: the general-purpose allocators we know of
//! (jemalloc, mimalloc and their thread caches) refill from the operating system on their own
//! schedule and do not let the RT thread prove that it made no system call; what is needed is
//! small (a fixed pool, three free lists, one counter per fall-back).

use std::alloc::{GlobalAlloc, Layout};
use std::cell::Cell;
use std::marker::PhantomData;
use std::ptr;
use std::sync::atomic::{AtomicBool, AtomicPtr, AtomicU8, AtomicU64, AtomicUsize, Ordering};

/// Block sizes, bytes, smallest first. 64 takes iceoryx2's 48 B sample state, 512 Clarabel's
/// 404 B timer map, 4096 leaves room for what a future dependency version may ask for. A block of
/// size `s` is aligned to `s`, so a layout fits the first class at least as large as both its size
/// and its alignment.
pub const SIZE_CLASSES: [usize; 3] = [64, 512, 4096];

/// Arenas that can exist at once: one per thread armed simultaneously (tests run loops side by
/// side). Disarmed arenas are reused, so this bounds concurrency, not the number of runs.
pub const MAX_ARENAS: usize = 16;

/// Every class region starts on a page, so every block is aligned to its size.
const PAGE: usize = 4096;
const CLASSES: usize = SIZE_CLASSES.len();

/// Why an arena could not be armed.
#[derive(Debug, thiserror::Error)]
pub enum RtAllocError {
    #[error("this thread already has an armed real-time arena")]
    AlreadyArmed,
    #[error(
        "a real-time arena of {capacity} bytes holds no block of {class} bytes: give at least \
         {minimum} bytes"
    )]
    TooSmall {
        capacity: usize,
        class: usize,
        minimum: usize,
    },
    #[error("all {MAX_ARENAS} real-time arenas are armed by other threads")]
    NoFreeArena,
    #[error("cannot map a real-time arena of {bytes} bytes: {source}")]
    Map {
        bytes: usize,
        source: std::io::Error,
    },
}

/// What an armed thread's allocations did since it armed its arena.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct RtAllocCounts {
    /// Allocations (and moving reallocations) served from the arena.
    pub pool_allocations: u64,
    /// Allocations and reallocations passed to the system allocator: too large, too aligned, or
    /// their class exhausted.
    pub system_allocations: u64,
    /// Frees of blocks that the system allocator made (before arming, or by falling through).
    pub system_frees: u64,
}

impl RtAllocCounts {
    /// The counts from `earlier` to `self`.
    pub fn since(&self, earlier: &RtAllocCounts) -> RtAllocCounts {
        RtAllocCounts {
            pool_allocations: self.pool_allocations - earlier.pool_allocations,
            system_allocations: self.system_allocations - earlier.system_allocations,
            system_frees: self.system_frees - earlier.system_frees,
        }
    }

    /// The sum of `self` and `other`.
    pub fn plus(&self, other: &RtAllocCounts) -> RtAllocCounts {
        RtAllocCounts {
            pool_allocations: self.pool_allocations + other.pool_allocations,
            system_allocations: self.system_allocations + other.system_allocations,
            system_frees: self.system_frees + other.system_frees,
        }
    }
}

/// A free block's first word: the next free block of its class.
struct FreeBlock {
    next: *mut FreeBlock,
}

const EMPTY: u8 = 0;
const CLAIMED: u8 = 1;
const READY: u8 = 2;

/// One arena of the registry. `base`, `class_start` and `end` are written once, before `state`
/// becomes `READY` (release), and read only after seeing `READY` (acquire).
struct Arena {
    state: AtomicU8,
    /// Armed by a thread: that thread alone pops from `free`.
    owned: AtomicBool,
    base: AtomicUsize,
    /// Start of each class's region; the region of class `c` ends where `c + 1`'s starts.
    class_start: [AtomicUsize; CLASSES],
    end: AtomicUsize,
    free: [AtomicPtr<FreeBlock>; CLASSES],
    pool_allocations: AtomicU64,
    system_allocations: AtomicU64,
    system_frees: AtomicU64,
}

impl Arena {
    const fn new() -> Self {
        Self {
            state: AtomicU8::new(EMPTY),
            owned: AtomicBool::new(false),
            base: AtomicUsize::new(0),
            class_start: [const { AtomicUsize::new(0) }; CLASSES],
            end: AtomicUsize::new(0),
            free: [const { AtomicPtr::new(ptr::null_mut()) }; CLASSES],
            pool_allocations: AtomicU64::new(0),
            system_allocations: AtomicU64::new(0),
            system_frees: AtomicU64::new(0),
        }
    }

    fn capacity(&self) -> [usize; CLASSES] {
        let mut blocks = [0; CLASSES];
        for (c, b) in blocks.iter_mut().enumerate() {
            let start = self.class_start[c].load(Ordering::Relaxed);
            let stop = self.region_end(c);
            *b = (stop - start) / SIZE_CLASSES[c];
        }
        blocks
    }

    fn region_end(&self, c: usize) -> usize {
        match self.class_start.get(c + 1) {
            Some(next) => next.load(Ordering::Relaxed),
            None => self.end.load(Ordering::Relaxed),
        }
    }

    /// The class of the block at `addr`, if it lies in this arena.
    fn class_of(&self, addr: usize) -> Option<usize> {
        if self.state.load(Ordering::Acquire) != READY {
            return None;
        }
        let (base, end) = (
            self.base.load(Ordering::Relaxed),
            self.end.load(Ordering::Relaxed),
        );
        if addr < base || addr >= end {
            return None;
        }
        (0..CLASSES)
            .rev()
            .find(|&c| addr >= self.class_start[c].load(Ordering::Relaxed))
    }

    /// Pops a block of class `c`. Only the owner calls this (the single popper).
    fn pop(&self, c: usize) -> *mut u8 {
        let head = &self.free[c];
        let mut top = head.load(Ordering::Acquire);
        while !top.is_null() {
            // SAFETY: `top` is a free block of this arena (mapped for the life of the process);
            // only the owner pops, so no one else can take it and reuse its first word while we
            // read it; the acquire above saw the push that wrote it.
            let next = unsafe { (*top).next };
            match head.compare_exchange_weak(top, next, Ordering::Acquire, Ordering::Acquire) {
                Ok(_) => return top.cast(),
                Err(now) => top = now,
            }
        }
        ptr::null_mut()
    }

    /// Pushes the block at `block` (of class `c`, no longer used) back; any thread may call it.
    fn push(&self, c: usize, block: *mut u8) {
        let block = block.cast::<FreeBlock>();
        let head = &self.free[c];
        let mut top = head.load(Ordering::Relaxed);
        loop {
            // SAFETY: the caller gave up the block, which is at least 64 bytes and aligned to its
            // size, so its first word is ours to write until the push below publishes it.
            unsafe { (*block).next = top };
            match head.compare_exchange_weak(top, block, Ordering::Release, Ordering::Relaxed) {
                Ok(_) => return,
                Err(now) => top = now,
            }
        }
    }

    fn counts(&self) -> RtAllocCounts {
        RtAllocCounts {
            pool_allocations: self.pool_allocations.load(Ordering::Relaxed),
            system_allocations: self.system_allocations.load(Ordering::Relaxed),
            system_frees: self.system_frees.load(Ordering::Relaxed),
        }
    }
}

static ARENAS: [Arena; MAX_ARENAS] = [const { Arena::new() }; MAX_ARENAS];
/// Arenas ever claimed, at most: frees look only at these (none in a process that never arms).
static CLAIMED_ARENAS: AtomicUsize = AtomicUsize::new(0);

/// No arena armed on this thread.
const UNARMED: usize = usize::MAX;

thread_local! {
    /// The index of this thread's armed arena. `const` and without a destructor, so the allocator
    /// may read it at any point of the thread's life.
    static ARMED: Cell<usize> = const { Cell::new(UNARMED) };
}

fn armed_arena() -> Option<&'static Arena> {
    let i = ARMED.try_with(Cell::get).unwrap_or(UNARMED);
    ARENAS.get(i)
}

/// The arena holding `addr` and the block's class.
fn owner_of(addr: usize) -> Option<(&'static Arena, usize)> {
    let n = CLAIMED_ARENAS.load(Ordering::Acquire).min(MAX_ARENAS);
    ARENAS[..n]
        .iter()
        .find_map(|a| a.class_of(addr).map(|c| (a, c)))
}

/// The first class that `layout` fits.
fn class_for(layout: Layout) -> Option<usize> {
    // A zero-size request still gets a distinct block (the smallest).
    let need = layout.size().max(layout.align()).max(1);
    SIZE_CLASSES.iter().position(|&s| need <= s)
}

/// The blocks per class of an arena of `capacity` bytes: an equal share of bytes for each class.
fn blocks_for(capacity: usize) -> Result<[usize; CLASSES], RtAllocError> {
    let mut blocks = [0; CLASSES];
    for (c, b) in blocks.iter_mut().enumerate() {
        *b = capacity / CLASSES / SIZE_CLASSES[c];
        if *b == 0 {
            return Err(RtAllocError::TooSmall {
                capacity,
                class: SIZE_CLASSES[c],
                minimum: SIZE_CLASSES[CLASSES - 1] * CLASSES,
            });
        }
    }
    Ok(blocks)
}

/// Maps and carves a new arena into the claimed slot `arena`.
fn build(arena: &Arena, blocks: [usize; CLASSES]) -> Result<(), RtAllocError> {
    let sizes: [usize; CLASSES] =
        std::array::from_fn(|c| (blocks[c] * SIZE_CLASSES[c]).div_ceil(PAGE) * PAGE);
    let bytes: usize = sizes.iter().sum();
    // SAFETY: an anonymous private mapping of `bytes` at an address the kernel chooses touches no
    // existing memory; the result is checked against MAP_FAILED.
    let base = unsafe {
        libc::mmap(
            ptr::null_mut(),
            bytes,
            libc::PROT_READ | libc::PROT_WRITE,
            libc::MAP_PRIVATE | libc::MAP_ANONYMOUS,
            -1,
            0,
        )
    };
    if base == libc::MAP_FAILED {
        return Err(RtAllocError::Map {
            bytes,
            source: std::io::Error::last_os_error(),
        });
    }
    let base = base as usize;
    let mut start = base;
    for c in 0..CLASSES {
        arena.class_start[c].store(start, Ordering::Relaxed);
        // Pushed highest first so that blocks are handed out in address order. Writing each
        // block's link also touches (faults in) every page of the arena now, not in a tick.
        for i in (0..blocks[c]).rev() {
            arena.push(c, (start + i * SIZE_CLASSES[c]) as *mut u8);
        }
        start += sizes[c];
    }
    arena.base.store(base, Ordering::Relaxed);
    arena.end.store(base + bytes, Ordering::Relaxed);
    arena.state.store(READY, Ordering::Release);
    Ok(())
}

/// Gives the calling thread a pool of about `capacity` bytes (an equal share per size class)
/// until the guard drops: from then on its small allocations come from the pool. Reuses a
/// disarmed arena that is large enough, else maps a new one.
pub fn arm_current_thread(capacity: usize) -> Result<RtArenaGuard, RtAllocError> {
    if armed_arena().is_some() {
        return Err(RtAllocError::AlreadyArmed);
    }
    let blocks = blocks_for(capacity)?;
    let index = claim(blocks)?;
    let arena = &ARENAS[index];
    arena.pool_allocations.store(0, Ordering::Relaxed);
    arena.system_allocations.store(0, Ordering::Relaxed);
    arena.system_frees.store(0, Ordering::Relaxed);
    ARMED.with(|a| a.set(index));
    Ok(RtArenaGuard {
        index,
        _not_send: PhantomData,
    })
}

/// Takes ownership of a ready arena with at least `blocks`, or builds one in an empty slot.
fn claim(blocks: [usize; CLASSES]) -> Result<usize, RtAllocError> {
    for (i, arena) in ARENAS.iter().enumerate() {
        if arena.state.load(Ordering::Acquire) == READY
            && arena
                .capacity()
                .iter()
                .zip(&blocks)
                .all(|(have, want)| have >= want)
            && arena
                .owned
                .compare_exchange(false, true, Ordering::Acquire, Ordering::Relaxed)
                .is_ok()
        {
            return Ok(i);
        }
    }
    for (i, arena) in ARENAS.iter().enumerate() {
        if arena
            .state
            .compare_exchange(EMPTY, CLAIMED, Ordering::Acquire, Ordering::Relaxed)
            .is_ok()
        {
            arena.owned.store(true, Ordering::Relaxed);
            if let Err(e) = build(arena, blocks) {
                arena.owned.store(false, Ordering::Relaxed);
                arena.state.store(EMPTY, Ordering::Release);
                return Err(e);
            }
            CLAIMED_ARENAS.fetch_max(i + 1, Ordering::AcqRel);
            return Ok(i);
        }
    }
    Err(RtAllocError::NoFreeArena)
}

/// The counts of the calling thread's armed arena since it was armed; `None` if it is not armed.
pub fn current_thread_counts() -> Option<RtAllocCounts> {
    armed_arena().map(Arena::counts)
}

/// Allocations the calling (armed) thread passed to the system allocator since it armed; 0 if it
/// is not armed.
pub fn system_allocations_on_rt_thread() -> u64 {
    current_thread_counts().map_or(0, |c| c.system_allocations)
}

/// Whether the global allocator is an [`RtAllocator`] serving the calling thread's armed arena:
/// one small box is allocated and freed to see. False on an unarmed thread.
pub fn global_allocator_serves_this_thread() -> bool {
    let Some(before) = current_thread_counts() else {
        return false;
    };
    drop(std::hint::black_box(Box::new(0u64)));
    current_thread_counts().is_some_and(|after| after.pool_allocations > before.pool_allocations)
}

/// The calling thread's armed arena; dropping it disarms the thread (blocks still in use stay
/// valid and return to the arena when freed, on any thread). Not `Send`: the thread that armed
/// disarms.
#[derive(Debug)]
pub struct RtArenaGuard {
    index: usize,
    _not_send: PhantomData<*const ()>,
}

impl RtArenaGuard {
    /// The arena's counts since it was armed.
    pub fn counts(&self) -> RtAllocCounts {
        ARENAS[self.index].counts()
    }

    /// Blocks per size class of this arena (at least what was asked for).
    pub fn blocks_per_class(&self) -> [usize; CLASSES] {
        ARENAS[self.index].capacity()
    }
}

impl Drop for RtArenaGuard {
    fn drop(&mut self) {
        let _ = ARMED.try_with(|a| a.set(UNARMED));
        // Release: our pops happen before the next owner's.
        ARENAS[self.index].owned.store(false, Ordering::Release);
    }
}

/// The global allocator: a pass-through to `A` except on a thread with an armed arena
/// ([`arm_current_thread`]), and for frees of arena blocks on any thread.
pub struct RtAllocator<A: GlobalAlloc> {
    inner: A,
}

impl<A: GlobalAlloc> RtAllocator<A> {
    pub const fn new(inner: A) -> Self {
        Self { inner }
    }

    /// A block for `layout` from the armed arena, or null (then the caller falls through).
    fn from_pool(arena: &Arena, layout: Layout) -> *mut u8 {
        let Some(c) = class_for(layout) else {
            return ptr::null_mut();
        };
        let block = arena.pop(c);
        if !block.is_null() {
            arena.pool_allocations.fetch_add(1, Ordering::Relaxed);
        }
        block
    }
}

// SAFETY: arena blocks are distinct, at least `layout.size()` long and aligned to their size,
// which is at least `layout.align()` (`class_for`); a block is handed out by one pop and returned
// by one push, so it is never in use twice; everything else is `A`'s, called with the caller's
// arguments.
unsafe impl<A: GlobalAlloc> GlobalAlloc for RtAllocator<A> {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let Some(arena) = armed_arena() else {
            // SAFETY: forwarded as given.
            return unsafe { self.inner.alloc(layout) };
        };
        let block = Self::from_pool(arena, layout);
        if !block.is_null() {
            return block;
        }
        arena.system_allocations.fetch_add(1, Ordering::Relaxed);
        // SAFETY: forwarded as given.
        unsafe { self.inner.alloc(layout) }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        let Some(arena) = armed_arena() else {
            // SAFETY: forwarded as given.
            return unsafe { self.inner.alloc_zeroed(layout) };
        };
        let block = Self::from_pool(arena, layout);
        if !block.is_null() {
            // SAFETY: the block is ours and at least `layout.size()` long.
            unsafe { ptr::write_bytes(block, 0, layout.size()) };
            return block;
        }
        arena.system_allocations.fetch_add(1, Ordering::Relaxed);
        // SAFETY: forwarded as given.
        unsafe { self.inner.alloc_zeroed(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        if let Some((arena, c)) = owner_of(ptr as usize) {
            arena.push(c, ptr);
            return;
        }
        if let Some(arena) = armed_arena() {
            arena.system_frees.fetch_add(1, Ordering::Relaxed);
        }
        // SAFETY: not an arena block, so `A` allocated it with this layout.
        unsafe { self.inner.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // SAFETY (of `from_size_align_unchecked`): the caller guarantees that `new_size` rounded
        // up to `layout.align()` does not overflow, which is all a layout needs.
        let new_layout = unsafe { Layout::from_size_align_unchecked(new_size, layout.align()) };
        let owner = owner_of(ptr as usize);
        if let Some((_, c)) = owner
            && class_for(new_layout).is_some_and(|n| n <= c)
        {
            // Still fits its block: nothing to move.
            return ptr;
        }
        let armed = armed_arena();
        if owner.is_none() {
            match armed {
                // Not our block and not our thread: `A`'s business.
                // SAFETY: forwarded as given.
                None => return unsafe { self.inner.realloc(ptr, layout, new_size) },
                Some(arena) if class_for(new_layout).is_none() => {
                    arena.system_allocations.fetch_add(1, Ordering::Relaxed);
                    // SAFETY: forwarded as given.
                    return unsafe { self.inner.realloc(ptr, layout, new_size) };
                }
                Some(_) => {}
            }
        }
        // Move: from the arena to a larger block (or the system), or from the system into the
        // arena.
        // SAFETY: `new_layout` has a non-zero size (the caller's contract) and a valid alignment.
        let moved = unsafe { self.alloc(new_layout) };
        if !moved.is_null() {
            // SAFETY: both blocks hold at least the smaller size, and they are distinct live
            // allocations; the old one is freed once, after the copy.
            unsafe {
                ptr::copy_nonoverlapping(ptr, moved, layout.size().min(new_size));
                self.dealloc(ptr, layout);
            }
        }
        moved
    }
}
