//! Section `robot`: geometry and actuators of the omni-wheel base and the camera pan joint.

use serde::{Deserialize, Serialize};

use super::validate::{Checked, non_negative, not_above, positive};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotConfig {
    /// Omni-wheel radius r, m.
    pub wheel_radius: f64,
    /// Distance D from the base centre to each of the three wheels (paper eq. 1), m.
    pub base_radius: f64,
    /// Radius of the disc that bounds the robot for collision checks, m.
    pub footprint_radius: f64,
    /// Velocity PID of each wheel joint on the wheel-rate error (rad/s); its output is joint
    /// effort.
    pub wheel_pid: Pid,
    pub camera_joint: CameraJoint,
}

/// A PID controller's gains; the units of its input and output are those of the loop that owns it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pid {
    /// Proportional gain, output per unit of error.
    pub kp: f64,
    /// Integral gain, output per unit of integrated error (error·s).
    pub ki: f64,
    /// Derivative gain, output per unit of error rate (error/s).
    pub kd: f64,
    /// The output is clamped to ±this, output units.
    pub output_limit: f64,
}

/// The camera pan joint (continuous about z).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraJoint {
    /// Period of the joint PID, s.
    pub pid_period: f64,
    /// Time from the first non-zero rate command until the joint starts to turn, s.
    pub start_delay: f64,
    /// PID on the camera-rate error (rad/s); its output is the joint rate command, rad/s.
    pub pid: Pid,
}

impl RobotConfig {
    pub(crate) fn validate(&self) -> Checked {
        positive("wheel_radius", self.wheel_radius)?;
        positive("base_radius", self.base_radius)?;
        positive("footprint_radius", self.footprint_radius)?;
        // The footprint must at least enclose the wheels, or collision checks would let them touch.
        not_above(
            "base_radius",
            self.base_radius,
            "footprint_radius",
            self.footprint_radius,
        )?;
        self.wheel_pid
            .validate()
            .map_err(|v| v.under("wheel_pid"))?;
        self.camera_joint
            .validate()
            .map_err(|v| v.under("camera_joint"))
    }
}

impl Pid {
    fn validate(&self) -> Checked {
        non_negative("kp", self.kp)?;
        non_negative("ki", self.ki)?;
        non_negative("kd", self.kd)?;
        positive("output_limit", self.output_limit)
    }
}

impl CameraJoint {
    fn validate(&self) -> Checked {
        positive("pid_period", self.pid_period)?;
        non_negative("start_delay", self.start_delay)?;
        self.pid.validate().map_err(|v| v.under("pid"))
    }
}
