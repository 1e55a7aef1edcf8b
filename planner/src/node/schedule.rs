//! Fixed-rate output schedules on the executive's clock, and output headers.

use publishers::header::Header;

/// Due at the first step, then every `period_ns` (missed slots are skipped, not made up).
#[derive(Debug, Clone, Copy)]
pub struct Schedule {
    period_ns: u64,
    next_ns: Option<u64>,
}

impl Schedule {
    /// Every `period_ns` (at least 1 ns).
    pub fn every(period_ns: u64) -> Self {
        Self {
            period_ns: period_ns.max(1),
            next_ns: None,
        }
    }

    /// At `rate_hz`.
    pub fn hz(rate_hz: f64) -> Self {
        // Config validation keeps rates positive; clamp so a tiny rate cannot make a zero period.
        let period = (1.0e9 / rate_hz).round();
        Self::every(if period.is_finite() && period >= 1.0 {
            period as u64
        } else {
            1
        })
    }

    /// Whether it is due at `now`; if so, schedules the next one.
    pub fn due(&mut self, now: u64) -> bool {
        match self.next_ns {
            Some(next) if now < next => false,
            Some(next) => {
                let missed = (now - next) / self.period_ns;
                self.next_ns = Some(next + (missed + 1) * self.period_ns);
                true
            }
            None => {
                self.next_ns = Some(now.saturating_add(self.period_ns));
                true
            }
        }
    }

    /// Whether it would be due at `now`, without consuming the slot.
    pub fn is_due(&self, now: u64) -> bool {
        self.next_ns.is_none_or(|next| now >= next)
    }
}

/// The header of the next message on an output: stamped `now`, sequence `*seq` (then advanced).
pub fn next_header(now: u64, seq: &mut u64) -> Header {
    let header = Header {
        stamp_ns: now,
        seq: *seq,
    };
    *seq += 1;
    header
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_schedule_skips_missed_slots_instead_of_bursting() {
        let mut s = Schedule::every(100);
        assert!(s.due(5));
        assert!(!s.due(104));
        assert!(s.due(105));
        // 3.5 periods late: one firing, the next slot is the first one after now.
        assert!(s.due(455));
        assert!(!s.due(504));
        assert!(s.due(505));
    }

    #[test]
    fn headers_count_up() {
        let mut seq = 7;
        assert_eq!(
            next_header(10, &mut seq),
            Header {
                stamp_ns: 10,
                seq: 7
            }
        );
        assert_eq!(next_header(20, &mut seq).seq, 8);
        assert_eq!(seq, 9);
    }
}
