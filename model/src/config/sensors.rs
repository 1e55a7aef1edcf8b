//! Section `sensors`: rates, resolution and noise of the sensors (simulated and assumed alike).

use serde::{Deserialize, Serialize};

use super::validate::{
    Checked, MAX_YAW_RATE, Violation, at_least, at_most, below, count_at_least, count_at_most,
    count_within, less_than, non_negative_at_most, not_above, positive, rate_hz, within,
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
    /// The visual texture of the simulated world that the camera's features come from.
    pub texture: Texture,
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
    /// Stationary σ of each gyro axis's bias, a first-order Gauss–Markov process (hector
    /// rateDrift), rad/s.
    pub gyro_drift: f64,
    /// Correlation time of the gyro bias (hector 1/rateDriftFrequency), s.
    pub gyro_drift_time_constant: f64,
    /// Largest offset of a sample's stamp from its true time (uniform in ±this), s.
    pub timestamp_jitter: f64,
    /// Yaw of the camera IMU's frame relative to the camera's optical frame, rad (a mounting error
    /// the estimator must not rely on knowing; the z axes coincide).
    pub camera_yaw_offset: f64,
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
/// Depth-ray capacity of the camera message (`publishers::msg::camera::CAMERA_MAX_RAYS`).
pub const MAX_CAMERA_RAYS: usize = 256;
/// Widest spacing of the camera's depth rays, degrees: occupancy mapping needs at least one ray
/// per half degree.
pub const MAX_RAY_SPACING_DEG: f64 = 0.5;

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
    /// Horizontal resolution, px: feature bearings are quantised to pixel columns.
    pub width_px: usize,
    /// Horizontal field of view, degrees.
    pub hfov_deg: f64,
    /// Nearest usable depth, m.
    pub depth_min: f64,
    /// Farthest usable depth, m.
    pub depth_max: f64,
    /// Depth rays per frame, evenly spread over the field of view from edge to edge.
    pub rays: usize,
    /// σ of the Gaussian noise on a feature's bearing, rad.
    pub bearing_noise: f64,
    /// Depth noise coefficient, 1/m: σ of the Gaussian noise on a depth d is this × d².
    pub depth_noise: f64,
    /// How likely a feature in view is detected.
    pub detection: Detection,
}

/// Detection probability of a feature in view with line of sight: `near_prob` up to `near_range`,
/// falling linearly to `far_prob` at the camera's `depth_max`, times cos(incidence)^
/// `incidence_exponent`, and 0 beyond `max_incidence_deg` from the surface normal.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Detection {
    /// Probability at depths up to `near_range`, head-on.
    pub near_prob: f64,
    /// Depth up to which `near_prob` holds, m.
    pub near_range: f64,
    /// Probability at the camera's `depth_max`, head-on.
    pub far_prob: f64,
    /// Exponent of cos(incidence) in the probability.
    pub incidence_exponent: f64,
    /// Largest angle between the surface normal and the line of sight at which a feature is
    /// detected, degrees.
    pub max_incidence_deg: f64,
}

/// The simulated world's visual texture: features on every surface between an occupied and a free
/// cell, in square regions that each have a density factor and a palette of visual words.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Texture {
    /// Number of distinct visual words (descriptor vocabulary size).
    pub vocabulary: u32,
    /// Mean features per metre of surface in a region whose density factor is 1, 1/m.
    pub density: f64,
    /// Side of the square regions that share a density factor and a word palette, m.
    pub region_size: f64,
    /// Fraction of regions that are nearly bare (density factor `bare_factor`).
    pub bare_fraction: f64,
    /// Density factor of a bare region.
    pub bare_factor: f64,
    /// Smallest density factor of a textured region (factors are log-uniform in [this, 1]).
    pub min_factor: f64,
    /// Distinct words in one region's palette.
    pub palette_words: u32,
    /// Exponent of the Zipf law by which words are drawn into palettes (0 = uniform): common words
    /// recur in many regions, which is what makes places look alike.
    pub zipf_exponent: f64,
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
        self.texture.validate().map_err(|v| v.under("texture"))?;
        rate_hz("ground_truth.rate_hz", self.ground_truth.rate_hz)
    }
}

