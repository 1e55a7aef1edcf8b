//! The SLAM back end's front half: which `state` messages become keyframes ([`keyframes`]) and the
//! odometry edge between consecutive keyframes, with the information the paper's experiment is
//! about ([`odometry`]: the merged estimate's summed covariance, or the robot's with γ exact).

pub mod keyframes;
pub mod odometry;

pub use keyframes::{KeyframeRule, KeyframeSelector};
pub use odometry::{OdometrySample, odometry_edge};
