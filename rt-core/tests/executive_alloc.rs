//! Calls into the system allocator per tick of the real executive after warm-up, counted on the
//! loop thread under the executive's real global allocator (`RtAllocator`, as the `rt-core` binary
//! installs it): 300 ticks at 100 Hz, over the in-process transport and over iceoryx2 (the
//! deployed one), closed loop through an exact plant that the tick hook feeds (sensors, plan,
//! obstacles, headings, fixes), recording into the recorder ring. The hook's own work (the
//! stand-in sim and planner) is not counted; everything else the loop thread does is: sleep,
//! drain, estimate, NMPC, publish, connection updates, recorder pushes, book-keeping.
//!
//! The system allocator sits under `RtAllocator` behind a counter of its own, so the count does
//! not trust the pool's accounting. After `WARM_UP_TICKS` a tick must make no call to it (no
//! allocation, reallocation or free), and its pool must have served exactly what the dependencies
//! still allocate:
//! - inside Clarabel: `CLARABEL_ALLOCATIONS_PER_SOLVE` per QP started (it rebuilds its timer map
//!   per `solve()`, 404 B);
//! - over iceoryx2, inside iceoryx2 0.10: one per message published
//!   ([`IOX2_ALLOCATIONS_PER_SEND`]: `Publisher::loan_uninit` puts each loaned sample's shared
//!   state in a fresh reference-counted box, 48 B; every typed send goes through it). The
//!   in-process transport allocates nothing.
//!
//! So the test fails if the pool stops serving them (the system count rises) or if the accounting
//! breaks (the pool count or the run report disagrees). What else allocates, and is not counted
//! because it is not on the loop thread: the recorder's writer thread (the MCAP writer's buffers).
//! On the loop thread nothing else does, except failure paths (a transport error carries a
//! `String`), which these runs do not take (their error counters are checked to be zero).

use std::sync::atomic::AtomicBool;

mod executive_support;

use executive_support::{Driver, PlantFeed, start_pose, temp_dir};
use model::config::Config;
use publishers::transport::ipc::IpcTransport;
use publishers::transport::local::LocalTransport;
use publishers::transport::{RunId, Transport};
use rt_core::executive::keyframe::KEYFRAME_TOPIC;
use rt_core::executive::{
    ControlLoop, DEFAULT_RING_BYTES, RecordedClock, RecordingInfo, RtAllocCounts, RtAllocator,
    RunLimit, TickHook, TickRecord, TickRecorder, TickStart, WARM_UP_TICKS, current_thread_counts,
};
use rt_core::nmpc::CLARABEL_ALLOCATIONS_PER_SOLVE;
use rt_core::node::ControlNode;
use test_support::alloc::{CountingAllocator, this_thread, uncounted};

/// The system allocator under `RtAllocator` counts the calls made into it per thread: the tests
/// run side by side, and the recorder's writer thread allocates as it likes. A loop thread's hook
/// runs uncounted.
#[global_allocator]
static GLOBAL: RtAllocator<CountingAllocator> = RtAllocator::new(CountingAllocator);

/// Heap allocations iceoryx2 0.10 makes per message sent (see the module comment).
const IOX2_ALLOCATIONS_PER_SEND: u64 = 1;

const TICKS: usize = 300;
/// Ticks between keyframes in these runs: 0, 100 and 200.
const KEYFRAME_EVERY: u64 = 100;
const WARM_UP: usize = WARM_UP_TICKS as usize;

/// One tick, from the end of the previous one.
struct Tick {
    /// Calls into the system allocator, by the counter under `RtAllocator`.
    system_calls: u64,
    /// What `RtAllocator` counted for the loop (not its hook).
    pool: RtAllocCounts,
    qps: u32,
    sent: u32,
}

struct Counted<Tr: Transport> {
    driver: Driver<Tr>,
    last_calls: u64,
    last_pool: RtAllocCounts,
    /// What `RtAllocator` counted inside this hook's calls.
    in_hook: RtAllocCounts,
    per_tick: Vec<Tick>,
}

fn arena() -> RtAllocCounts {
    current_thread_counts().expect("the loop armed no arena on its thread")
}

impl<Tr: Transport> Counted<Tr> {
    /// Runs `call` uncounted.
    fn aside(&mut self, call: impl FnOnce(&mut Driver<Tr>)) {
        uncounted(|| {
            let before = arena();
            call(&mut self.driver);
            self.in_hook = self.in_hook.plus(&arena().since(&before));
        });
    }
}

impl<Tr: Transport> TickHook for Counted<Tr> {
    fn before_drain(&mut self, tick: &TickStart) {
        self.aside(|d| d.before_drain(tick));
    }

