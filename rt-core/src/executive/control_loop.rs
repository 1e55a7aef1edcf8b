//! The fixed-rate loop that drives the control node in real time (DESIGN §2): sleep to the next
//! release on an absolute deadline, drain every subscriber without blocking, estimate, run the
//! NMPC under a wall deadline, publish the command the miss policy chooses with the state, status
//! and diagnostics, push the tick's inputs, outputs and record into the recorder ring, then
//! account the deadline and skip every release already past.
//!
//! After warm-up ([`WARM_UP_TICKS`]) a tick makes no call into the system allocator on this
//! thread, over iceoryx2 as in process. Its dependencies still allocate per tick: Clarabel
//! `CLARABEL_ALLOCATIONS_PER_SOLVE` per QP started (it rebuilds its timer map), and iceoryx2 0.10
//! one small block per message sent (its `loan_uninit` boxes each sample's shared state); the run
//! arms an [`rt_alloc`](super::rt_alloc) arena for its thread, which serves these from a
//! preallocated pool when the process's global allocator is an
//! [`RtAllocator`](super::rt_alloc::RtAllocator) (the `rt-core` binary's is). The [`RunReport`]
//! counts both after warm-up, and tests/executive_alloc.rs checks them tick by tick. Failure paths
//! (a transport error carries a message) are the only other source.

use std::sync::atomic::{AtomicBool, Ordering};

use model::config::{Config, RtConfig};
use publishers::msg::control::ControlStatus;
use publishers::transport::{Publisher, Transport, TransportError};

use super::clock::{self, TickTime};
use super::hook::{TickHook, TickStart};
use super::inbox::Inbox;
use super::keyframe::KEYFRAME_INTERVAL_TICKS;
use super::latency::LatencyBook;
use super::miss_policy::{MissPolicy, Mode};
use super::output_hash::OutputHash;
use super::ports::{ControlPorts, TransportCounters};
use super::privileges::{Grants, RtSetup};
use super::published::{DiagnosticsCounts, Published, publishable, rates};
use super::recording::TickRecorder;
use super::rt_alloc::{self, RtAllocCounts, RtArenaGuard};
use super::schedule::Schedule;
use super::tick_record::TickRecord;
use crate::nmpc::{SolveBudget, WallDeadline};
use crate::node::ControlNode;

/// Stack the loop touches before its first tick, so that its pages are mapped (and locked, after
/// `mlockall`) before they are needed.
const STACK_PREFAULT_BYTES: usize = 256 * 1024;

/// Ticks after which a run is warm: from then on it must not call the system allocator (caches
/// filled, connections made, every buffer sized).
pub const WARM_UP_TICKS: u64 = 50;

/// The loop thread's allocation pool, bytes, an equal share per size class
/// ([`rt_alloc::SIZE_CLASSES`]): 1024 blocks of 64 B, 128 of 512 B, 16 of 4 KiB. A tick holds
/// about six blocks at once (four sends, two QPs); the rest is headroom for warm-up and for
/// blocks kept between ticks.
pub const RT_ARENA_BYTES: usize = 192 * 1024;

/// The loop's settings, from the `rt` and `nmpc` sections.
#[derive(Debug, Clone, PartialEq)]
pub struct LoopSettings {
    /// Release period, ns (`rt.loop_rate_hz`).
    pub period_ns: u64,
    /// The NMPC's wall budget from the start of its half of the tick, ns (`nmpc.solve_deadline`).
    pub solve_deadline_ns: u64,
    /// Consecutive misses before holding (`rt.miss_hold_count`).
    pub miss_hold_count: u32,
    /// Consecutive misses before stopping (`rt.miss_safe_stop_count`).
    pub miss_safe_stop_count: u32,
    /// Priority, memory locking and pinning.
    pub rt: RtConfig,
}

