//! Wheel odometry: the three wheels' tick counts to the body twist, through the kinematics in
//! `model` (the single source of truth for the wheel geometry).
//!
//! Rates come from the difference of consecutive counts (one 10 ms interval at 100 Hz): at
//! 2048 ticks/rev a tick is 3.07 mrad, so quantisation adds σ = q/(√6·Δt) = 0.13 rad/s per wheel,
//! about the wheels' own rate noise (0.1 rad/s), and 5 mm/s to the body speed, far below the
//! 0.1 m/s the robot EKF assumes (`wheel_odom_variance`). A longer window would lower it further
//! but delay the twist the controller acts on; one interval is the better trade here.
//!
//! A step no wheel can make (faster than `max_wheel_rate` plus one tick of quantisation) is an
//! outlier: a glitched count, a bit flip (issue 18 item 3). It is dropped and counted, and the
//! next step is taken from the last good count, so one bad sample costs one interval. If
//! [`REBASE_AFTER`] steps in a row are outliers, the counts themselves jumped (a counter reset
//! or offset that stays), and differencing starts over from the newest count. The reference has no
//! such check (its Gazebo encoders cannot glitch); the limit is far above any rate the motors
//! reach, so a sound stream is never touched.

use std::f64::consts::TAU;

use model::kinematics::OmniKinematics;
use nalgebra::{Matrix3, Vector3};
use publishers::msg::encoders::WheelEncoders;

/// Consecutive outlier steps after which the newest count becomes the new base.
pub const REBASE_AFTER: u32 = 3;

/// Differentiates wheel tick counts into the body twist.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WheelOdometry {
    kinematics: OmniKinematics,
    /// Radians per tick.
    tick: f64,
    /// Variance of each wheel's measured rate from its own noise, (rad/s)².
    rate_noise_var: f64,
    /// Forward kinematics as a matrix, built through `kinematics` once, for the covariance.
    wheels_to_body: Matrix3<f64>,
    /// Fastest a wheel can turn, rad/s.
    max_wheel_rate: f64,
    previous: Option<(u64, [i64; 3])>,
    last_cov: [f64; 9],
    /// Outlier steps dropped so far, and how many of the latest steps in a row were outliers.
    outliers: u64,
    outliers_in_a_row: u32,
}

impl WheelOdometry {
    /// `ticks_per_rev` per wheel revolution (0 is taken as 1); `rate_noise_var` is the variance
    /// of each wheel's rate noise, (rad/s)² (`sensors.wheel_encoders.rate_noise`²), used only
    /// for [`WheelOdometry::twist_covariance`]; a step faster than `max_wheel_rate` (rad/s) is an
    /// outlier.
    pub fn new(
        kinematics: OmniKinematics,
        ticks_per_rev: u32,
        rate_noise_var: f64,
        max_wheel_rate: f64,
    ) -> Self {
        let column = |i: usize| {
            let mut e = Vector3::zeros();
            e[i] = 1.0;
            kinematics.body_twist_from_wheel_rates(&e)
        };
        let wheels_to_body = Matrix3::from_columns(&[column(0), column(1), column(2)]);
        Self {
            kinematics,
            tick: TAU / f64::from(ticks_per_rev.max(1)),
            rate_noise_var: if rate_noise_var.is_finite() {
                rate_noise_var.max(0.0)
            } else {
                0.0
            },
            wheels_to_body,
            max_wheel_rate,
            previous: None,
            last_cov: [0.0; 9],
            outliers: 0,
            outliers_in_a_row: 0,
        }
    }

    /// Outlier steps dropped so far.
    pub fn outliers(&self) -> u64 {
        self.outliers
    }