impl Imu {
    fn validate(&self) -> Checked {
        rate_hz("rate_hz", self.rate_hz)?;
        // Noise of 10 g, or of the fastest yaw rate, drowns any signal.
        non_negative_at_most("accel_noise", self.accel_noise, 100.0)?;
        non_negative_at_most("gyro_noise_base", self.gyro_noise_base, MAX_YAW_RATE)?;
        non_negative_at_most("gyro_noise_camera", self.gyro_noise_camera, MAX_YAW_RATE)?;
        non_negative_at_most("gyro_drift", self.gyro_drift, MAX_YAW_RATE)?;
        // From a second (a bias that is nearly white noise) to ten days (nearly constant).
        within(
            "gyro_drift_time_constant",
            self.gyro_drift_time_constant,
            1.0,
            864_000.0,
        )?;
        // Also below half the period of rate_hz (checked next).
        non_negative_at_most("timestamp_jitter", self.timestamp_jitter, 1.0)?;
        within(
            "camera_yaw_offset",
            self.camera_yaw_offset,
            -std::f64::consts::PI,
            std::f64::consts::PI,
        )?;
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
        rate_hz("rate_hz", self.rate_hz)?;
        count_at_least("ticks_per_rev", self.ticks_per_rev, 1)?;
        // A 24-bit encoder.
        count_at_most("ticks_per_rev", self.ticks_per_rev, 1 << 24)?;
        non_negative_at_most("rate_noise", self.rate_noise, MAX_YAW_RATE)
    }
}

impl Lidar {
    fn validate(&self) -> Checked {
        rate_hz("rate_hz", self.rate_hz)?;
        count_within("beams", self.beams, 1, MAX_SCAN_BEAMS)?;
        positive("range_min", self.range_min)?;
        positive("range_max", self.range_max)?;
        within("range_max", self.range_max, 0.0, MAX_SCAN_RANGE)?;
        less_than("range_min", self.range_min, "range_max", self.range_max)?;
        // A σ or a quantisation step of 10 m is no range sensor.
        non_negative_at_most("range_noise", self.range_noise, 10.0)?;
        non_negative_at_most("range_resolution", self.range_resolution, 10.0)
    }
}

impl Camera {
    fn validate(&self) -> Checked {
        rate_hz("rate_hz", self.rate_hz)?;
        // A 16K sensor; the bearing table may be sized by the width.
        count_within("width_px", self.width_px, 1, 16_384)?;
        // A pinhole camera cannot see 180° or more.
        positive("hfov_deg", self.hfov_deg)?;
        below("hfov_deg", self.hfov_deg, 180.0)?;
        positive("depth_min", self.depth_min)?;
        positive("depth_max", self.depth_max)?;
        within("depth_max", self.depth_max, 0.0, MAX_CAMERA_DEPTH)?;
        less_than("depth_min", self.depth_min, "depth_max", self.depth_max)?;
        count_within("rays", self.rays, 2, MAX_CAMERA_RAYS)?;
        let spacing = self.hfov_deg / (self.rays - 1) as f64;
        if spacing > MAX_RAY_SPACING_DEG {
            let needed = (self.hfov_deg / MAX_RAY_SPACING_DEG).ceil() as usize + 1;
            return Err(Violation::new(
                "rays",
                format!(
                    "must be >= {needed} (one per {MAX_RAY_SPACING_DEG}° over hfov_deg {}°), got {}",
                    self.hfov_deg, self.rays
                ),
            )
            .or(
                "hfov_deg",
                format!(
                    "must be <= {} ({MAX_RAY_SPACING_DEG}° per ray spacing of {} rays), got {}",
                    MAX_RAY_SPACING_DEG * (self.rays - 1) as f64,
                    self.rays,
                    self.hfov_deg
                ),
            ));
        }
        // A bearing σ of 1 rad (57°) is no camera; at 1/m the depth σ is 400 m at 20 m.
        non_negative_at_most("bearing_noise", self.bearing_noise, 1.0)?;
        non_negative_at_most("depth_noise", self.depth_noise, 1.0)?;
        self.detection
            .validate(self.depth_min, self.depth_max)
            .map_err(|v| v.under("detection"))
    }
}

