//! The camera-joint encoder: tick counts to the joint angle γ and its rate γ̇, with the variance
//! the tick quantisation gives the rate.
//!
//! At 1000 ticks/rev one tick is q = 6.28 mrad. Each count is the true angle quantised to a tick,
//! its error uniform over one tick (variance q²/12), so the difference of two counts has
//! variance q²/6, and a rate over Δt has variance q²/(6Δt²): σ = 0.26 rad/s over one 10 ms
//! interval. The rate is therefore taken over the last [`WINDOW`] intervals (40 ms at 100 Hz),
//! σ = 0.064 rad/s, comparable to the differential IMU's 0.1 rad/s. The price is that the rate is
//! the mean over the window, lagging the instantaneous rate by half of it: 20 ms × γ̈, 0.02 rad/s
//! at 1 rad/s², well inside that σ. Samples older than [`MAX_SPAN_NS`] are left out of the
//! window, so that after a gap in the stream the rate is not an average over the gap.
//!
//! That σ is not the rate's weight in the camera EKF: the error of one window is the error of its
//! two end counts, so it cancels in the rates' integral rather than adding up, and the EKF fuses
//! the rate at the sensor's own `encoder_variance`, as the reference did (issue 17).
//!
//! A step faster than the joint can turn (`max_joint_rate` plus a tick) is an outlier, dropped and
//! counted; after [`REBASE_AFTER`](super::wheel_odometry::REBASE_AFTER) in a row the window starts
//! over from the newest count, as wheel odometry does (issue 18 item 3; the reference has no such
//! check). A rebased count keeps its offset in `angle`, which is why only the rate is fused.

use std::f64::consts::TAU;

use publishers::msg::encoders::CameraEncoder;

use super::wheel_odometry::REBASE_AFTER;

/// Intervals the rate is differenced over, at most.
pub const WINDOW: usize = 4;
/// Oldest a past sample may be and still start the window, ns (4 intervals at 100 Hz plus
/// margin for jitter); the previous sample is always used, however old.
pub const MAX_SPAN_NS: u64 = 50_000_000;

/// The joint's angle and rate at one encoder sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EncoderSample {
    /// The sample's stamp, ns.
    pub stamp_ns: u64,
    /// γ = ticks·2π/ticks_per_rev, rad, unwrapped (counts never wrap).
    pub angle: f64,
    /// Mean rate over the window ending at `stamp_ns`, rad/s.
    pub rate: f64,
    /// Variance of `rate` from quantisation if it were white noise, q²/(6Δt²), (rad/s)². The
    /// camera EKF does not fuse it: the error telescopes over consecutive windows instead of
    /// accumulating (see `CameraEkf::fuse_encoder`).
    pub rate_var: f64,
    /// Variance of `angle` from quantisation, q²/12, rad². The camera EKF adds the configured
    /// `encoder_variance` to it as well.
    pub angle_var: f64,
}

/// Differentiates camera-joint tick counts.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CameraEncoderRate {
    /// Radians per tick.
    tick: f64,
    /// The last WINDOW + 1 samples (stamp, ticks), oldest first; `len` of them are valid.
    ring: [(u64, i64); WINDOW + 1],
    len: usize,
    /// Fastest the joint can turn, rad/s.
    max_joint_rate: f64,
    outliers: u64,
    outliers_in_a_row: u32,
}

impl CameraEncoderRate {
    /// An encoder with `ticks_per_rev` ticks per joint revolution (0 is taken as 1), on a joint
    /// that turns at most `max_joint_rate` rad/s.
    pub fn new(ticks_per_rev: u32, max_joint_rate: f64) -> Self {
        Self {
            tick: TAU / f64::from(ticks_per_rev.max(1)),
            ring: [(0, 0); WINDOW + 1],
            len: 0,
            max_joint_rate,
            outliers: 0,
            outliers_in_a_row: 0,
        }
    }

    /// Outlier steps dropped so far.
    pub fn outliers(&self) -> u64 {
        self.outliers
    }

    /// The sample for `msg`. `None` on the first message, on a repeated stamp (ignored), and when
    /// the stamp goes backwards (the encoder restarted: differencing starts over from it).
    pub fn update(&mut self, msg: &CameraEncoder) -> Option<EncoderSample> {
        let (stamp, ticks) = (msg.header.stamp_ns, msg.ticks);
        if self.len > 0 {
            let newest = self.ring[self.len - 1].0;
            if stamp == newest {
                return None;
            }
            if stamp < newest {
                self.len = 0;
                self.outliers_in_a_row = 0;
            }
        }
        if self.len > 0 {
            let (t0, c0) = self.ring[self.len - 1];
            let dt = (stamp - t0) as f64 * 1e-9;
            let step = (i128::from(ticks) - i128::from(c0)).unsigned_abs() as f64 * self.tick;
            // One tick over the interval is quantisation, not motion.
            if step > self.max_joint_rate * dt + self.tick {
                self.outliers += 1;
                self.outliers_in_a_row += 1;
                if self.outliers_in_a_row < REBASE_AFTER {
                    return None;
                }
                self.len = 0;
            }
        }
        self.outliers_in_a_row = 0;
        if self.len == WINDOW + 1 {
            self.ring.copy_within(1.., 0);
            self.len -= 1;
        }
        self.ring[self.len] = (stamp, ticks);
        self.len += 1;
        if self.len < 2 {
            return None;
        }
        // The oldest sample within the span, but at least the previous one.
        let newest = self.len - 1;
        let start = (0..newest)
            .find(|&i| stamp - self.ring[i].0 <= MAX_SPAN_NS)
            .unwrap_or(newest - 1);
        let (t0, c0) = self.ring[start];
        let dt = (stamp - t0) as f64 * 1e-9;
        // i128: a difference of two i64 counts cannot overflow.
        let dticks = (i128::from(ticks) - i128::from(c0)) as f64;
        Some(EncoderSample {
            stamp_ns: stamp,
            angle: ticks as f64 * self.tick,
            rate: dticks * self.tick / dt,
            rate_var: self.tick * self.tick / (6.0 * dt * dt),
            angle_var: self.tick * self.tick / 12.0,
        })
    }
}

