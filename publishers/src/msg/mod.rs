//! Every message type of DESIGN §3, one file per family, with units in the field docs.
//!
//! Conventions: SI units (m, rad, s, m/s, rad/s, m/s²); angles in radians, yaw counter-clockwise
//! from the world x axis, wrapped to [-π, π] where a field says "wrapped"; body-frame twists are
//! (forward x, left y, yaw rate); covariances are row-major; `count` fields say how many leading
//! array entries are in use, the rest are zero; `reserved*` fields are explicit padding and must be 0.

pub mod camera;
pub mod clock;
pub mod control;
pub mod diagnostics;
pub mod encoders;
pub mod ground_truth;
pub mod imu;
pub mod localization;
pub mod plan;
pub mod scan;
pub mod state;