    /// The stamp and body twist [vx, vy, ω] over the interval ending at `msg`. `None` on the
    /// first message, on a repeated stamp (ignored), when the stamp goes backwards (the
    /// encoders restarted: differencing starts over from this message) and on an outlier step.
    pub fn update(&mut self, msg: &WheelEncoders) -> Option<(u64, [f64; 3])> {
        let (stamp, ticks) = (msg.header.stamp_ns, msg.ticks);
        let Some((t0, c0)) = self.previous else {
            self.previous = Some((stamp, ticks));
            return None;
        };
        if stamp == t0 {
            return None;
        }
        if stamp < t0 {
            self.previous = Some((stamp, ticks));
            self.outliers_in_a_row = 0;
            return None;
        }
        let dt = (stamp - t0) as f64 * 1e-9;
        // i128: a difference of two i64 counts cannot overflow.
        let rate = |i: usize| (i128::from(ticks[i]) - i128::from(c0[i])) as f64 * self.tick / dt;
        let rates = Vector3::new(rate(0), rate(1), rate(2));
        // One tick over the interval is quantisation, not motion.
        let limit = self.max_wheel_rate + self.tick / dt;
        if rates.iter().any(|r| r.abs() > limit) {
            self.outliers += 1;
            self.outliers_in_a_row += 1;
            if self.outliers_in_a_row >= REBASE_AFTER {
                self.previous = Some((stamp, ticks));
                self.outliers_in_a_row = 0;
            }
            return None;
        }
        self.previous = Some((stamp, ticks));
        self.outliers_in_a_row = 0;
        let twist = self.kinematics.body_twist_from_wheel_rates(&rates);
        let wheel_var = self.tick * self.tick / (6.0 * dt * dt) + self.rate_noise_var;
        let cov = self.wheels_to_body * self.wheels_to_body.transpose() * wheel_var;
        for i in 0..3 {
            for j in 0..3 {
                self.last_cov[i * 3 + j] = 0.5 * (cov[(i, j)] + cov[(j, i)]);
            }
        }
        Some((stamp, [twist.x, twist.y, twist.z]))
    }

    /// Covariance of the last twist, row-major 3×3: each wheel's rate variance (quantisation of
    /// the tick difference, q²/(6Δt²), plus its noise) through the forward kinematics. For
    /// diagnostics; the robot EKF uses the configured `wheel_odom_variance`.
    pub fn twist_covariance(&self) -> [f64; 9] {
        self.last_cov
    }
}

#[cfg(test)]
mod tests {
    use model::config::{Config, Scenario};
    use publishers::Header;

    use super::*;

    fn msg(stamp_ns: u64, ticks: [i64; 3]) -> WheelEncoders {
        WheelEncoders {
            header: Header { stamp_ns, seq: 0 },
            ticks,
        }
    }

    #[test]
    fn ticks_of_a_known_twist_give_it_back() {
        let cfg = Config::default_for(Scenario::Hh);
        let k = OmniKinematics::from_config(&cfg.robot);
        let mut odo = WheelOdometry::new(k, 2048, 0.01, 80.0);
        let twist = Vector3::new(0.4, -0.2, 0.7);
        let rates = k.wheel_rates_from_body(&twist);
        let tick = TAU / 2048.0;
        assert_eq!(odo.update(&msg(0, [0; 3])), None);
        // 1 s of motion, so quantisation is below 1 tick/s.
        let ticks = [0, 1, 2].map(|i| (rates[i] / tick).round() as i64);
        let (stamp, got) = odo.update(&msg(1_000_000_000, ticks)).unwrap();
        assert_eq!(stamp, 1_000_000_000);
        for i in 0..3 {
            assert!((got[i] - twist[i]).abs() < 2e-3, "{got:?}");
        }
        // Rest.
        let (_, rest) = odo.update(&msg(1_010_000_000, ticks)).unwrap();
        assert_eq!(rest, [0.0; 3]);
        // The covariance is the kinematics' J·diag(σ²)·Jᵀ.
        let var = tick * tick / (6.0 * 1e-4) + 0.01;
        let cov = odo.twist_covariance();
        let j00 = k
            .body_twist_from_wheel_rates(&Vector3::new(1.0, 0.0, 0.0))
            .x;
        let j01 = k
            .body_twist_from_wheel_rates(&Vector3::new(0.0, 1.0, 0.0))
            .x;
        let j02 = k
            .body_twist_from_wheel_rates(&Vector3::new(0.0, 0.0, 1.0))
            .x;
        assert!((cov[0] - var * (j00 * j00 + j01 * j01 + j02 * j02)).abs() < 1e-15);
        assert!(cov[0] > 0.0 && cov[4] > 0.0 && cov[8] > 0.0);
    }

