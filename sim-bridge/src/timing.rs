//! When a sensor's sample is due on the 1 ms physics clock.
//!
//! # The rule
//! A sensor at `rate` Hz has nominal sample times t₀ + k/rate for k = 1, 2, … (t₀ is the node's
//! start time, before the first step, when nothing is sampled). Sample k is produced at the
//! physics step nearest its nominal time, step n_k = ⌊1000·k/rate + ½⌋ (a tie goes to the later
//! step), and carries that step's time t₀ + n_k ms as its stamp (IMUs add their timestamp jitter).
//! So a 150 Hz IMU samples at 7, 13, 20, 27, 33, 40 ms…: never drifting from its nominal rate, and
//! never more than half a step from its nominal time. Rates up to 1000 Hz give at most one sample
//! per step.

/// The due-rule of one sensor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SampleClock {
    rate_hz: f64,
    /// The next sample's index k.
    next_k: u64,
    /// The step at which sample `next_k` is due.
    next_step: u64,
}

impl SampleClock {
    /// A clock for `rate_hz` (> 0 and at most 1000).
    pub fn new(rate_hz: f64) -> Self {
        let mut clock = Self {
            rate_hz,
            next_k: 1,
            next_step: 0,
        };
        clock.next_step = clock.step_of(1);
        clock
    }

    /// The step (1 ms after t₀ is step 1) at which sample `k` is due.
    pub fn step_of(&self, k: u64) -> u64 {
        (k as f64 * 1000.0 / self.rate_hz + 0.5).floor() as u64
    }

    /// Whether a sample is due at step `step`; if so, the clock moves on to the next sample.
    /// Steps must be handed in increasing order.
    pub fn due(&mut self, step: u64) -> bool {
        if step < self.next_step {
            return false;
        }
        self.next_k += 1;
        self.next_step = self.step_of(self.next_k);
        true
    }

    /// Samples produced so far.
    pub fn produced(&self) -> u64 {
        self.next_k - 1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn due_steps(rate: f64, steps: u64) -> Vec<u64> {
        let mut clock = SampleClock::new(rate);
        (1..=steps).filter(|&n| clock.due(n)).collect()
    }

    #[test]
    fn samples_land_on_the_step_nearest_their_nominal_time() {
        assert_eq!(due_steps(150.0, 41), [7, 13, 20, 27, 33, 40]);
        assert_eq!(due_steps(15.0, 200), [67, 133, 200]);
        assert_eq!(due_steps(100.0, 30), [10, 20, 30]);
        assert_eq!(due_steps(1000.0, 3), [1, 2, 3]);
        // 2.5 ms is a tie: the later step.
        assert_eq!(due_steps(400.0, 10), [3, 5, 8, 10]);
    }

    #[test]
    fn the_rate_never_drifts() {
        let mut clock = SampleClock::new(150.0);
        let produced = (1..=3_600_000u64).filter(|&n| clock.due(n)).count();
        assert_eq!(produced, 150 * 3600);
        assert_eq!(clock.produced(), 150 * 3600);
    }
}
