//! The simulated sensors, each with its own noise stream. Each fills its message in place.
//!
//! Mounting (2-D world): the base IMU, the camera IMU, the lidar and the camera all sit on the
//! camera joint's vertical axis through the base centre, so no lever arm enters their readings;
//! the base IMU and the lidar are aligned with the base (x forward, y left, z up), the camera
//! turns with the joint, and the camera IMU turns with the camera with a small unknown yaw offset.

pub mod camera;
pub mod encoders;
pub mod imu;
pub mod lidar;

/// A ns stamp `offset_s` seconds from `base_ns`, rounded to the nanosecond and never below 0.
pub(crate) fn offset_stamp(base_ns: u64, offset_s: f64) -> u64 {
    let offset = (offset_s * 1e9).round() as i64;
    base_ns.saturating_add_signed(offset)
}