    #[test]
    fn repeated_and_backward_stamps_yield_nothing() {
        let k = OmniKinematics::new(0.04, 0.17);
        let mut odo = WheelOdometry::new(k, 2048, 0.0, 80.0);
        odo.update(&msg(100, [0; 3]));
        assert_eq!(odo.update(&msg(100, [5; 3])), None);
        assert_eq!(odo.update(&msg(50, [5; 3])), None);
        let (_, t) = odo.update(&msg(50 + 10_000_000, [5; 3])).unwrap();
        assert_eq!(t, [0.0; 3]);
        // The largest possible step is no motion a wheel can make: dropped, not overflowed.
        assert_eq!(
            odo.update(&msg(50 + 20_000_000, [i64::MAX, i64::MIN, 0])),
            None
        );
        assert_eq!(odo.outliers(), 1);
    }

    /// 40 rad/s on wheel 0 (the motors' limit) for `n` 10 ms steps from `t0` and `c0`.
    fn drive(odo: &mut WheelOdometry, t0: u64, c0: i64, n: u64) -> Vec<Option<(u64, [f64; 3])>> {
        let per_step = (40.0 * 0.01 / (TAU / 2048.0)).round() as i64;
        (1..=n)
            .map(|k| {
                let c = c0 + per_step * k as i64;
                odo.update(&msg(t0 + k * 10_000_000, [c, 0, 0]))
            })
            .collect()
    }

    #[test]
    fn a_glitched_count_costs_one_interval_and_is_counted() {
        let k = OmniKinematics::new(0.04, 0.17);
        let mut odo = WheelOdometry::new(k, 2048, 0.0, 80.0);
        // Every step at the motors' own limit is motion.
        assert!(
            drive(&mut odo, 0, 0, 10)
                .iter()
                .skip(1)
                .all(Option::is_some)
        );
        assert_eq!(odo.outliers(), 0);
        let (t_good, c_good) = (100_000_000, 10 * 130);
        // 10⁹ ticks added to one sample (issue 18 item 3).
        assert_eq!(
            odo.update(&msg(
                t_good + 10_000_000,
                [c_good + 130 + 1_000_000_000, 0, 0]
            )),
            None
        );
        assert_eq!(odo.outliers(), 1);
        // The next sample is differenced against the last good one, over two intervals.
        let (stamp, twist) = odo
            .update(&msg(t_good + 20_000_000, [c_good + 260, 0, 0]))
            .unwrap();
        assert_eq!(stamp, t_good + 20_000_000);
        let rates = k.wheel_rates_from_body(&Vector3::new(twist[0], twist[1], twist[2]));
        assert!(
            (rates[0] - 130.0 * TAU / 2048.0 / 0.01).abs() < 1e-9,
            "{rates:?}"
        );
        assert_eq!(odo.outliers(), 1);
    }

    #[test]
    fn a_jump_that_stays_becomes_the_new_base() {
        let k = OmniKinematics::new(0.04, 0.17);
        let mut odo = WheelOdometry::new(k, 2048, 0.0, 80.0);
        drive(&mut odo, 0, 0, 5);
        // From 60 ms on, every count is offset by 10⁶ ticks.
        let after = drive(&mut odo, 50_000_000, 5 * 130 + 1_000_000, 6);
        let rejected = u32::try_from(after.iter().take_while(|s| s.is_none()).count()).unwrap();
        assert_eq!(rejected, REBASE_AFTER, "{after:?}");
        assert!(after[rejected as usize..].iter().all(Option::is_some));
        assert_eq!(odo.outliers(), u64::from(REBASE_AFTER));
    }
}
