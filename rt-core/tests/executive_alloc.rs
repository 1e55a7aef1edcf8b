//! Heap allocations per tick of the real executive after warm-up, counted by a global allocator on
//! the loop thread: 300 ticks at 100 Hz, over the in-process transport and over iceoryx2 (the
//! deployed one), closed loop through an exact plant that the tick hook feeds (sensors, plan,
//! obstacles, headings, fixes), recording into the recorder ring. The hook's own work (the
//! stand-in sim and planner) is not counted; everything else the loop thread does is: sleep,
//! drain, estimate, NMPC, publish, connection updates, recorder pushes, book-keeping.
//!
//! After 50 warm-up ticks a tick may allocate only
//! - inside Clarabel: exactly `CLARABEL_ALLOCATIONS_PER_SOLVE` per QP started (it rebuilds its
//!   timer tree per `solve()`);
//! - over iceoryx2, inside iceoryx2 0.10: exactly one per message published
//!   ([`IOX2_ALLOCATIONS_PER_SEND`]: `Publisher::loan_uninit` puts each loaned sample's shared
//!   state in a fresh reference-counted box, `ArcSyncPolicy::new`; every typed send goes through
//!   it). The in-process transport allocates nothing.
//!
//! What else allocates, and is not counted because it is not on the loop thread: the recorder's
//! writer thread (the MCAP writer's buffers). On the loop thread nothing else does, except failure
//! paths (a transport error carries a `String`), which these runs do not take (their error
//! counters are checked to be zero).

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::AtomicBool;

mod executive_support;

use executive_support::{Driver, PlantFeed, start_pose, temp_dir};
use model::config::Config;
use publishers::transport::ipc::IpcTransport;
use publishers::transport::local::LocalTransport;
use publishers::transport::{RunId, Transport};
use rt_core::executive::{
    ControlLoop, DEFAULT_RING_BYTES, RunLimit, TickHook, TickRecord, TickRecorder, TickStart,
};
use rt_core::nmpc::CLARABEL_ALLOCATIONS_PER_SOLVE;
use rt_core::node::ControlNode;

struct Counting;

thread_local! {
    /// Set on a loop thread while it runs: only its allocations count, in its own counter (the
    /// tests run side by side, and the recorder's writer thread allocates as it likes).
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static ALLOCS: Cell<u64> = const { Cell::new(0) };
}

fn count() {
    if COUNTING.try_with(Cell::get).unwrap_or(false) {
        let _ = ALLOCS.try_with(|a| a.set(a.get() + 1));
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

/// Heap allocations iceoryx2 0.10 makes per message sent (see the module comment).
const IOX2_ALLOCATIONS_PER_SEND: u64 = 1;

const TICKS: usize = 300;
const WARM_UP: usize = 50;

/// Per tick: allocations since the previous tick ended, QPs started, messages sent.
struct Counted<Tr: Transport> {
    driver: Driver<Tr>,
    last: u64,
    per_tick: Vec<(u64, u32, u32)>,
}

impl<Tr: Transport> TickHook for Counted<Tr> {
    fn before_drain(&mut self, tick: &TickStart) {
        COUNTING.with(|c| c.set(false));
        self.driver.before_drain(tick);
        COUNTING.with(|c| c.set(true));
    }

    fn after_tick(&mut self, record: &TickRecord) {
        COUNTING.with(|c| c.set(false));
        let now = ALLOCS.with(Cell::get);
        self.per_tick
            .push((now - self.last, record.sqp_iterations, record.sent));
        self.last = now;
        self.driver.after_tick(record);
        COUNTING.with(|c| c.set(true));
    }
}

/// Runs the loop on `transport` and checks every tick after warm-up: allocations = Clarabel's per
/// QP started + `per_send` per message published.
fn assert_only_solver_and_transport_allocate<Tr: Transport>(
    transport: &Tr,
    label: &str,
    per_send: u64,
) {
    let config = Config::default();
    let node = ControlNode::new(&config, start_pose(), 0.0).unwrap();
    let dir = temp_dir(label);
    let (recorder, handle) =
        TickRecorder::start(&dir.join("control.mcap"), DEFAULT_RING_BYTES).unwrap();
    let mut control = ControlLoop::new(&config, node, transport, Some(recorder)).unwrap();
    let feed = PlantFeed::new(&config, transport);
    let mut hook = Counted {
        driver: Driver::new(Some(feed), TICKS),
        last: 0,
        per_tick: Vec::with_capacity(TICKS),
    };
    COUNTING.with(|c| c.set(true));
    let report = control.run(
        RunLimit {
            duration_ns: None,
            max_ticks: Some(TICKS as u64),
        },
        &AtomicBool::new(false),
        &mut hook,
    );
    COUNTING.with(|c| c.set(false));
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
        "{label}: the run took a failure path"
    );
    assert_eq!(
        stats.dropped + stats.rejected,
        0,
        "{label}: the recorder lost messages"
    );
    assert!(
        stats.written > TICKS as u64 * 5,
        "{label}: only {} messages recorded",
        stats.written
    );
    let after = &hook.per_tick[WARM_UP..];
    let solving = after.iter().filter(|(_, qps, _)| *qps > 0).count();
    assert!(
        solving > after.len() * 4 / 5,
        "{label}: the NMPC ran on only {solving} of {} ticks: the closed loop is not moving",
        after.len()
    );
    let moving = hook.driver.records[WARM_UP..]
        .iter()
        .filter(|r| r.command.iter().any(|&w| w != 0.0))
        .count();
    assert!(
        moving > after.len() / 2,
        "{label}: the robot was commanded on only {moving} ticks"
    );
    for (i, &(allocs, qps, sent)) in after.iter().enumerate() {
        assert!(
            sent >= 3,
            "{label}: tick {}: only {sent} messages sent",
            WARM_UP + i
        );
        let allowed = u64::from(qps) * CLARABEL_ALLOCATIONS_PER_SOLVE + u64::from(sent) * per_send;
        assert_eq!(
            allocs,
            allowed,
            "{label}: tick {}: {allocs} allocations with {qps} QPs started (Clarabel makes \
             {CLARABEL_ALLOCATIONS_PER_SOLVE} each) and {sent} messages sent ({per_send} each)",
            WARM_UP + i
        );
    }
    let total: u64 = after.iter().map(|(a, ..)| a).sum();
    let sends: u64 = after.iter().map(|&(_, _, s)| u64::from(s)).sum();
    eprintln!(
        "{label}: {} ticks after warm-up: {total} allocations = Clarabel's + {} for {sends} \
         sends; NMPC on {solving} ticks; {} deadline misses; {}",
        after.len(),
        sends * per_send,
        c.deadline_misses,
        report.grants.describe()
    );
}

#[test]
fn in_process_a_tick_allocates_only_inside_clarabel_after_warm_up() {
    let transport = LocalTransport::new(&RunId::new("alloc").unwrap());
    assert_only_solver_and_transport_allocate(&transport, "in-process", 0);
}

#[test]
fn over_iceoryx2_a_tick_allocates_only_inside_clarabel_and_iceoryx2_s_loan() {
    let run = RunId::unique("alloc").unwrap();
    let transport = IpcTransport::new(&run, "swivel-alloc-test").unwrap();
    assert_only_solver_and_transport_allocate(&transport, "iceoryx2", IOX2_ALLOCATIONS_PER_SEND);
}