impl Detection {
    fn validate(&self, depth_min: f64, depth_max: f64) -> Checked {
        within("near_prob", self.near_prob, 0.0, 1.0)?;
        within("near_range", self.near_range, depth_min, depth_max)?;
        within("far_prob", self.far_prob, 0.0, 1.0)?;
        non_negative_at_most("incidence_exponent", self.incidence_exponent, 100.0)?;
        positive("max_incidence_deg", self.max_incidence_deg)?;
        below("max_incidence_deg", self.max_incidence_deg, 90.0)
    }
}

impl Texture {
    fn validate(&self) -> Checked {
        count_at_least("vocabulary", self.vocabulary, 1)?;
        // The simulator keeps a weight and a sort key per word (24 MB at a million words).
        count_at_most("vocabulary", self.vocabulary, 1_000_000)?;
        // One feature per millimetre of surface at most: the world's features are generated up
        // front.
        non_negative_at_most("density", self.density, 1000.0)?;
        // Regions smaller than 10 cm would hold less than a feature each.
        positive("region_size", self.region_size)?;
        at_least("region_size", self.region_size, 0.1)?;
        at_most("region_size", self.region_size, 1000.0)?;
        within("bare_fraction", self.bare_fraction, 0.0, 1.0)?;
        within("bare_factor", self.bare_factor, 0.0, 1.0)?;
        positive("min_factor", self.min_factor)?;
        within("min_factor", self.min_factor, 0.0, 1.0)?;
        count_at_least("palette_words", self.palette_words, 1)?;
        not_above(
            "palette_words",
            self.palette_words,
            "vocabulary",
            self.vocabulary,
        )?;
        non_negative_at_most("zipf_exponent", self.zipf_exponent, 10.0)
    }
}

#[cfg(test)]
mod tests {
    use super::super::Section;
    use super::super::tests::{message, resolve_with, user, with_value};

    fn bad(key: &str, value: &str) -> (String, usize) {
        let (text, line) = with_value(Section::Sensors, key, value);
        let error = message(resolve_with(
            vec![(Section::Sensors, user("s.toml", &text))],
            None,
        ));
        (error, line)
    }

    #[test]
    fn depth_rays_must_cover_the_field_of_view_every_half_degree() {
        let (error, line) = bad("rays", "100");
        assert_eq!(
            error,
            format!(
                "s.toml:{line}:1: camera.rays must be >= 140 (one per 0.5° over hfov_deg 69.4°), \
                 got 100"
            )
        );
        let (error, _) = bad("rays", "300");
        assert!(
            error.contains("camera.rays must be in [2, 256], got 300"),
            "{error}"
        );
    }

    #[test]
    fn new_keys_are_checked() {
        for (key, value, expected) in [
            (
                "camera_yaw_offset",
                "4.0",
                "imu.camera_yaw_offset must be in",
            ),
            ("bearing_noise", "-1", "camera.bearing_noise must be >= 0"),
            ("depth_noise", "nan", "camera.depth_noise must be finite"),
            (
                "near_prob",
                "1.5",
                "camera.detection.near_prob must be in [0, 1]",
            ),
            (
                "near_range",
                "9",
                "camera.detection.near_range must be in [0.4, 4]",
            ),
            (
                "max_incidence_deg",
                "90",
                "camera.detection.max_incidence_deg must be < 90",
            ),
            ("vocabulary", "0", "texture.vocabulary must be >= 1"),
            (
                "palette_words",
                "501",
                "texture.palette_words must be <= vocabulary (500)",
            ),
            ("region_size", "0", "texture.region_size must be > 0"),
            (
                "bare_fraction",
                "2",
                "texture.bare_fraction must be in [0, 1]",
            ),
            ("min_factor", "0", "texture.min_factor must be > 0"),
            ("zipf_exponent", "-1", "texture.zipf_exponent must be >= 0"),
        ] {
            let (error, line) = bad(key, value);
            assert!(
                error.starts_with(&format!("s.toml:{line}:1: {expected}")),
                "{key}: {error}"
            );
        }
    }
}
