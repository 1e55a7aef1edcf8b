//! A hook into the loop for tests and fault injection: called on the loop thread at the start of
//! each tick (before the subscribers are drained: publish test inputs there, or stall to inject an
//! overrun) and at its end with the tick's record. The deployed binary passes [`NoHook`].

use super::tick_record::TickRecord;

/// The tick about to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TickStart {
    /// Ticks executed before this one.
    pub tick: u64,
    /// Index of the release it runs for.
    pub release_index: u64,
    /// The release time, `CLOCK_MONOTONIC` ns.
    pub release_ns: u64,
    /// When the loop woke for it.
    pub wake_ns: u64,
}

/// Called by [`ControlLoop::run`](super::ControlLoop::run) on the loop thread. Whatever it does
/// counts into the tick's time, and (in the allocation test) its allocations into the tick's.
pub trait TickHook {
    /// After the wake-up, before the drain.
    fn before_drain(&mut self, _tick: &TickStart) {}

    /// After the tick's work, with its record.
    fn after_tick(&mut self, _record: &TickRecord) {}
}

/// No hook.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoHook;

impl TickHook for NoHook {}
