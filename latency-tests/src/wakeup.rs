//! The `loop` benchmark: a cyclictest-style fixed-rate loop on rt-core's executive parts (its
//! absolute-deadline sleep, its schedule with skipping, its real-time setup), measuring the
//! wake-up latency of every release against the schedule, under SCHED_FIFO or SCHED_OTHER (1 ns
//! timer slack), idle or with a CPU hog on another core, and counting deadline misses.
//!
//! Coordinated omission: a release that an overrun skipped is still recorded, as the time from
//! that release to the wake-up of the tick that ran instead (what rt-core's loop records), so a
//! stall of S at period P adds about S/P samples between P and S instead of one.

use hdrhistogram::Histogram;
use model::config::RtConfig;
use rt_core::executive::privileges::{Grants, RtSetup};
use rt_core::executive::{Schedule, clock};
use serde::Serialize;

use crate::histogram;
use crate::hog::Hog;

/// The scheduling policy of the loop thread.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Policy {
    /// SCHED_FIFO at the configured priority (SCHED_OTHER where refused: see the grants).
    #[serde(rename = "SCHED_FIFO")]
    Fifo,
    /// SCHED_OTHER with 1 ns timer slack.
    #[serde(rename = "SCHED_OTHER")]
    Other,
}

impl Policy {
    pub const ALL: [Policy; 2] = [Policy::Fifo, Policy::Other];

    pub fn name(self) -> &'static str {
        match self {
            Policy::Fifo => "fifo",
            Policy::Other => "other",
        }
    }
}

/// What else the machine is doing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Load {
    Idle,
    /// A busy thread pinned to another core than the loop's.
    Hog,
}

impl Load {
    pub const ALL: [Load; 2] = [Load::Idle, Load::Hog];

    pub fn name(self) -> &'static str {
        match self {
            Load::Idle => "idle",
            Load::Hog => "hog",
        }
    }
}

/// One loop to run.
#[derive(Debug, Clone, PartialEq)]
pub struct LoopSpec {
    pub rate_hz: f64,
    pub policy: Policy,
    pub load: Load,
    /// Releases to execute.
    pub ticks: u64,
    /// The CPU the loop is pinned to.
    pub cpu: usize,
    /// The CPU the hog is pinned to (with [`Load::Hog`]).
    pub hog_cpu: usize,
    /// Priority, memory locking (pinning comes from `cpu`).
    pub rt: RtConfig,
}

/// What a loop measured.
#[derive(Debug, Clone)]
pub struct LoopOutcome {
    /// Wake − release for every release, executed or skipped, ns.
    pub wake: Histogram<u64>,
    /// Releases executed.
    pub ticks: u64,
    /// Ticks that ended after the next release.
    pub deadline_misses: u64,
    /// Releases skipped after overruns.
    pub skipped_releases: u64,
    /// What the real-time setup obtained.
    pub grants: Grants,
}

impl LoopOutcome {
    /// Executed + skipped releases: the count of [`wake`](Self::wake).
    pub fn releases(&self) -> u64 {
        self.ticks + self.skipped_releases
    }
}

/// Runs `spec` on a fresh thread (so the caller's scheduling is never touched), calling
/// `work(tick)` after each wake-up: nothing for the benchmark, a stall for tests.
pub fn run_loop<W: FnMut(u64) + Send>(spec: &LoopSpec, work: W) -> LoopOutcome {
    let _hog = (spec.load == Load::Hog).then(|| Hog::start(spec.hog_cpu, &spec.rt));
    std::thread::scope(|s| {
        s.spawn(|| cyclic(spec, work))
            .join()
            .expect("the loop thread does not panic")
    })
}

fn cyclic(spec: &LoopSpec, mut work: impl FnMut(u64)) -> LoopOutcome {
    let rt = RtConfig {
        cpu_affinity: vec![spec.cpu],
        ..spec.rt.clone()
    };
    let setup = match spec.policy {
        Policy::Fifo => RtSetup::acquire(&rt),
        Policy::Other => RtSetup::acquire_sched_other(&rt),
    };
    let period_ns = (1e9 / spec.rate_hz).round() as u64;
    let mut wake = histogram::new_histogram();
    let (mut ticks, mut misses, mut skipped) = (0, 0, 0);
    let mut schedule = Schedule::new(clock::now_ns() + period_ns, period_ns);
    let mut skipped_before = 0;
    while ticks < spec.ticks {
        let k = schedule.next_index();
        let release = schedule.release_ns(k);
        // A valid absolute deadline cannot fail; were it to, the late wake-up shows in `wake`.
        let _ = clock::sleep_until_ns(release);
        let woke = clock::now_ns();
        histogram::record(&mut wake, woke.saturating_sub(release));
        for j in k - skipped_before..k {
            histogram::record(&mut wake, woke - schedule.release_ns(j));
        }
        skipped += skipped_before;
        work(ticks);
        ticks += 1;
        let advance = schedule.after_tick(clock::now_ns());
        misses += u64::from(advance.missed);
        skipped_before = advance.skipped;
    }
    LoopOutcome {
        wake,
        ticks,
        deadline_misses: misses,
        skipped_releases: skipped,
        grants: setup.grants().clone(),
    }
}