impl LoopSettings {
    pub fn from_config(config: &Config) -> Self {
        Self {
            period_ns: (1e9 / config.rt.loop_rate_hz).round() as u64,
            solve_deadline_ns: (config.nmpc.solve_deadline * 1e9).round() as u64,
            miss_hold_count: config.rt.miss_hold_count,
            miss_safe_stop_count: config.rt.miss_safe_stop_count,
            rt: config.rt.clone(),
        }
    }

    pub fn loop_rate_hz(&self) -> f64 {
        1e9 / self.period_ns as f64
    }
}

/// When [`ControlLoop::run`] returns (besides its stop flag).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct RunLimit {
    /// Run the releases within this long after the start, ns.
    pub duration_ns: Option<u64>,
    /// Stop after this many executed ticks.
    pub max_ticks: Option<u64>,
}

/// What the loop counted over a run.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct LoopCounters {
    /// Ticks executed.
    pub ticks: u64,
    /// Ticks that ended after the next release.
    pub deadline_misses: u64,
    /// Releases skipped after overruns (before an executed tick).
    pub skipped_releases: u64,
    /// Ticks that republished the last command.
    pub hold_ticks: u64,
    /// Ticks that published a zero command.
    pub safe_stop_ticks: u64,
    /// Longest run of consecutive misses.
    pub max_consecutive_misses: u64,
    /// Subscriber drains that failed.
    pub receive_errors: u64,
    /// Sends that failed.
    pub send_errors: u64,
    /// Publisher connection updates that failed.
    pub connection_errors: u64,
    /// Sleeps that failed (none for a valid deadline).
    pub sleep_errors: u64,
}

/// The outcome of one run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunReport {
    /// Privileges obtained (and whether the run is best-effort).
    pub grants: Grants,
    pub counters: LoopCounters,
    /// The subscribers' counters at the end.
    pub transport: TransportCounters,
    /// Recorded messages lost to a full ring.
    pub recorder_dropped: u64,
    /// Release 0, `CLOCK_MONOTONIC` ns.
    pub t0_ns: u64,
    /// End of the last tick.
    pub end_ns: u64,
    /// The loop thread's own allocations (not the hook's) after [`WARM_UP_TICKS`]: from its pool
    /// and from the system allocator (zeros for a shorter run). `None` when no pool served the
    /// thread: the global allocator is not an [`RtAllocator`](super::rt_alloc::RtAllocator), or
    /// the thread already had an arena, or none could be mapped.
    pub allocations_after_warm_up: Option<RtAllocCounts>,
    /// The control node's safety interventions and command smoothness at the end.
    pub control: crate::safety::Totals,
}

/// The control node, its ports and the loop's book-keeping.
pub struct ControlLoop<Tr: Transport> {
    settings: LoopSettings,
    node: ControlNode,
    ports: ControlPorts<Tr>,
    inbox: Box<Inbox>,
    book: Box<LatencyBook>,
    policy: MissPolicy,
    recorder: Option<TickRecorder>,
    counters: LoopCounters,
    /// Wheel and joint rates of the last command published in normal mode.
    held: [f64; 4],
    /// Fingerprint of every command, state and status published.
    output_hash: OutputHash,
    /// The status published by the last tick.
    last_status: ControlStatus,
    /// Ticks between keyframes in the recording.
    keyframe_interval: u64,
}

impl<Tr: Transport> ControlLoop<Tr> {
    /// Opens the node's ports on `transport` and allocates every buffer the loop uses. Start the
    /// `recorder` (if any) before this loop runs: its thread must not inherit SCHED_FIFO.
    pub fn new(
        config: &Config,
        node: ControlNode,
        transport: &Tr,
        recorder: Option<TickRecorder>,
    ) -> Result<Self, TransportError> {
        let settings = LoopSettings::from_config(config);
        Ok(Self {
            policy: MissPolicy::new(settings.miss_hold_count, settings.miss_safe_stop_count),
            settings,
            node,
            ports: ControlPorts::open(transport)?,
            inbox: Box::new(Inbox::new()),
            book: Box::new(LatencyBook::new()),
            recorder,
            counters: LoopCounters::default(),
            held: [0.0; 4],
            output_hash: OutputHash::default(),
            last_status: bytemuck::Zeroable::zeroed(),
            keyframe_interval: KEYFRAME_INTERVAL_TICKS,
        })
    }

