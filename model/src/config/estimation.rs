//! Section `estimation`: the robot EKF, the camera EKF and which estimate SLAM is handed.

use std::fmt;

use serde::{Deserialize, Serialize};

use super::validate::{Checked, MAX_VARIANCE, Violation, non_negative_at_most, positive_at_most};

/// Oldest a measurement may be and still be fused, s: the filters do not keep a history, and a
/// fix older than 10 s fused at the filter's time only misplaces the robot.
const MAX_MEASUREMENT_LAG: f64 = 10.0;
use StateField::{Ax, Ay, Vx, Vy, Vyaw, X, Y, Yaw};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EstimationConfig {
    /// Hand SLAM the merged estimate x_sum = [x, y, θ+γ] (yaw variance = robot + camera yaw
    /// variance); false hands it the robot estimate with γ taken as exact (the `_nc` scenarios).
    pub merged: bool,
    pub robot_ekf: RobotEkf,
    pub camera_ekf: CameraEkf,
}

/// robot_localization's 2-D model: states x, y, yaw, vx, vy, vyaw, ax, ay.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotEkf {
    /// Initial variance of every state, squared state units.
    pub initial_covariance: f64,
    /// Variance of the wheel-odometry twist ((m/s)² for vx, vy; (rad/s)² for vyaw): computed from
    /// ticks, it carries no covariance of its own.
    pub wheel_odom_variance: f64,
    /// Variance of the base IMU's yaw rate, (rad/s)² (IMU messages carry no covariance).
    pub imu_gyro_variance: f64,
    /// Variance of each IMU's x/y acceleration, (m/s²)².
    pub imu_accel_variance: f64,
    /// Process noise Q (diagonal), squared state units per second.
    pub process_noise: RobotProcessNoise,
    /// Scale the pose block (x, y, yaw) of Q by ‖(vx, vy, vyaw)‖², robot_localization's
    /// `dynamic_process_noise_covariance`: a robot at rest gains no pose uncertainty.
    pub dynamic_process_noise: bool,
    /// Predict the body velocity with v̇ = a − ω×v, so that ax, ay are the specific force the
    /// IMUs measure; false is robot_localization's v̇ = a.
    pub rotating_frame_coupling: bool,
    /// Oldest a measurement may be, relative to the filter's newest fused stamp, and still be
    /// fused (at the filter's time, without prediction), s.
    pub max_measurement_lag: f64,
    /// Wheel odometry; may fuse vx, vy, vyaw.
    pub wheel_odom: EkfInput,
    /// ICP odometry from the planner (covariance from the message); may fuse vx, vy, vyaw.
    pub icp_odom: EkfInput,
    /// Base IMU; may fuse vyaw, ax, ay.
    pub imu_base: EkfInput,
    /// Camera IMU; may fuse ax, ay only, since its yaw rate includes the joint's.
    pub imu_camera: EkfInput,
    /// Loop-closure fixes from the planner (covariance from the message); may fuse x, y.
    pub loc_fix: EkfInput,
}

/// Diagonal process noise of the robot EKF, squared state units per second.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotProcessNoise {
    /// m²/s.
    pub x: f64,
    /// m²/s.
    pub y: f64,
    /// rad²/s.
    pub yaw: f64,
    /// (m/s)²/s.
    pub vx: f64,
    /// (m/s)²/s.
    pub vy: f64,
    /// (rad/s)²/s.
    pub vyaw: f64,
    /// (m/s²)²/s.
    pub ax: f64,
    /// (m/s²)²/s.
    pub ay: f64,
}

/// The camera joint's angle γ relative to the base, and its rate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraEkf {
    /// Initial variance of γ (rad²) and of its rate ((rad/s)²).
    pub initial_covariance: f64,
    /// Variance of the encoder measurement: rad² for the angle, (rad/s)² for the rate.
    pub encoder_variance: f64,
    /// Variance of the differential IMU rate ω_cam − ω_base, (rad/s)²: fixed, not the sum of the
    /// two IMUs' variances (paper §III-B).
    pub differential_imu_variance: f64,
    /// Largest stamp difference at which a base and a camera IMU sample are paired, s.
    pub imu_pairing_tolerance: f64,
    /// Process noise Q (diagonal), per second.
    pub process_noise: CameraProcessNoise,
    /// Scale Q's γ entry by γ̇², as robot_localization's `dynamic_process_noise_covariance`.
    pub dynamic_process_noise: bool,
    /// Oldest a measurement may be, relative to the filter's newest fused stamp, and still be
    /// fused (at the filter's time, without prediction), s.
    pub max_measurement_lag: f64,
    /// Camera-joint encoder; may fuse yaw, vyaw.
    pub encoder: EkfInput,
    /// Differential IMU; may fuse vyaw.
    pub differential_imu: EkfInput,
}

/// Diagonal process noise of the camera EKF.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraProcessNoise {
    /// γ, rad²/s.
    pub yaw: f64,
    /// γ rate, (rad/s)²/s.
    pub vyaw: f64,
}

/// How an EKF uses one input stream.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EkfInput {
    /// The state fields this input updates (robot_localization's fusion mask); empty = unused.
    pub fuse: Vec<StateField>,
    /// A measurement farther than this from the prediction (Mahalanobis distance) is rejected, σ;
    /// `inf` disables the gate.
    pub mahalanobis_threshold: f64,
}

