//! Section `sensors`: rates, resolution and noise of the sensors (simulated and assumed alike).

use serde::{Deserialize, Serialize};

use super::validate::{
    Checked, Violation, below, count_at_least, count_within, less_than, non_negative, positive,
    within,
};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorsConfig {
    /// Both IMUs (imu/base and imu/camera).
    pub imu: Imu,
    /// The three wheel encoders (encoders/wheels).
    pub wheel_encoders: Encoder,
    /// The camera-joint encoder (encoders/camera).
    pub camera_encoder: Encoder,
    pub lidar: Lidar,
    pub camera: Camera,
    pub ground_truth: GroundTruth,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Imu {
    /// Output rate of each IMU, Hz.
    pub rate_hz: f64,
    /// σ of the white noise on each accelerometer axis, m/s².
    pub accel_noise: f64,
    /// σ of the white noise on each gyro axis of the base IMU, rad/s.
    pub gyro_noise_base: f64,
    /// σ of the white noise on each gyro axis of the camera IMU, rad/s.
    pub gyro_noise_camera: f64,
    /// σ of the gyro bias random walk (hector rateDrift), rad/s.
    pub gyro_drift: f64,
    /// Largest offset of a sample's stamp from its true time (uniform in ±this), s.
    pub timestamp_jitter: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Encoder {
    /// Output rate, Hz.
    pub rate_hz: f64,
    /// Ticks per revolution of the measured joint.
    pub ticks_per_rev: u32,
    /// σ of the noise on the measured joint rate, rad/s.
    pub rate_noise: f64,
}

/// Beam capacity of the scan message (`publishers::msg::scan::SCAN_BEAMS`; `model` may not depend
/// on `publishers`, so a test of the binary keeps the two equal).
pub const MAX_SCAN_BEAMS: usize = 360;
/// Longest range the scan message admits, m (`publishers::msg::scan::MAX_SCAN_RANGE`).
pub const MAX_SCAN_RANGE: f64 = 100.0;
/// Farthest depth the camera message admits, m (`publishers::msg::camera::MAX_CAMERA_DEPTH`).
pub const MAX_CAMERA_DEPTH: f64 = 20.0;

/// The 2-D laser range finder (scan).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Lidar {
    /// Scan rate, Hz.
    pub rate_hz: f64,
    /// Beams per scan, evenly spread over 360°.
    pub beams: usize,
    /// Shortest measurable range, m.
    pub range_min: f64,
    /// Longest measurable range, m.
    pub range_max: f64,
    /// σ of the Gaussian range noise, m.
    pub range_noise: f64,
    /// Range quantisation step, m (0 = none).
    pub range_resolution: f64,
}

/// The RGB-D camera on the pan joint (camera topic: visual features and depth rays).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Camera {
    /// Frame rate, Hz.
    pub rate_hz: f64,
    /// Horizontal resolution, px: bearings of features and depth rays are quantised to columns.
    pub width_px: usize,
    /// Horizontal field of view, degrees.
    pub hfov_deg: f64,
    /// Nearest usable depth, m.
    pub depth_min: f64,
    /// Farthest usable depth, m.
    pub depth_max: f64,
}

/// The ground-truth stream, for the recorder and evaluation only.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GroundTruth {
    /// Output rate, Hz.
    pub rate_hz: f64,
}

impl SensorsConfig {
    pub(crate) fn validate(&self) -> Checked {
        self.imu.validate().map_err(|v| v.under("imu"))?;
        self.wheel_encoders
            .validate()
            .map_err(|v| v.under("wheel_encoders"))?;
        self.camera_encoder
            .validate()
            .map_err(|v| v.under("camera_encoder"))?;
        self.lidar.validate().map_err(|v| v.under("lidar"))?;
        self.camera.validate().map_err(|v| v.under("camera"))?;
        positive("ground_truth.rate_hz", self.ground_truth.rate_hz)
    }
}

impl Imu {
    fn validate(&self) -> Checked {
        positive("rate_hz", self.rate_hz)?;
        non_negative("accel_noise", self.accel_noise)?;
        non_negative("gyro_noise_base", self.gyro_noise_base)?;
        non_negative("gyro_noise_camera", self.gyro_noise_camera)?;
        non_negative("gyro_drift", self.gyro_drift)?;
        non_negative("timestamp_jitter", self.timestamp_jitter)?;
        // Past half a period two consecutive samples could swap order, and subscribers drop a
        // sample whose stamp goes backwards.
        if 2.0 * self.timestamp_jitter * self.rate_hz < 1.0 {
            Ok(())
        } else {
            Err(Violation::new(
                "timestamp_jitter",
                format!(
                    "must be < half the period of rate_hz ({} Hz), got {}",
                    self.rate_hz, self.timestamp_jitter
                ),
            )
            .or(
                "rate_hz",
                format!(
                    "must be < 1 / (2 timestamp_jitter) ({} Hz), got {}",
                    0.5 / self.timestamp_jitter,
                    self.rate_hz
                ),
            ))
        }
    }
}

impl Encoder {
    fn validate(&self) -> Checked {
        positive("rate_hz", self.rate_hz)?;
        count_at_least("ticks_per_rev", self.ticks_per_rev, 1)?;
        non_negative("rate_noise", self.rate_noise)
    }
}

impl Lidar {
    fn validate(&self) -> Checked {
        positive("rate_hz", self.rate_hz)?;
        count_within("beams", self.beams, 1, MAX_SCAN_BEAMS)?;
        positive("range_min", self.range_min)?;
        positive("range_max", self.range_max)?;
        within("range_max", self.range_max, 0.0, MAX_SCAN_RANGE)?;
        less_than("range_min", self.range_min, "range_max", self.range_max)?;
        non_negative("range_noise", self.range_noise)?;
        non_negative("range_resolution", self.range_resolution)
    }
}

impl Camera {
    fn validate(&self) -> Checked {
        positive("rate_hz", self.rate_hz)?;
        count_at_least("width_px", self.width_px, 1)?;
        // A pinhole camera cannot see 180° or more.
        positive("hfov_deg", self.hfov_deg)?;
        below("hfov_deg", self.hfov_deg, 180.0)?;
        positive("depth_min", self.depth_min)?;
        positive("depth_max", self.depth_max)?;
        within("depth_max", self.depth_max, 0.0, MAX_CAMERA_DEPTH)?;
        less_than("depth_min", self.depth_min, "depth_max", self.depth_max)
    }
}
