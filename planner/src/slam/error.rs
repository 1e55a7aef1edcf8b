//! The SLAM back end's typed errors: bad input or settings are reported, never a panic.

use crate::graph::GraphError;
use crate::icp::IcpSettingsError;
use crate::loops::LoopError;
use crate::mapping::MappingError;

/// What can go wrong setting up the back end or offering it a frame.
#[derive(Debug, thiserror::Error)]
pub enum SlamError {
    /// A frame's pose, camera angle, covariance or scan pose is NaN or infinite. The frame is
    /// refused whole and the back end is left as it was.
    #[error("frame at {stamp_ns} ns: {what} is not finite")]
    NotFinite { stamp_ns: u64, what: &'static str },
    /// A frame's depth rays cannot be mapped (a depth not > 0, bad bearings or range). The frame
    /// is refused whole and the back end is left as it was.
    #[error("frame at {stamp_ns} ns: depth rays: {what}")]
    Rays { stamp_ns: u64, what: &'static str },
    /// A setting derived from the configuration is out of range.
    #[error("settings: {field} {message}")]
    BadSettings {
        field: &'static str,
        message: &'static str,
    },
    #[error("pose graph: {0}")]
    Graph(#[from] GraphError),
    #[error("map: {0}")]
    Mapping(#[from] MappingError),
    #[error("loop detection: {0}")]
    Loop(#[from] LoopError),
    #[error("scan matcher: {0}")]
    Icp(#[from] IcpSettingsError),
}
