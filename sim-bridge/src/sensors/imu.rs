//! IMUs (hector-style, reference §4.3): gyro and accelerometer with white noise, a drifting gyro
//! bias, timestamp jitter, and saturation at the message's full scale.
//!
//! Readings are in the IMU's frame: the angular rate, plus noise and bias; the specific force with
//! gravity removed, i.e. the acceleration of the mounting point (the base centre), plus noise.
//! Stamps are the sample's step time plus a uniform offset in ±`timestamp_jitter`.
//!
//! The bias of each gyro axis is a first-order Gauss–Markov process, as hector's sensor model
//! drives it: correlation time τ = `gyro_drift_time_constant` (hector's 1/rateDriftFrequency,
//! 3600 s by default) and **stationary** σ = `gyro_drift` (rateDrift). It is discretised exactly,
//! b ← φ·b + σ·√(1 − φ²)·n with φ = e^(−Δt/τ), and starts from its stationary distribution (a
//! turn-on bias), so over a 600 s run it stays near its initial value and integrates to about
//! σ·600 s = 0.06 rad of heading. Until issue 17 it was a random walk of density `gyro_drift`
//! (σ 2.4e-3 rad/s after 600 s), which made the heading drift ~14× the reference's.

use glam::DVec2;
use model::config::sensors::Imu as ImuConfig;
use publishers::Header;
use publishers::msg::imu::{Imu, MAX_ACCEL, MAX_GYRO};
use rand_chacha::ChaCha8Rng;

use super::offset_stamp;
use crate::plant::rotate;
use crate::rng;

/// One IMU's noise state.
#[derive(Debug, Clone)]
pub struct ImuModel {
    gyro_noise: f64,
    accel_noise: f64,
    /// Bias decay per sample, φ = e^(−Δt/τ).
    drift_decay: f64,
    /// σ of the bias's innovation per sample, σ·√(1 − φ²), rad/s.
    drift_step: f64,
    jitter: f64,
    bias: [f64; 3],
    rng: ChaCha8Rng,
    seq: u64,
}

impl ImuModel {
    /// An IMU with gyro noise σ `gyro_noise` (base or camera) and the shared settings of `config`.
    pub fn new(config: &ImuConfig, gyro_noise: f64, mut rng: ChaCha8Rng) -> Self {
        let sigma = config.gyro_drift;
        let drift_decay = (-1.0 / (config.rate_hz * config.gyro_drift_time_constant)).exp();
        // 1 − φ² without the cancellation of 1 − φ·φ for φ near 1.
        let drift_step =
            sigma * (-(-2.0 / (config.rate_hz * config.gyro_drift_time_constant)).exp_m1()).sqrt();
        let mut bias = [0.0; 3];
        if sigma > 0.0 {
            for b in &mut bias {
                *b = sigma * rng::normal(&mut rng);
            }
        }
        Self {
            gyro_noise,
            accel_noise: config.accel_noise,
            drift_decay,
            drift_step,
            jitter: config.timestamp_jitter,
            bias,
            rng,
            seq: 0,
        }
    }

    /// The current gyro bias, rad/s.
    pub fn bias(&self) -> [f64; 3] {
        self.bias
    }

    /// A sample at `now_ns` of an IMU whose frame has world yaw `frame_yaw`, turning at `yaw_rate`
    /// about z, on a point accelerating at `acceleration` (world frame).
    pub fn sample(
        &mut self,
        out: &mut Imu,
        now_ns: u64,
        yaw_rate: f64,
        frame_yaw: f64,
        acceleration: DVec2,
    ) {
        let r = &mut self.rng;
        if self.drift_step > 0.0 {
            for b in &mut self.bias {
                *b = self.drift_decay * *b + self.drift_step * rng::normal(r);
            }
        }
        let mut noise = |sigma: f64| {
            if sigma > 0.0 {
                sigma * rng::normal(r)
            } else {
                0.0
            }
        };
        let truth = [0.0, 0.0, yaw_rate];
        let mut gyro = [0.0; 3];
        for i in 0..3 {
            gyro[i] = (truth[i] + self.bias[i] + noise(self.gyro_noise)).clamp(-MAX_GYRO, MAX_GYRO);
        }
        let a = rotate(acceleration, -frame_yaw);
        let mut accel = [a.x, a.y, 0.0];
        for v in &mut accel {
            *v = (*v + noise(self.accel_noise)).clamp(-MAX_ACCEL, MAX_ACCEL);
        }
        let jitter = if self.jitter > 0.0 {
            self.jitter * (2.0 * rng::uniform(r) - 1.0)
        } else {
            0.0
        };
        *out = Imu {
            header: Header {
                stamp_ns: offset_stamp(now_ns, jitter),
                seq: self.seq,
            },
            gyro,
            accel,
        };
        self.seq += 1;
    }
}
