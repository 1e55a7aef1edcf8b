//! The simulator's ground truth (`ground_truth`), for the recorder and evaluation only.

use bytemuck::{Pod, Zeroable};
use iceoryx2::prelude::ZeroCopySend;

use crate::header::Header;
use crate::message::impl_message;
use crate::validate::{ANGLE_BOUND, Invalid, in_range, pose};

/// Largest |coordinate| any pose may have, m: far beyond any map, small enough to catch garbage.
pub const MAX_COORD: f64 = 1.0e4;

/// True state of the simulated robot and camera.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable, ZeroCopySend)]
#[type_name("swivel.GroundTruth")]
pub struct GroundTruth {
    pub header: Header,
    /// Base pose in the world: x, y (m), yaw θ (rad, wrapped).
    pub pose: [f64; 3],
    /// Body twist: vx, vy (m/s), ω (rad/s).
    pub twist: [f64; 3],
    /// Camera angle relative to the base γ, rad, wrapped.
    pub camera_angle: f64,
    /// Camera joint rate relative to the base, rad/s.
    pub camera_rate: f64,
    /// Cumulative |rotation| of each wheel since the start, rad (the energy metric).
    pub wheel_rotation: [f64; 3],
    /// Cumulative |rotation| of the camera joint since the start, rad.
    pub joint_rotation: f64,
    /// Collisions since the start (the base pushed against an obstacle and stopped).
    pub collisions: u64,
}

impl GroundTruth {
    fn check(&self) -> Result<(), Invalid> {
        pose("pose", &self.pose, MAX_COORD)?;
        in_range("twist", &self.twist, -100.0, 100.0)?;
        in_range(
            "camera_angle",
            &[self.camera_angle],
            -ANGLE_BOUND,
            ANGLE_BOUND,
        )?;
        in_range("camera_rate", &[self.camera_rate], -100.0, 100.0)?;
        in_range("wheel_rotation", &self.wheel_rotation, 0.0, f64::MAX)?;
        in_range("joint_rotation", &[self.joint_rotation], 0.0, f64::MAX)
    }
}
impl_message!(GroundTruth, "swivel.GroundTruth");