    fn after_tick(&mut self, record: &TickRecord) {
        uncounted(|| {
            let calls = this_thread().calls();
            let pool = arena().since(&self.in_hook);
            self.per_tick.push(Tick {
                system_calls: calls - self.last_calls,
                pool: pool.since(&self.last_pool),
                qps: record.sqp_iterations,
                sent: record.sent,
            });
            (self.last_calls, self.last_pool) = (calls, pool);
            self.aside(|d| d.after_tick(record));
        });
    }
}

/// Runs the loop on `transport` and checks every tick after warm-up: no call into the system
/// allocator, and pool allocations = Clarabel's per QP started + `per_send` per message published.
fn assert_no_system_allocator_call_after_warm_up<Tr: Transport>(
    transport: &Tr,
    label: &str,
    per_send: u64,
) {
    let config = Config::default();
    let node = ControlNode::new(&config, start_pose(), 0.0).unwrap();
    let dir = temp_dir(label);
    let info = RecordingInfo::new(&config, RecordedClock::Wall, start_pose(), 0.0, 0);
    let (recorder, handle) =
        TickRecorder::start(&dir.join("control.mcap"), DEFAULT_RING_BYTES, &info).unwrap();
    let mut control = ControlLoop::new(&config, node, transport, Some(recorder)).unwrap();
    // Keyframes after warm-up too (ticks 100 and 200), so that taking one is checked as well.
    control.set_keyframe_interval(KEYFRAME_EVERY);
    let feed = PlantFeed::new(&config, transport);
    let mut hook = Counted {
        driver: Driver::new(Some(feed), TICKS),
        last_calls: this_thread().calls(),
        last_pool: RtAllocCounts::default(),
        in_hook: RtAllocCounts::default(),
        per_tick: Vec::with_capacity(TICKS),
    };
    let report = control.run(
        RunLimit {
            duration_ns: None,
            max_ticks: Some(TICKS as u64),
        },
        &AtomicBool::new(false),
        &mut hook,
    );
    let stats = handle.finish().unwrap();
    let recording = publishers::recorder::Recording::open(dir.join("control.mcap")).unwrap();
    std::fs::remove_dir_all(&dir).ok();
    let keyframes: Vec<u64> = recording
        .messages
        .iter()
        .filter(|m| m.topic == KEYFRAME_TOPIC)
        .map(|m| m.seq)
        .collect();
    assert_eq!(keyframes, [0, 100, 200], "{label}: keyframes recorded");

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
    let solving = after.iter().filter(|t| t.qps > 0).count();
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
    for (i, t) in after.iter().enumerate() {
        let tick = WARM_UP + i;
        assert!(
            t.sent >= 3,
            "{label}: tick {tick}: only {} messages sent",
            t.sent
        );
        assert_eq!(
            t.system_calls, 0,
            "{label}: tick {tick}: {} calls into the system allocator",
            t.system_calls
        );
        assert_eq!(
            (t.pool.system_allocations, t.pool.system_frees),
            (0, 0),
            "{label}: tick {tick}: RtAllocator counted system calls that the system did not see"
        );
        let expected =
            u64::from(t.qps) * CLARABEL_ALLOCATIONS_PER_SOLVE + u64::from(t.sent) * per_send;
        assert_eq!(
            t.pool.pool_allocations, expected,
            "{label}: tick {tick}: {} pool allocations with {} QPs started (Clarabel makes \
             {CLARABEL_ALLOCATIONS_PER_SOLVE} each) and {} messages sent ({per_send} each)",
            t.pool.pool_allocations, t.qps, t.sent
        );
    }
    let total = after
        .iter()
        .fold(RtAllocCounts::default(), |sum, t| sum.plus(&t.pool));
    assert_eq!(
        report.allocations_after_warm_up,
        Some(total),
        "{label}: the run report disagrees with the ticks"
    );
    let sends: u64 = after.iter().map(|t| u64::from(t.sent)).sum();
    eprintln!(
        "{label}: {} ticks after warm-up: 0 system allocator calls; {} pool allocations = \
         Clarabel's + {} for {sends} sends; NMPC on {solving} ticks; {} deadline misses; {}",
        after.len(),
        total.pool_allocations,
        sends * per_send,
        c.deadline_misses,
        report.grants.describe()
    );
}

#[test]
fn in_process_a_tick_calls_no_system_allocator_after_warm_up() {
    let transport = LocalTransport::new(&RunId::new("alloc").unwrap());
    assert_no_system_allocator_call_after_warm_up(&transport, "in-process", 0);
}

#[test]
fn over_iceoryx2_a_tick_calls_no_system_allocator_and_the_pool_serves_each_loan() {
    let run = RunId::unique("alloc").unwrap();
    let transport = IpcTransport::new(&run, "swivel-alloc-test").unwrap();
    assert_no_system_allocator_call_after_warm_up(
        &transport,
        "iceoryx2",
        IOX2_ALLOCATIONS_PER_SEND,
    );
}
