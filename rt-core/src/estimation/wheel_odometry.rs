//! Wheel odometry: the three wheels' tick counts to the body twist, through the kinematics in
//! `model` (the single source of truth for the wheel geometry).
//!
//! Rates come from the difference of consecutive counts (one 10 ms interval at 100 Hz): at
//! 2048 ticks/rev a tick is 3.07 mrad, so quantisation adds σ = q/(√6·Δt) = 0.13 rad/s per wheel,
//! about the wheels' own rate noise (0.1 rad/s), and 5 mm/s to the body speed, far below the
//! 0.1 m/s the robot EKF assumes (`wheel_odom_variance`). A longer window would lower it further
//! but delay the twist the controller acts on; one interval is the better trade here.

use std::f64::consts::TAU;

use model::kinematics::OmniKinematics;
use nalgebra::{Matrix3, Vector3};
use publishers::msg::encoders::WheelEncoders;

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
    previous: Option<(u64, [i64; 3])>,
    last_cov: [f64; 9],
}

impl WheelOdometry {
    /// `ticks_per_rev` per wheel revolution (0 is taken as 1); `rate_noise_var` is the variance
    /// of each wheel's rate noise, (rad/s)² (`sensors.wheel_encoders.rate_noise`²), used only
    /// for [`WheelOdometry::twist_covariance`].
    pub fn new(kinematics: OmniKinematics, ticks_per_rev: u32, rate_noise_var: f64) -> Self {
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
            previous: None,
            last_cov: [0.0; 9],
        }
    }

    /// The stamp and body twist [vx, vy, ω] over the interval ending at `msg`. `None` on the
    /// first message, on a repeated stamp (ignored) and when the stamp goes backwards (the
    /// encoders restarted: differencing starts over from this message).
    pub fn update(&mut self, msg: &WheelEncoders) -> Option<(u64, [f64; 3])> {
        let (stamp, ticks) = (msg.header.stamp_ns, msg.ticks);
        let Some((t0, c0)) = self.previous else {
            self.previous = Some((stamp, ticks));
            return None;
        };
        if stamp == t0 {
            return None;
        }
        self.previous = Some((stamp, ticks));
        if stamp < t0 {
            return None;
        }
        let dt = (stamp - t0) as f64 * 1e-9;
        // i128: a difference of two i64 counts cannot overflow.
        let rate = |i: usize| (i128::from(ticks[i]) - i128::from(c0[i])) as f64 * self.tick / dt;
        let rates = Vector3::new(rate(0), rate(1), rate(2));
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
        let mut odo = WheelOdometry::new(k, 2048, 0.01);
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
        let mut odo = WheelOdometry::new(k, 2048, 0.0);
        odo.update(&msg(100, [0; 3]));
        assert_eq!(odo.update(&msg(100, [5; 3])), None);
        assert_eq!(odo.update(&msg(50, [5; 3])), None);
        let (_, t) = odo.update(&msg(50 + 10_000_000, [5; 3])).unwrap();
        assert_eq!(t, [0.0; 3]);
        let (_, t) = odo
            .update(&msg(50 + 20_000_000, [i64::MAX, i64::MIN, 0]))
            .unwrap();
        assert!(t.iter().all(|v| v.is_finite()));
    }
}
