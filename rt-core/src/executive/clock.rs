//! The executive's clock: `CLOCK_MONOTONIC` in nanoseconds, and sleeping until an absolute instant
//! on it (`clock_nanosleep` with `TIMER_ABSTIME`), so that a late wake-up never shifts the
//! schedule (reference §2.3).
//!
//! `CLOCK_MONOTONIC` is slewed by NTP but never jumps. Messages of a real-time run carry stamps on
//! this clock too, so an input's age is a plain difference.

/// Where a tick takes its time from: the wall clock in real time, or the executive's simulated
/// instant in lockstep (every reading of the tick is then that instant, so nothing it records
/// depends on the machine).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TickTime {
    /// `CLOCK_MONOTONIC`, read each time.
    Wall,
    /// A fixed simulated instant, ns.
    Simulated(u64),
}

impl TickTime {
    /// Now, by this source.
    pub fn now_ns(self) -> u64 {
        match self {
            TickTime::Wall => now_ns(),
            TickTime::Simulated(t) => t,
        }
    }
}

/// Now on `CLOCK_MONOTONIC`, ns (every process's clock, [`publishers::process::monotonic_ns`]). A
/// `fn() -> u64`, so it can be the NMPC's [`WallDeadline::now_ns`](crate::nmpc::WallDeadline).
pub fn now_ns() -> u64 {
    publishers::process::monotonic_ns()
}

/// Sleeps until `CLOCK_MONOTONIC` reaches `deadline_ns`; returns at once if it already has.
/// An interrupting signal restarts the sleep towards the same absolute instant, which cannot
/// drift. Returns the error number of any other failure (there is none for a valid deadline).
pub fn sleep_until_ns(deadline_ns: u64) -> Result<(), i32> {
    loop {
        match publishers::process::sleep_until_ns(deadline_ns) {
            Err(libc::EINTR) => continue,
            other => return other,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_clock_never_goes_back_and_a_past_deadline_returns_at_once() {
        let a = now_ns();
        sleep_until_ns(a.saturating_sub(1_000_000)).unwrap();
        sleep_until_ns(0).unwrap();
        let b = now_ns();
        assert!(b >= a);
        let target = b + 200_000;
        sleep_until_ns(target).unwrap();
        assert!(now_ns() >= target, "an absolute sleep returned early");
    }
}