    pub fn settings(&self) -> &LoopSettings {
        &self.settings
    }

    pub fn node(&self) -> &ControlNode {
        &self.node
    }

    /// The histograms so far.
    pub fn latency(&self) -> &LatencyBook {
        &self.book
    }

    /// Runs releases until `limit` or `stop` (checked once per tick) says to end. The calling
    /// thread becomes the real-time thread for the run ([`RtSetup`]) and is restored after it.
    pub fn run<H: TickHook>(
        &mut self,
        limit: RunLimit,
        stop: &AtomicBool,
        hook: &mut H,
    ) -> RunReport {
        let setup = RtSetup::acquire(&self.settings.rt);
        // After mlockall, so that the arena is locked too; it faults its pages in as it is built.
        let arena = rt_alloc::arm_current_thread(RT_ARENA_BYTES)
            .ok()
            .filter(|_| rt_alloc::global_allocator_serves_this_thread());
        let mut meter = AllocMeter::new(arena.as_ref());
        prefault_stack();
        let ticks_before = self.counters.ticks;
        let start_ns = clock::now_ns();
        let mut schedule =
            Schedule::new(start_ns + self.settings.period_ns, self.settings.period_ns);
        let last_release_ns = limit.duration_ns.map(|d| start_ns + d);
        let mut skipped_before = 0;
        let mut end_ns = start_ns;
        loop {
            let k = schedule.next_index();
            let release_ns = schedule.release_ns(k);
            let done = stop.load(Ordering::Relaxed)
                || limit.max_ticks.is_some_and(|n| self.counters.ticks >= n)
                || last_release_ns.is_some_and(|last| release_ns > last);
            if done {
                break;
            }
            if clock::sleep_until_ns(release_ns).is_err() {
                self.counters.sleep_errors += 1;
            }
            let wake_ns = clock::now_ns();
            self.book
                .wake
                .saturating_record(wake_ns.saturating_sub(release_ns));
            // The releases skipped before this one were served by this wake-up (reference §3.2).
            for j in k - skipped_before..k {
                self.book
                    .wake
                    .saturating_record(wake_ns - schedule.release_ns(j));
            }
            let start = TickStart {
                tick: self.counters.ticks,
                release_index: k,
                release_ns,
                wake_ns,
            };
            meter.hook(|| hook.before_drain(&start));
            let mut record = self.tick(&start, TickTime::Wall);
            end_ns = clock::now_ns();
            let advance = schedule.after_tick(end_ns);
            record.skipped_before = skipped_before;
            record.end_ns = end_ns;
            record.total_ns = end_ns - wake_ns;
            record.missed = u32::from(advance.missed);
            self.account(&record, advance.missed);
            if let Some(r) = &mut self.recorder {
                r.push_tick(&record);
            }
            if self.counters.ticks - ticks_before == WARM_UP_TICKS {
                meter.warm();
            }
            meter.hook(|| hook.after_tick(&record));
            skipped_before = advance.skipped;
        }
        let allocations_after_warm_up = meter.after_warm_up();
        drop(arena);
        let report = RunReport {
            grants: setup.grants().clone(),
            counters: self.counters,
            transport: self.ports.counters(),
            recorder_dropped: self.recorder.as_ref().map_or(0, TickRecorder::dropped),
            t0_ns: schedule.release_ns(0),
            end_ns,
            allocations_after_warm_up,
            control: self.node.totals(),
        };
        drop(setup);
        report
    }

