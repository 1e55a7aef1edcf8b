//! The fixed-rate schedule: release k at `t0 + k·period`, computed, never accumulated from sleeps;
//! after an overrun every release already past is skipped (counted, never bursted), so the loop
//! keeps its phase (ros2_control's overrun rule, reference §2.1).

/// Releases of a fixed-rate loop, and which one comes next.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Schedule {
    t0_ns: u64,
    period_ns: u64,
    /// Index of the next release to run.
    next: u64,
}

/// What [`Schedule::after_tick`] decided about the tick that just ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Advance {
    /// The tick ended after the next release (a deadline miss).
    pub missed: bool,
    /// Releases passed over because they were already in the past when the tick ended.
    pub skipped: u64,
    /// Index of the release the loop sleeps until next.
    pub next_index: u64,
}

impl Schedule {
    /// Release 0 at `t0_ns`, one every `period_ns` (> 0).
    pub fn new(t0_ns: u64, period_ns: u64) -> Self {
        assert!(period_ns > 0, "a schedule needs a positive period");
        Self {
            t0_ns,
            period_ns,
            next: 0,
        }
    }

    pub fn period_ns(&self) -> u64 {
        self.period_ns
    }

    /// Time of release `k`, ns.
    pub fn release_ns(&self, k: u64) -> u64 {
        self.t0_ns + k * self.period_ns
    }

    /// Index of the next release to run.
    pub fn next_index(&self) -> u64 {
        self.next
    }

    /// The tick released at [`next_index`](Self::next_index) ended at `end_ns`. Its deadline is
    /// the following release: a tick ending at or before it meets it, and the loop runs that
    /// release next. A tick ending after it missed it, and every release before `end_ns` is
    /// skipped: the next tick runs at the first release after `end_ns`. So a skip happens exactly
    /// when a deadline is missed, and at least one release is skipped then.
    pub fn after_tick(&mut self, end_ns: u64) -> Advance {
        let following = self.next + 1;
        let missed = end_ns > self.release_ns(following);
        let next_index = if !missed {
            following
        } else {
            // The first k with t0 + k·period > end.
            (end_ns - self.t0_ns) / self.period_ns + 1
        };
        let skipped = next_index - following;
        self.next = next_index;
        Advance {
            missed,
            skipped,
            next_index,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_tick_within_its_period_moves_to_the_next_release() {
        let mut s = Schedule::new(1_000, 100);
        assert_eq!(s.release_ns(0), 1_000);
        let a = s.after_tick(1_050);
        assert_eq!(
            a,
            Advance {
                missed: false,
                skipped: 0,
                next_index: 1
            }
        );
        assert_eq!(s.release_ns(s.next_index()), 1_100);
    }

    #[test]
    fn an_overrun_skips_every_past_release_and_keeps_the_phase() {
        let mut s = Schedule::new(0, 10);
        // Released at 0, ends at 55: releases 1..=5 (10..50) are past, the next is 6 (60).
        let a = s.after_tick(55);
        assert_eq!(
            a,
            Advance {
                missed: true,
                skipped: 5,
                next_index: 6
            }
        );
        assert_eq!(s.release_ns(6), 60);
        // Ending exactly on the next release meets it: that release runs next, at once.
        let a = s.after_tick(70);
        assert_eq!(
            a,
            Advance {
                missed: false,
                skipped: 0,
                next_index: 7
            }
        );
        // Ending just after the next release: a miss that skips exactly that one.
        let a = s.after_tick(81);
        assert_eq!(
            a,
            Advance {
                missed: true,
                skipped: 1,
                next_index: 9
            }
        );
    }
}