/// A field of an EKF state that an input can measure.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum StateField {
    X,
    Y,
    Yaw,
    Vx,
    Vy,
    Vyaw,
    Ax,
    Ay,
}

impl StateField {
    pub fn name(self) -> &'static str {
        match self {
            Self::X => "x",
            Self::Y => "y",
            Self::Yaw => "yaw",
            Self::Vx => "vx",
            Self::Vy => "vy",
            Self::Vyaw => "vyaw",
            Self::Ax => "ax",
            Self::Ay => "ay",
        }
    }
}

impl fmt::Display for StateField {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl EstimationConfig {
    pub(crate) fn validate(&self) -> Checked {
        self.robot_ekf
            .validate()
            .map_err(|v| v.under("robot_ekf"))?;
        self.camera_ekf
            .validate()
            .map_err(|v| v.under("camera_ekf"))
    }
}

impl RobotEkf {
    fn validate(&self) -> Checked {
        // A zero variance would make the innovation covariance singular.
        positive_at_most("initial_covariance", self.initial_covariance, MAX_VARIANCE)?;
        positive_at_most(
            "wheel_odom_variance",
            self.wheel_odom_variance,
            MAX_VARIANCE,
        )?;
        positive_at_most("imu_gyro_variance", self.imu_gyro_variance, MAX_VARIANCE)?;
        positive_at_most("imu_accel_variance", self.imu_accel_variance, MAX_VARIANCE)?;
        self.process_noise
            .validate()
            .map_err(|v| v.under("process_noise"))?;
        non_negative_at_most(
            "max_measurement_lag",
            self.max_measurement_lag,
            MAX_MEASUREMENT_LAG,
        )?;
        let inputs: [(&str, &EkfInput, &[StateField]); 5] = [
            ("wheel_odom", &self.wheel_odom, &[Vx, Vy, Vyaw]),
            ("icp_odom", &self.icp_odom, &[Vx, Vy, Vyaw]),
            ("imu_base", &self.imu_base, &[Vyaw, Ax, Ay]),
            ("imu_camera", &self.imu_camera, &[Ax, Ay]),
            ("loc_fix", &self.loc_fix, &[X, Y]),
        ];
        for (key, input, measurable) in inputs {
            input.validate(measurable).map_err(|v| v.under(key))?;
        }
        Ok(())
    }
}

impl RobotProcessNoise {
    fn validate(&self) -> Checked {
        for (field, value) in [
            ("x", self.x),
            ("y", self.y),
            ("yaw", self.yaw),
            ("vx", self.vx),
            ("vy", self.vy),
            ("vyaw", self.vyaw),
            ("ax", self.ax),
            ("ay", self.ay),
        ] {
            non_negative_at_most(field, value, MAX_VARIANCE)?;
        }
        Ok(())
    }
}

impl CameraEkf {
    fn validate(&self) -> Checked {
        positive_at_most("initial_covariance", self.initial_covariance, MAX_VARIANCE)?;
        positive_at_most("encoder_variance", self.encoder_variance, MAX_VARIANCE)?;
        positive_at_most(
            "differential_imu_variance",
            self.differential_imu_variance,
            MAX_VARIANCE,
        )?;
        // Also below half the IMU period (a rule across sections).
        positive_at_most("imu_pairing_tolerance", self.imu_pairing_tolerance, 1.0)?;
        non_negative_at_most("process_noise.yaw", self.process_noise.yaw, MAX_VARIANCE)?;
        non_negative_at_most("process_noise.vyaw", self.process_noise.vyaw, MAX_VARIANCE)?;
        non_negative_at_most(
            "max_measurement_lag",
            self.max_measurement_lag,
            MAX_MEASUREMENT_LAG,
        )?;
        self.encoder
            .validate(&[Yaw, Vyaw])
            .map_err(|v| v.under("encoder"))?;
        self.differential_imu
            .validate(&[Vyaw])
            .map_err(|v| v.under("differential_imu"))
    }
}

impl EkfInput {
    /// `measurable` is what the input's messages carry; fusing anything else would be reading a
    /// field the sensor does not measure.
    fn validate(&self, measurable: &[StateField]) -> Checked {
        // +inf is allowed and means "no gate" (robot_localization's default).
        if self.mahalanobis_threshold.is_nan() || self.mahalanobis_threshold <= 0.0 {
            return Err(Violation::new(
                "mahalanobis_threshold",
                format!(
                    "must be > 0 (inf = no gate), got {}",
                    self.mahalanobis_threshold
                ),
            ));
        }
        for (i, field) in self.fuse.iter().enumerate() {
            if !measurable.contains(field) {
                let names: Vec<&str> = measurable.iter().map(|f| f.name()).collect();
                return Err(Violation::new(
                    "fuse",
                    format!(
                        "may only hold fields this input measures ({}), got {field}",
                        names.join(", ")
                    ),
                ));
            }
            if self.fuse[..i].contains(field) {
                return Err(Violation::new("fuse", format!("holds {field} twice")));
            }
        }
        Ok(())
    }
}