    /// Runs one tick at simulated time `now_ns`, for a lockstep executive: the same drain,
    /// estimation, NMPC, publishing and recording as a real-time tick, with every reading of the
    /// clock replaced by `now_ns` and the NMPC unbounded by wall time, so its outputs depend only
    /// on its inputs. There are no releases, so no misses: the mode stays normal.
    pub fn step_simulated(&mut self, now_ns: u64) -> TickRecord {
        let start = TickStart {
            tick: self.counters.ticks,
            release_index: self.counters.ticks,
            release_ns: now_ns,
            wake_ns: now_ns,
        };
        let mut record = self.tick(&start, TickTime::Simulated(now_ns));
        record.end_ns = now_ns;
        self.account(&record, false);
        if let Some(r) = &mut self.recorder {
            r.push_tick(&record);
        }
        record
    }

    /// Recorded messages lost to a full recorder ring so far.
    pub fn recorder_dropped(&self) -> u64 {
        self.recorder.as_ref().map_or(0, TickRecorder::dropped)
    }

    /// The status the last tick published.
    pub fn last_status(&self) -> &ControlStatus {
        &self.last_status
    }

    /// Fingerprint of the outputs published so far.
    pub fn output_hash(&self) -> &OutputHash {
        &self.output_hash
    }

    /// Makes the recording wait for room instead of dropping (lockstep: no deadline to keep, and
    /// the recording must be complete).
    pub fn set_lossless_recording(&mut self, lossless: bool) {
        if let Some(r) = &mut self.recorder {
            r.set_lossless(lossless);
        }
    }

    /// Takes a keyframe every `ticks` ticks (at least 1) instead of every
    /// [`KEYFRAME_INTERVAL_TICKS`].
    pub fn set_keyframe_interval(&mut self, ticks: u64) {
        self.keyframe_interval = ticks.max(1);
    }

    /// The loop's counters so far.
    pub fn counters(&self) -> &LoopCounters {
        &self.counters
    }

    /// One tick's work, from the drain to the recorder push of its inputs and outputs, reading the
    /// time from `time`.
    fn tick(&mut self, start: &TickStart, time: TickTime) -> TickRecord {
        let mode = self.policy.mode();
        let mut record = TickRecord::zeroed_for(start, mode, self.policy.consecutive_misses());
        if start.tick.is_multiple_of(self.keyframe_interval)
            && let Some(r) = &mut self.recorder
        {
            r.push_keyframe(start.tick, start.release_ns, self.held, &self.node);
        }
        self.counters.receive_errors +=
            u64::from(self.ports.drain(&mut self.inbox, &mut self.book, time));
        record.taken = self.inbox.taken;
        let now_ns = time.now_ns();
        self.node.estimate(now_ns, &self.inbox.inputs());
        let estimated_ns = time.now_ns();
        let deadline_ns = estimated_ns + self.settings.solve_deadline_ns;
        let budget = match time {
            TickTime::Wall => SolveBudget {
                max_ipm_iterations: None,
                wall: Some(WallDeadline {
                    now_ns: clock::now_ns,
                    deadline_ns,
                }),
                replays_deadline: false,
            },
            TickTime::Simulated(_) => SolveBudget::default(),
        };
        let out = *self.node.control(now_ns, &budget);
        let controlled_ns = time.now_ns();
        record.node_now_ns = now_ns;
        record.estimation_ns = estimated_ns - now_ns;
        record.nmpc_ns = controlled_ns - estimated_ns;
        record.set_solve(out.solve.as_ref());
        if out.solve.is_some() && budget.wall.is_some() {
            record.nmpc_deadline_ns = deadline_ns;
        }

        let transport = self.ports.counters();
        record.counts = DiagnosticsCounts {
            dropped: transport.dropped,
            rejected: transport.rejected,
            deadline_misses: self.counters.deadline_misses,
        };
        let Published {
            command,
            state,
            status,
            diagnostics,
        } = publishable(
            &out,
            mode,
            &mut self.held,
            &record.counts,
            self.inbox.inputs().newest_sensor_stamp_ns(),
        );
        record.command = rates(&command);
        self.output_hash.add(&command, &state, &status);
        self.last_status = status;
        let p = &mut self.ports;
        let sent = [
            p.cmd_motors.send(&command),
            p.state.send(&state),
            p.control_status.send(&status),
        ]
        .map(|r| r.is_ok());
        let mut failed = sent.iter().filter(|ok| !**ok).count() as u64;
        record.sent = sent.iter().filter(|ok| **ok).count() as u32;
        if let Some(d) = &diagnostics {
            match p.diagnostics.send(d) {
                Ok(()) => record.sent += 1,
                Err(_) => failed += 1,
            }
        }
        self.counters.send_errors += failed;
        self.counters.connection_errors += u64::from(p.update_connections());
        if let Some(r) = &mut self.recorder {
            r.push_inputs(&self.inbox);
            r.push_outputs(&command, &state, &status, diagnostics.as_ref());
        }
        record
    }

