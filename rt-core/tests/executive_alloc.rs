//! Heap allocations per tick of the real executive after warm-up, counted by a global allocator on
//! the loop thread: 300 ticks at 100 Hz over the in-process transport, closed loop through an
//! exact plant that the tick hook feeds (sensors, plan, obstacles, headings, fixes), recording
//! into the recorder ring. After 50 warm-up ticks a tick may allocate only inside Clarabel:
//! exactly `CLARABEL_ALLOCATIONS_PER_SOLVE` per QP started (Clarabel rebuilds its timer tree per
//! `solve()`).
//!
//! What else allocates, and is not counted here because it is not on the loop thread: the
//! recorder's writer thread (the MCAP writer's chunk buffers). On the loop thread nothing else
//! does, except failure paths (a transport error carries a `String`), which this run does not
//! take (its error counters are checked to be zero).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

mod executive_support;

use executive_support::{Driver, PlantFeed, temp_dir};
use model::config::Config;
use publishers::transport::RunId;
use publishers::transport::local::LocalTransport;
use rt_core::executive::{
    ControlLoop, DEFAULT_RING_BYTES, RunLimit, TickHook, TickRecord, TickRecorder, TickStart,
};
use rt_core::nmpc::CLARABEL_ALLOCATIONS_PER_SOLVE;
use rt_core::node::ControlNode;

struct Counting;

static COUNTING: AtomicBool = AtomicBool::new(false);
static ALLOCS: AtomicU64 = AtomicU64::new(0);

thread_local! {
    /// Set on the loop thread: only its allocations count.
    static LOOP_THREAD: Cell<bool> = const { Cell::new(false) };
}

fn count() {
    if COUNTING.load(Ordering::Relaxed) && LOOP_THREAD.try_with(Cell::get).unwrap_or(false) {
        ALLOCS.fetch_add(1, Ordering::Relaxed);
    }
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(layout) }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc_zeroed(layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(ptr, layout, new_size) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

const TICKS: usize = 300;
const WARM_UP: usize = 50;

/// Per tick: allocations since the previous tick ended, and QPs started.
struct Counted {
    driver: Driver,
    last: u64,
    per_tick: Vec<(u64, u32)>,
}

impl TickHook for Counted {
    fn before_drain(&mut self, tick: &TickStart) {
        self.driver.before_drain(tick);
    }

    fn after_tick(&mut self, record: &TickRecord) {
        let now = ALLOCS.load(Ordering::Relaxed);
        self.per_tick.push((now - self.last, record.sqp_iterations));
        self.last = now;
        self.driver.after_tick(record);
    }
}

#[test]
fn a_tick_allocates_only_inside_clarabel_after_warm_up() {
    LOOP_THREAD.with(|c| c.set(true));
    let config = Config::default();
    let transport = LocalTransport::new(&RunId::new("alloc").unwrap());
    let node = ControlNode::new(&config, PlantFeed::start_pose(), 0.0).unwrap();
    let dir = temp_dir("executive-alloc");
    let (recorder, handle) =
        TickRecorder::start(&dir.join("control.mcap"), DEFAULT_RING_BYTES).unwrap();
    let mut control = ControlLoop::new(&config, node, &transport, Some(recorder)).unwrap();
    let feed = PlantFeed::new(&config, &transport);
    let mut hook = Counted {
        driver: Driver::new(Some(feed), TICKS),
        last: 0,
        per_tick: Vec::with_capacity(TICKS),
    };
    COUNTING.store(true, Ordering::Relaxed);
    let report = control.run(
        RunLimit {
            duration_ns: None,
            max_ticks: Some(TICKS as u64),
        },
        &AtomicBool::new(false),
        &mut hook,
    );
    COUNTING.store(false, Ordering::Relaxed);
    let stats = handle.finish().unwrap();
    std::fs::remove_dir_all(&dir).ok();

    assert_eq!(hook.per_tick.len(), TICKS);
    let c = report.counters;
    assert_eq!(
        (
            c.receive_errors,
            c.send_errors,
            c.connection_errors,
            c.sleep_errors
        ),
        (0, 0, 0, 0),
        "the run took a failure path"
    );
    assert_eq!(
        stats.dropped + stats.rejected,
        0,
        "the recorder lost messages"
    );
    assert!(
        stats.written > TICKS as u64 * 5,
        "only {} messages recorded",
        stats.written
    );
    let after = &hook.per_tick[WARM_UP..];
    let solving = after.iter().filter(|(_, qps)| *qps > 0).count();
    assert!(
        solving > after.len() * 4 / 5,
        "the NMPC ran on only {solving} of {} ticks: the closed loop is not moving",
        after.len()
    );
    let records = &hook.driver.records;
    let moving = records[WARM_UP..]
        .iter()
        .filter(|r| r.command.iter().any(|&w| w != 0.0))
        .count();
    assert!(
        moving > after.len() / 2,
        "the robot was commanded on only {moving} ticks"
    );
    for (i, &(allocs, qps)) in after.iter().enumerate() {
        let clarabel = u64::from(qps) * CLARABEL_ALLOCATIONS_PER_SOLVE;
        assert_eq!(
            allocs,
            clarabel,
            "tick {}: {allocs} allocations with {qps} QPs started (Clarabel makes \
             {CLARABEL_ALLOCATIONS_PER_SOLVE} each)",
            WARM_UP + i
        );
    }
    let total: u64 = after.iter().map(|(a, _)| a).sum();
    eprintln!(
        "{} ticks after warm-up: {total} allocations, all Clarabel's; NMPC on {solving} ticks; \
         {} deadline misses; {}",
        after.len(),
        c.deadline_misses,
        report.grants.describe()
    );
}
