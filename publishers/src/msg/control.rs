//! What the control node commands (`cmd/motors`) and reports (`control/status`).

use bytemuck::{Pod, Zeroable};
use iceoryx2::prelude::ZeroCopySend;

use crate::header::Header;
use crate::message::impl_message;
use crate::validate::{Invalid, in_range};

/// Largest wheel rate a command may carry, rad/s (25 m/s at the rim of a 0.04 m wheel).
pub const MAX_WHEEL_RATE: f64 = 625.0;
/// Largest camera-joint rate a command may carry, rad/s.
pub const MAX_JOINT_RATE: f64 = 50.0;

/// Motor set-points (paper eq. 5): three wheel rates and the camera-joint rate.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable, ZeroCopySend)]
#[type_name("swivel.MotorCommand")]
pub struct MotorCommand {
    pub header: Header,
    /// Wheel angular rates, rad/s, wheel i at α_i = i·2π/3.
    pub wheel_rates: [f64; 3],
    /// Camera-joint rate relative to the base, rad/s.
    pub joint_rate: f64,
    /// Stamp of the newest sensor sample (IMU or encoder) the tick that produced this command took
    /// in, ns on the run's clock; 0 when that tick took none. It ties a command to the sample it
    /// answers, so the receiver can measure the sensor-to-command latency end to end; it can never
    /// be later than the command's own stamp.
    pub source_stamp_ns: u64,
}

impl MotorCommand {
    fn check(&self) -> Result<(), Invalid> {
        if self.source_stamp_ns > self.header.stamp_ns {
            return Err(Invalid::OutOfRange {
                field: "source_stamp_ns",
                value: self.source_stamp_ns as f64,
                min: 0.0,
                max: self.header.stamp_ns as f64,
            });
        }
        in_range(
            "wheel_rates",
            &self.wheel_rates,
            -MAX_WHEEL_RATE,
            MAX_WHEEL_RATE,
        )?;
        in_range(
            "joint_rate",
            &[self.joint_rate],
            -MAX_JOINT_RATE,
            MAX_JOINT_RATE,
        )
    }
}
impl_message!(MotorCommand, "swivel.MotorCommand");

/// The plan follower's state, numbered as in the reference's FSM.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum ControlState {
    /// Tracking the current waypoint.
    Operating = 0,
    /// A new plan was taken.
    Received = 1,
    /// The current waypoint (or the last one) was reached.
    Reached = 2,
    /// Not making progress towards the waypoint.
    Oscillating = 3,
    /// No valid solution for too long, or inputs stale: the command is zero.
    Invalid = 4,
    /// No plan: holding still.
    Waiting = 5,
}

impl ControlState {
    /// The wire value.
    pub fn from_wire(v: u32) -> Option<Self> {
        Some(match v {
            0 => ControlState::Operating,
            1 => ControlState::Received,
            2 => ControlState::Reached,
            3 => ControlState::Oscillating,
            4 => ControlState::Invalid,
            5 => ControlState::Waiting,
            _ => return None,
        })
    }
}

/// Status of the control node at one tick.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable, ZeroCopySend)]
#[type_name("swivel.ControlStatus")]
pub struct ControlStatus {
    pub header: Header,
    /// Id of the plan being followed (0 = none).
    pub plan_id: u64,
    /// Index of the current waypoint in that plan.
    pub waypoint_index: u32,
    /// [`ControlState`] wire value.
    pub state: u32,
    /// SQP iterations the NMPC took this tick.
    pub solver_iterations: u32,
    /// Consecutive failed or late solves.
    pub consecutive_failures: u32,
    /// KKT residual of the last solve.
    pub kkt: f64,
    /// Distance to the current waypoint, m.
    pub distance_to_waypoint: f64,
}

impl ControlStatus {
    fn check(&self) -> Result<(), Invalid> {
        if ControlState::from_wire(self.state).is_none() {
            return Err(Invalid::UnknownVariant {
                field: "state",
                value: u64::from(self.state),
            });
        }
        in_range("kkt", &[self.kkt], 0.0, f64::MAX)?;
        in_range(
            "distance_to_waypoint",
            &[self.distance_to_waypoint],
            0.0,
            1.0e5,
        )
    }
}
impl_message!(ControlStatus, "swivel.ControlStatus");