    fn account(&mut self, record: &TickRecord, missed: bool) {
        let c = &mut self.counters;
        c.ticks += 1;
        // Counted when the tick that replaces them runs, as the wake-up histogram records them:
        // releases skipped after the last tick belong to no run.
        c.skipped_releases += record.skipped_before;
        match record.mode() {
            Mode::Normal => {}
            Mode::Hold => c.hold_ticks += 1,
            Mode::SafeStop => c.safe_stop_ticks += 1,
        }
        self.policy.tick_ended(missed);
        if missed {
            c.deadline_misses += 1;
        }
        c.max_consecutive_misses = c
            .max_consecutive_misses
            .max(u64::from(self.policy.consecutive_misses()));
        self.book.estimation.saturating_record(record.estimation_ns);
        self.book.nmpc.saturating_record(record.nmpc_ns);
        self.book.tick.saturating_record(record.total_ns);
    }
}

/// Counts the loop thread's allocations less those its hook makes.
struct AllocMeter<'a> {
    arena: Option<&'a RtArenaGuard>,
    /// Made inside hook calls.
    hooks: RtAllocCounts,
    /// The loop's own at the end of warm-up.
    warm: Option<RtAllocCounts>,
}

impl<'a> AllocMeter<'a> {
    fn new(arena: Option<&'a RtArenaGuard>) -> Self {
        Self {
            arena,
            hooks: RtAllocCounts::default(),
            warm: None,
        }
    }

    fn own(&self) -> RtAllocCounts {
        self.arena
            .map_or_else(RtAllocCounts::default, RtArenaGuard::counts)
            .since(&self.hooks)
    }

    fn hook(&mut self, call: impl FnOnce()) {
        let Some(arena) = self.arena else {
            return call();
        };
        let before = arena.counts();
        call();
        self.hooks = self.hooks.plus(&arena.counts().since(&before));
    }

    fn warm(&mut self) {
        self.warm = Some(self.own());
    }

    fn after_warm_up(&self) -> Option<RtAllocCounts> {
        let own = self.own();
        self.arena
            .map(|_| own.since(self.warm.as_ref().unwrap_or(&own)))
    }
}

impl TickRecord {
    fn zeroed_for(start: &TickStart, mode: Mode, misses_before: u32) -> Self {
        let mut r: TickRecord = bytemuck::Zeroable::zeroed();
        r.tick = start.tick;
        r.release_index = start.release_index;
        r.release_ns = start.release_ns;
        r.wake_ns = start.wake_ns;
        r.mode = mode as u32;
        r.misses_before = u64::from(misses_before);
        r
    }
}

/// Touches [`STACK_PREFAULT_BYTES`] of stack below the caller.
#[inline(never)]
fn prefault_stack() {
    let mut page = [0u8; STACK_PREFAULT_BYTES];
    std::hint::black_box(&mut page);
}
