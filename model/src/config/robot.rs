//! Section `robot`: geometry and actuators of the omni-wheel base and the camera pan joint.

use serde::{Deserialize, Serialize};

use super::validate::{
    Checked, MAX_DURATION, MAX_WEIGHT, Violation, non_negative_at_most, not_above, positive,
    positive_at_most, within,
};

/// Largest wheel rate a motor command may carry, rad/s (`publishers::msg::control::MAX_WHEEL_RATE`;
/// `model` may not depend on `publishers`, so a test of the simulator keeps the two equal).
pub const MAX_COMMAND_WHEEL_RATE: f64 = 625.0;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotConfig {
    /// Omni-wheel radius r, m.
    pub wheel_radius: f64,
    /// Distance D from the base centre to each of the three wheels (paper eq. 1), m.
    pub base_radius: f64,
    /// Radius of the disc that bounds the robot for collision checks, m.
    pub footprint_radius: f64,
    /// Effective inertia that each wheel's velocity PID drives, kg·m² (the simulated motor model:
    /// the PID's effort over this inertia is the wheel's angular acceleration).
    pub wheel_inertia: f64,
    /// Largest |wheel rate| a motor command may ask for, rad/s; the plant rejects larger ones.
    pub wheel_rate_limit: f64,
    /// Time without a valid motor command after which the plant stops the wheels and the camera
    /// joint, s.
    pub motor_watchdog: f64,
    /// Velocity PID of each wheel joint on the wheel-rate error (rad/s); its output is joint
    /// effort.
    pub wheel_pid: Pid,
    /// Slip between each wheel and the floor.
    pub wheel_slip: WheelSlip,
    pub camera_joint: CameraJoint,
}

/// Wheel slip: each wheel's ground speed is its rim speed × (1 + s), with s a first-order
/// Gauss–Markov process per wheel.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WheelSlip {
    /// Stationary σ of the relative slip s, dimensionless (0 = no slip).
    pub sigma: f64,
    /// Correlation time of s, s.
    pub correlation_time: f64,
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
    /// The joint PID's fixed integration step dt, s (the reference's plugin evaluates the PID at
    /// every physics update with this dt).
    pub pid_period: f64,
    /// Time from a non-zero rate command, given while the joint is at rest, until it starts to
    /// turn, s.
    pub start_delay: f64,
    /// PID on the camera-rate error (rad/s); its output is the joint rate command, rad/s.
    pub pid: Pid,
}

impl RobotConfig {
    pub(crate) fn validate(&self) -> Checked {
        // A wheel of more than 1 m or a robot wider than 10 m is no indoor robot.
        positive_at_most("wheel_radius", self.wheel_radius, 1.0)?;
        positive_at_most("base_radius", self.base_radius, 5.0)?;
        positive_at_most("footprint_radius", self.footprint_radius, 5.0)?;
        // The footprint must at least enclose the wheels, or collision checks would let them touch.
        not_above(
            "base_radius",
            self.base_radius,
            "footprint_radius",
            self.footprint_radius,
        )?;
        positive_at_most("wheel_inertia", self.wheel_inertia, 100.0)?;
        positive("wheel_rate_limit", self.wheel_rate_limit)?;
        if self.wheel_rate_limit > MAX_COMMAND_WHEEL_RATE {
            return Err(Violation::new(
                "wheel_rate_limit",
                format!(
                    "must be <= {MAX_COMMAND_WHEEL_RATE} (the largest wheel rate a motor command \
                     carries), got {}",
                    self.wheel_rate_limit
                ),
            ));
        }
        // A motor running on for more than 10 s without a command is no watchdog.
        positive_at_most("motor_watchdog", self.motor_watchdog, 10.0)?;
        self.wheel_pid
            .validate()
            .map_err(|v| v.under("wheel_pid"))?;
        self.wheel_slip
            .validate()
            .map_err(|v| v.under("wheel_slip"))?;
        self.camera_joint
            .validate()
            .map_err(|v| v.under("camera_joint"))
    }
}

impl Pid {
    fn validate(&self) -> Checked {
        non_negative_at_most("kp", self.kp, MAX_WEIGHT)?;
        non_negative_at_most("ki", self.ki, MAX_WEIGHT)?;
        non_negative_at_most("kd", self.kd, MAX_WEIGHT)?;
        positive_at_most("output_limit", self.output_limit, MAX_WEIGHT)
    }
}

impl WheelSlip {
    fn validate(&self) -> Checked {
        // A slip of ±100 % would reverse the wheel's ground speed; keep σ far below that.
        within("sigma", self.sigma, 0.0, 0.5)?;
        positive_at_most("correlation_time", self.correlation_time, MAX_DURATION)
    }
}

impl CameraJoint {
    fn validate(&self) -> Checked {
        // An integration step of the joint's PID: at most a second.
        positive_at_most("pid_period", self.pid_period, 1.0)?;
        non_negative_at_most("start_delay", self.start_delay, 10.0)?;
        self.pid.validate().map_err(|v| v.under("pid"))
    }
}

#[cfg(test)]
mod tests {
    use super::super::Section;
    use super::super::tests::{message, resolve_with, user, with_value};

    fn bad(key: &str, value: &str) -> (String, usize) {
        let (text, line) = with_value(Section::Robot, key, value);
        let error = message(resolve_with(
            vec![(Section::Robot, user("r.toml", &text))],
            None,
        ));
        (error, line)
    }

    #[test]
    fn new_keys_are_checked() {
        for (key, value, expected) in [
            ("wheel_inertia", "0", "wheel_inertia must be > 0"),
            (
                "wheel_rate_limit",
                "700",
                "wheel_rate_limit must be <= 625 (the largest wheel rate a motor command carries)",
            ),
            ("motor_watchdog", "-0.1", "motor_watchdog must be > 0"),
            ("sigma", "0.9", "wheel_slip.sigma must be in [0, 0.5]"),
            (
                "correlation_time",
                "0",
                "wheel_slip.correlation_time must be > 0",
            ),
        ] {
            let (error, line) = bad(key, value);
            assert!(
                error.starts_with(&format!("r.toml:{line}:1: {expected}")),
                "{key}: {error}"
            );
        }
    }
}
