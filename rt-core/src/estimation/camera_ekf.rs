//! The camera EKF: the joint angle γ relative to the base (unwrapped) and its rate γ̇, from the
//! joint encoder and the differential IMU (reference §4.2).
//!
//! Constant-rate model: γ += γ̇·Δt, with Δt-scaled process noise (γ's entry scaled by γ̇² when
//! dynamic process noise is on). By default only rates are fused, so γ is the integral of the
//! fused rates, as in the reference. The differential IMU's variance is the configured constant
//! (0.01, the paper's), not the sum of the two IMUs' variances. Out-of-order measurements follow
//! the same policy as the robot EKF ([`super::ekf`]); the differential IMU's pairs are decided
//! only after the base IMU moved past them, so they routinely arrive a few ms late (`Late`).

use model::config::estimation::CameraEkf as CameraEkfConfig;
use model::config::estimation::StateField;
use nalgebra::{Matrix1, Matrix2, Vector2};

use super::camera_encoder::EncoderSample;
use super::ekf::{Filter, Input, ProcessModel};
use super::fusion::{EkfCounters, FuseOutcome, Gaussian, Selection, floored_variance, symmetric};

const ANGLE: usize = 0;
const RATE: usize = 1;

/// The camera estimate at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CameraEstimate {
    /// The instant the estimate holds for, ns.
    pub stamp_ns: u64,
    /// γ, rad, unwrapped (continuous).
    pub angle: f64,
    /// Variance of γ, rad².
    pub angle_var: f64,
    /// γ̇, rad/s.
    pub rate: f64,
    /// Variance of γ̇, (rad/s)².
    pub rate_var: f64,
    /// Covariance of γ and γ̇, rad²/s.
    pub angle_rate_cov: f64,
}

/// The camera EKF's inputs, for per-input counters.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CameraInput {
    Encoder,
    DifferentialImu,
}

/// The constant-rate model.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CameraMotion {
    /// Q's diagonal (γ, γ̇), per second.
    q: [f64; 2],
    dynamic_noise: bool,
}

impl ProcessModel<2> for CameraMotion {
    fn predict(&self, estimate: &Gaussian<2>, dt: f64) -> Gaussian<2> {
        let x = &estimate.mean;
        let f = Matrix2::new(1.0, dt, 0.0, 1.0);
        let scale = if self.dynamic_noise {
            x[RATE] * x[RATE]
        } else {
            1.0
        };
        let q = Matrix2::new(self.q[0] * scale * dt, 0.0, 0.0, self.q[1] * dt);
        Gaussian {
            mean: Vector2::new(x[ANGLE] + x[RATE] * dt, x[RATE]),
            cov: symmetric(&(f * estimate.cov * f.transpose() + q)),
        }
    }
}

/// The camera EKF.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CameraEkf {
    filter: Filter<2, CameraMotion>,
    encoder: Input<2>,
    differential: Input<1>,
    encoder_variance: f64,
    differential_variance: f64,
}

impl CameraEkf {
    /// A filter at γ = `initial_angle` (0 if not finite), γ̇ = 0, covariance
    /// `initial_covariance`·I (configuration expected validated; variances below
    /// [`MIN_VARIANCE`](super::fusion::MIN_VARIANCE) are raised to it). If the encoder's angle
    /// is fused (not the default), `initial_angle` must be on the encoder's scale (its count 0).
    pub fn new(cfg: &CameraEkfConfig, initial_angle: f64) -> Self {
        let non_negative = |v: f64| if v.is_finite() { v.max(0.0) } else { 0.0 };
        let initial = Gaussian {
            mean: Vector2::new(
                if initial_angle.is_finite() {
                    initial_angle
                } else {
                    0.0
                },
                0.0,
            ),
            cov: Matrix2::identity() * floored_variance(cfg.initial_covariance),
        };
        let model = CameraMotion {
            q: [
                non_negative(cfg.process_noise.yaw),
                non_negative(cfg.process_noise.vyaw),
            ],
            dynamic_noise: cfg.dynamic_process_noise,
        };
        Self {
            filter: Filter::new(initial, model, [false; 2], cfg.max_measurement_lag),
            encoder: Input::new(
                Selection::from_mask(
                    [StateField::Yaw, StateField::Vyaw],
                    [ANGLE, RATE],
                    &cfg.encoder.fuse,
                ),
                cfg.encoder.mahalanobis_threshold,
            ),
            differential: Input::new(
                Selection::from_mask([StateField::Vyaw], [RATE], &cfg.differential_imu.fuse),
                cfg.differential_imu.mahalanobis_threshold,
            ),
            encoder_variance: floored_variance(cfg.encoder_variance),
            differential_variance: floored_variance(cfg.differential_imu_variance),
        }
    }

    /// An encoder sample: angle and rate as the mask selects. The angle carries its quantisation
    /// variance plus the configured `encoder_variance`; the rate carries `encoder_variance`
    /// alone, as the reference fused it (§4.2: σ² = 1e-4 at 50 Hz).
    ///
    /// The windowed rate's quantisation error is not white noise: consecutive rates share their
    /// end counts, and their integral telescopes to a count difference whose error stays within a
    /// tick. Counting it as white noise of variance q²/(6Δt²) at every sample (4.1e-3 over the
    /// 40 ms window) gave the drifting differential IMU (0.01) 39 % of the weight instead of the
    /// reference's ~3 %, and γ̂ walked off with the IMUs' bias difference: measured on the
    /// default explore (apartment, hh, seed 1, 600 s), γ error RMSE 1.44° (end −1.5°) with the
    /// quantisation variance, 0.49° (end −0.04°) without it (issue 17).
    pub fn fuse_encoder(&mut self, sample: &EncoderSample) -> FuseOutcome {
        let r = Matrix2::new(
            sample.angle_var + self.encoder_variance,
            0.0,
            0.0,
            self.encoder_variance,
        );
        let z = [sample.angle, sample.rate];
        self.filter.fuse(&mut self.encoder, sample.stamp_ns, &z, &r)
    }

    /// A differential-IMU rate ω_cam,z − ω_base,z, with the configured fixed variance.
    pub fn fuse_differential_rate(&mut self, stamp_ns: u64, rate: f64) -> FuseOutcome {
        let r = Matrix1::new(self.differential_variance);
        self.filter
            .fuse(&mut self.differential, stamp_ns, &[rate], &r)
    }

    /// The estimate predicted to `now_ns` (a copy; the filter is unchanged). If `now_ns` is not
    /// after the filter's time, the current estimate, stamped with the filter's time.
    pub fn estimate_at(&self, now_ns: u64) -> CameraEstimate {
        let (stamp_ns, g) = self.filter.predicted(now_ns);
        CameraEstimate {
            stamp_ns,
            angle: g.mean[ANGLE],
            angle_var: g.cov[(ANGLE, ANGLE)],
            rate: g.mean[RATE],
            rate_var: g.cov[(RATE, RATE)],
            angle_rate_cov: g.cov[(ANGLE, RATE)],
        }
    }

    /// The newest stamp fused in order, if any.
    pub fn filter_time_ns(&self) -> Option<u64> {
        self.filter.time_ns()
    }

    /// Outcomes summed over both inputs.
    pub fn counters(&self) -> EkfCounters {
        self.encoder.counters.plus(self.differential.counters)
    }

    /// Outcomes of one input.
    pub fn input_counters(&self, input: CameraInput) -> EkfCounters {
        match input {
            CameraInput::Encoder => self.encoder.counters,
            CameraInput::DifferentialImu => self.differential.counters,
        }
    }
}
