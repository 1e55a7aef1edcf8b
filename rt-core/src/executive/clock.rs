//! The executive's clock: `CLOCK_MONOTONIC` in nanoseconds, and sleeping until an absolute instant
//! on it (`clock_nanosleep` with `TIMER_ABSTIME`), so that a late wake-up never shifts the
//! schedule (reference §2.3).
//!
//! `CLOCK_MONOTONIC` is slewed by NTP but never jumps. Messages of a real-time run carry stamps on
//! this clock too, so an input's age is a plain difference.

/// Now on `CLOCK_MONOTONIC`, ns. A `fn() -> u64`, so it can be the NMPC's
/// [`WallDeadline::now_ns`](crate::nmpc::WallDeadline).
pub fn now_ns() -> u64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid timespec to write; CLOCK_MONOTONIC exists on every Linux.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts) };
    debug_assert_eq!(rc, 0, "clock_gettime(CLOCK_MONOTONIC) cannot fail");
    ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
}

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

/// Sleeps until `CLOCK_MONOTONIC` reaches `deadline_ns`; returns at once if it already has.
/// An interrupting signal restarts the sleep towards the same absolute instant, which cannot
/// drift. Returns the error number of any other failure (there is none for a valid deadline).
pub fn sleep_until_ns(deadline_ns: u64) -> Result<(), i32> {
    let ts = libc::timespec {
        tv_sec: (deadline_ns / 1_000_000_000) as libc::time_t,
        tv_nsec: (deadline_ns % 1_000_000_000) as libc::c_long,
    };
    loop {
        // SAFETY: `ts` is a valid timespec; the remainder pointer may be null with TIMER_ABSTIME.
        // It returns the error number rather than setting errno.
        let rc = unsafe {
            libc::clock_nanosleep(
                libc::CLOCK_MONOTONIC,
                libc::TIMER_ABSTIME,
                &ts,
                std::ptr::null_mut(),
            )
        };
        match rc {
            0 => return Ok(()),
            libc::EINTR => continue,
            e => return Err(e),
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
