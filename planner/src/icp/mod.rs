//! ICP scan matching: the body motion between two laser scans, for the robot EKF (`odom/icp`).
//!
//! [`ScanPoints`] holds a scan's valid returns; [`Icp::align`] runs point-to-line ICP
//! (Censi's PL-ICP idea, reference §2.6) from the motion prior of the state estimate and returns an
//! [`IcpResult`] whose [`IcpStatus`] says whether it may be fused; [`to_odometry`] turns a
//! converged result into an [`IcpOdometry`](publishers::msg::localization::IcpOdometry).
//!
//! Pure and deterministic (DESIGN §2): no clock, no unordered iteration, fixed-size buffers and
//! nalgebra types only, so the same inputs give bit-identical outputs and a call allocates nothing.

mod align;
pub mod kdtree;
mod lines;
mod odometry;
mod points;
mod se2;
mod settings;

pub use align::{Icp, IcpResult, IcpStatus};
pub use odometry::to_odometry;
pub use points::{MAX_POINTS, ScanPoints};
pub use se2::Se2;
pub use settings::{IcpSettings, IcpSettingsError};
