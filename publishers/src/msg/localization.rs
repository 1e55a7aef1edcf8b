//! What the planner feeds back into the robot EKF: scan-matching odometry (`odom/icp`) and loop-closure
//! position fixes (`loc/fix`).

use bytemuck::{Pod, Zeroable};
use iceoryx2::prelude::ZeroCopySend;

use crate::header::Header;
use crate::message::impl_message;
use crate::msg::ground_truth::MAX_COORD;
use crate::validate::{Invalid, covariance, in_range};

/// Body twist estimated by matching consecutive scans.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable, ZeroCopySend)]
#[type_name("swivel.IcpOdometry")]
pub struct IcpOdometry {
    pub header: Header,
    /// Body twist vx, vy (m/s), ω (rad/s), averaged over the interval between the two scans.
    pub twist: [f64; 3],
    /// Covariance of `twist`, row-major 3×3.
    pub twist_cov: [f64; 9],
    /// Interval between the matched scans, s.
    pub interval: f64,
    /// Fraction of points with a correspondence, 0–1.
    pub inlier_ratio: f64,
}

impl IcpOdometry {
    fn check(&self) -> Result<(), Invalid> {
        in_range("twist", &self.twist, -100.0, 100.0)?;
        covariance("twist_cov", &self.twist_cov, 3)?;
        in_range("interval", &[self.interval], 1e-6, 60.0)?;
        in_range("inlier_ratio", &[self.inlier_ratio], 0.0, 1.0)
    }
}
impl_message!(IcpOdometry, "swivel.IcpOdometry");

/// Corrected position of the base after a loop closure, in the odometry frame.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable, ZeroCopySend)]
#[type_name("swivel.LocFix")]
pub struct LocFix {
    pub header: Header,
    /// x, y, m.
    pub position: [f64; 2],
    /// Covariance of `position`, row-major 2×2.
    pub position_cov: [f64; 4],
}

impl LocFix {
    fn check(&self) -> Result<(), Invalid> {
        in_range("position", &self.position, -MAX_COORD, MAX_COORD)?;
        covariance("position_cov", &self.position_cov, 2)
    }
}
impl_message!(LocFix, "swivel.LocFix");
