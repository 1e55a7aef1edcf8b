//! State estimation of the control node: the robot EKF, the camera EKF with the differential IMU, and the merged estimate (DESIGN §4).
//!
//! Everything here is pure: state plus methods that take stamps (u64 ns) and values; no clock,
//! no I/O, no threads, no heap after construction, fixed-size nalgebra matrices only. The same
//! inputs give bit-identical outputs. No input, however malformed, can make a filter state
//! non-finite or its covariance asymmetric or indefinite: such inputs are rejected and counted.
//!
//! - [`wheel_odometry`] and [`camera_encoder`] turn tick counts into rates;
//! - [`imu_pairing`] pairs the two IMU streams into the joint's differential rate;
//! - [`robot_ekf`] and [`camera_ekf`] fuse them (on [`ekf`], [`fusion`], [`robot_model`]);
//! - [`merged`] builds the `state` message.

pub mod camera_ekf;
pub mod camera_encoder;
pub mod ekf;
pub mod fusion;
pub mod imu_pairing;
pub mod merged;
pub mod ring;
pub mod robot_ekf;
pub mod robot_model;
pub mod wheel_odometry;

pub use camera_ekf::{CameraEkf, CameraEstimate};
pub use camera_encoder::{CameraEncoderRate, EncoderSample};
pub use fusion::{EkfCounters, FuseOutcome};
pub use imu_pairing::DifferentialImu;
pub use robot_ekf::{RobotEkf, RobotEstimate};
pub use wheel_odometry::WheelOdometry;
