//! IMUs (hector-style, reference §4.3): gyro and accelerometer with white noise, a gyro bias
//! random walk, timestamp jitter, and saturation at the message's full scale.
//!
//! Readings are in the IMU's frame: the angular rate, plus noise and bias; the specific force with
//! gravity removed, i.e. the acceleration of the mounting point (the base centre), plus noise.
//! The bias walks by `gyro_drift`·√Δt per sample (Δt the sample period) on each axis. Stamps are
//! the sample's step time plus a uniform offset in ±`timestamp_jitter`.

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
    /// Bias walk per sample, rad/s.
    drift_step: f64,
    jitter: f64,
    bias: [f64; 3],
    rng: ChaCha8Rng,
    seq: u64,
}

impl ImuModel {
    /// An IMU with gyro noise σ `gyro_noise` (base or camera) and the shared settings of `config`.
    pub fn new(config: &ImuConfig, gyro_noise: f64, rng: ChaCha8Rng) -> Self {
        Self {
            gyro_noise,
            accel_noise: config.accel_noise,
            drift_step: config.gyro_drift * (1.0 / config.rate_hz).sqrt(),
            jitter: config.timestamp_jitter,
            bias: [0.0; 3],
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
                *b += self.drift_step * rng::normal(r);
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
