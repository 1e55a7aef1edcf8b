//! Incremental encoders on the wheels and on the camera joint: cumulative ticks of the measured
//! angle, with the reference's rate noise.
//!
//! The measured angle advances by the true angle's change since the last sample plus
//! σ_rate·Δt·N(0, 1) (Δt the sample period): the reference's white noise on the measured rate,
//! integrated, so it drifts like the reference's odometry. Ticks are ⌊angle·ticks_per_rev / 2π⌋ of
//! the measured angle: quantised, never rounded up.

use std::f64::consts::TAU;

use model::config::sensors::Encoder as EncoderConfig;
use rand_chacha::ChaCha8Rng;

use crate::rng;

/// The noise and quantisation of `N` encoders of one kind.
#[derive(Debug, Clone)]
pub struct EncoderModel<const N: usize> {
    ticks_per_rad: f64,
    /// Angle noise per sample, rad.
    noise_step: f64,
    last_true: [f64; N],
    measured: [f64; N],
    rng: ChaCha8Rng,
    seq: u64,
}

impl<const N: usize> EncoderModel<N> {
    pub fn new(config: &EncoderConfig, rng: ChaCha8Rng) -> Self {
        Self {
            ticks_per_rad: f64::from(config.ticks_per_rev) / TAU,
            noise_step: config.rate_noise / config.rate_hz,
            last_true: [0.0; N],
            measured: [0.0; N],
            rng,
            seq: 0,
        }
    }

    /// Continues from the `ticks` an earlier simulator last reported, with the true angles now
    /// `true_angles`: the measured angle is put in the middle of the ticks' quantum, so the next
    /// samples carry on from them instead of jumping back to zero.
    pub fn resume(&mut self, ticks: [i64; N], true_angles: [f64; N]) {
        for i in 0..N {
            self.measured[i] = (ticks[i] as f64 + 0.5) / self.ticks_per_rad;
            self.last_true[i] = true_angles[i];
        }
    }

    /// Ticks for the true cumulative angles `angles` (rad), and the sample's sequence number.
    pub fn sample(&mut self, angles: [f64; N]) -> ([i64; N], u64) {
        let mut ticks = [0; N];
        for i in 0..N {
            let noise = if self.noise_step > 0.0 {
                self.noise_step * rng::normal(&mut self.rng)
            } else {
                0.0
            };
            self.measured[i] += angles[i] - self.last_true[i] + noise;
            self.last_true[i] = angles[i];
            ticks[i] = (self.measured[i] * self.ticks_per_rad).floor() as i64;
        }
        let seq = self.seq;
        self.seq += 1;
        (ticks, seq)
    }
}