#[cfg(test)]
mod tests {
    use publishers::Header;

    use super::*;

    fn msg(stamp_ns: u64, ticks: i64) -> CameraEncoder {
        CameraEncoder {
            header: Header { stamp_ns, seq: 0 },
            ticks,
        }
    }

    const MS: u64 = 1_000_000;

    #[test]
    fn rate_is_differenced_over_the_window() {
        let mut e = CameraEncoderRate::new(1000, 2.0);
        let q = TAU / 1000.0;
        assert_eq!(e.update(&msg(0, 0)), None);
        // One interval: 3 ticks in 10 ms.
        let s = e.update(&msg(10 * MS, 3)).unwrap();
        assert!((s.rate - 3.0 * q / 0.01).abs() < 1e-12);
        assert!((s.rate_var - q * q / 6.0 / 1e-4).abs() < 1e-12);
        assert!((s.angle - 3.0 * q).abs() < 1e-15);
        for k in 2..=6 {
            e.update(&msg(k * 10 * MS, 3 * k as i64)).unwrap();
        }
        // Four intervals back: the ring now holds (30 ms, 9) … (70 ms, 22).
        let s = e.update(&msg(70 * MS, 22)).unwrap();
        assert!(
            (s.rate - (22.0 - 9.0) * q / 0.04).abs() < 1e-12,
            "{}",
            s.rate
        );
        assert!((s.rate_var - q * q / 6.0 / 0.0016).abs() < 1e-12);
        // The window's σ is the single interval's over 4.
        assert!((s.rate_var.sqrt() - 0.0641).abs() < 1e-3);
    }

    #[test]
    fn a_gap_shrinks_the_window_and_a_restart_starts_over() {
        let mut e = CameraEncoderRate::new(1000, 2.0);
        let q = TAU / 1000.0;
        for k in 0..5 {
            e.update(&msg(k * 10 * MS, k as i64));
        }
        // 200 ms gap: only the previous sample is used.
        let s = e.update(&msg(240 * MS, 14)).unwrap();
        assert!((s.rate - 10.0 * q / 0.2).abs() < 1e-12);
        // Repeated stamp: ignored.
        assert_eq!(e.update(&msg(240 * MS, 99)), None);
        // Backwards: restart.
        assert_eq!(e.update(&msg(5 * MS, 0)), None);
        let s = e.update(&msg(15 * MS, -2)).unwrap();
        assert!((s.rate + 2.0 * q / 0.01).abs() < 1e-12);
    }

    #[test]
    fn extreme_counts_stay_finite() {
        let mut e = CameraEncoderRate::new(1000, 2.0);
        e.update(&msg(0, i64::MIN));
        // The largest step is an outlier; once it stays, it is the new base.
        for k in 1..u64::from(REBASE_AFTER) {
            assert_eq!(e.update(&msg(k * MS, i64::MAX)), None);
        }
        assert_eq!(e.update(&msg(10 * MS, i64::MAX)), None);
        let s = e.update(&msg(20 * MS, i64::MAX)).unwrap();
        assert!(s.rate.is_finite() && s.angle.is_finite() && s.rate_var.is_finite());
        assert_eq!(e.outliers(), u64::from(REBASE_AFTER));
        let mut zero = CameraEncoderRate::new(0, 2.0);
        zero.update(&msg(0, 0));
        assert!(zero.update(&msg(MS, 1)).unwrap().rate.is_finite());
    }

    #[test]
    fn a_glitched_count_is_dropped_and_the_window_goes_on() {
        let mut e = CameraEncoderRate::new(1000, 2.0);
        let q = TAU / 1000.0;
        for k in 0..5 {
            e.update(&msg(k * 10 * MS, k as i64));
        }
        assert_eq!(e.update(&msg(50 * MS, 1_000_000_005)), None);
        assert_eq!(e.outliers(), 1);
        // The glitch never entered the window: 1 tick per 10 ms throughout.
        let s = e.update(&msg(60 * MS, 6)).unwrap();
        assert!((s.rate - q / 0.01).abs() < 1e-9, "{}", s.rate);
    }
}
