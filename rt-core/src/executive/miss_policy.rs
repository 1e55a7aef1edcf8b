//! What the loop publishes after consecutive deadline misses (DESIGN §2): the fresh command while
//! the loop keeps time; after `miss_hold_count` misses in a row, the last command published on
//! time-keeping ticks again (hold); after `miss_safe_stop_count`, zero (safe stop), until a tick
//! meets its deadline.
//!
//! The node runs every executed tick whatever the mode (its filters, plan follower and NMPC warm
//! start stay on the real time line, and a replay runs it identically); the mode only chooses the
//! command that goes out. A tick's mode is decided from the misses of the ticks before it, since
//! its own deadline is known only once it has published.

/// Which command a tick publishes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
#[repr(u32)]
pub enum Mode {
    /// The command the node computed this tick.
    Normal = 0,
    /// The last command published in [`Mode::Normal`], republished with this tick's header.
    Hold = 1,
    /// Zero wheel and joint rates.
    SafeStop = 2,
}

impl Mode {
    pub fn name(self) -> &'static str {
        match self {
            Mode::Normal => "normal",
            Mode::Hold => "hold",
            Mode::SafeStop => "safe_stop",
        }
    }
}

/// Counts consecutive misses and maps them to a [`Mode`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MissPolicy {
    hold_after: u32,
    stop_after: u32,
    consecutive: u32,
}

impl MissPolicy {
    /// Hold after `hold_after` consecutive misses, stop after `stop_after` (1 ≤ hold ≤ stop, as the
    /// config validates).
    pub fn new(hold_after: u32, stop_after: u32) -> Self {
        assert!(
            1 <= hold_after && hold_after <= stop_after,
            "need 1 ≤ miss_hold_count ≤ miss_safe_stop_count"
        );
        Self {
            hold_after,
            stop_after,
            consecutive: 0,
        }
    }

    /// The mode of the tick about to run.
    pub fn mode(&self) -> Mode {
        if self.consecutive >= self.stop_after {
            Mode::SafeStop
        } else if self.consecutive >= self.hold_after {
            Mode::Hold
        } else {
            Mode::Normal
        }
    }

    /// A tick ended: a miss extends the run of misses, a met deadline ends it.
    pub fn tick_ended(&mut self, missed: bool) {
        self.consecutive = if missed {
            self.consecutive.saturating_add(1)
        } else {
            0
        };
    }

    /// Misses in a row up to the last tick.
    pub fn consecutive_misses(&self) -> u32 {
        self.consecutive
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn misses_in_a_row_hold_then_stop_and_one_met_deadline_recovers() {
        let mut p = MissPolicy::new(3, 10);
        let mut modes = Vec::new();
        for _ in 0..12 {
            modes.push(p.mode());
            p.tick_ended(true);
        }
        modes.push(p.mode());
        p.tick_ended(false);
        modes.push(p.mode());
        use Mode::*;
        assert_eq!(
            modes,
            [
                Normal, Normal, Normal, Hold, Hold, Hold, Hold, Hold, Hold, Hold, SafeStop,
                SafeStop, SafeStop, Normal
            ]
        );
    }

    #[test]
    fn a_met_deadline_resets_the_count() {
        let mut p = MissPolicy::new(2, 4);
        p.tick_ended(true);
        p.tick_ended(false);
        p.tick_ended(true);
        assert_eq!(p.mode(), Mode::Normal);
        p.tick_ended(true);
        assert_eq!(p.mode(), Mode::Hold);
        assert_eq!(p.consecutive_misses(), 2);
    }
}
