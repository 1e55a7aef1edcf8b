//! One camera frame's depth rays (bearing + range across the field of view), as the mapper needs
//! them: independent of the message layout so that a rebuild can keep them after the frame is gone.

use publishers::msg::camera::CameraFrame;

/// Evenly spaced rays in the camera frame: ray `i` points at `angle_min + i·angle_increment` from
/// the optical axis (rad, counter-clockwise) and measured `depths[i]` m, `+∞` for no return
/// within `max_range`.
#[derive(Debug, Clone, PartialEq)]
pub struct DepthRays {
    pub angle_min: f64,
    pub angle_increment: f64,
    /// Where a ray without a return stops clearing space, m (the camera's `depth_max`).
    pub max_range: f64,
    pub depths: Vec<f64>,
}

impl DepthRays {
    /// The rays of a camera frame (already validated by the transport).
    pub fn from_camera_frame(frame: &CameraFrame) -> Self {
        Self {
            angle_min: frame.ray_angle_min,
            angle_increment: frame.ray_angle_increment,
            max_range: frame.depth_max,
            depths: frame.rays().to_vec(),
        }
    }

    /// Bearing of ray `i` from the optical axis, rad.
    pub fn bearing(&self, i: usize) -> f64 {
        self.angle_min + i as f64 * self.angle_increment
    }
}
