//! The SLAM back end (DESIGN §6): which frames become keyframes ([`keyframes`]), the odometry
//! edge between them with the information the paper's experiment is about ([`odometry`]: the
//! merged estimate's summed covariance, or the robot's with γ exact), and [`backend`], which
//! joins them with the pose graph, loop detection, scan matching and the occupancy map.
//!
//! - [`backend`]: [`SlamBackend`], frame in, keyframes, closures and map out
//! - [`keyframe`]: what is kept of a keyframe
//! - [`closures`]: verified matches as camera-pose closure edges (frames and covariances)
//! - [`proximity`]: the candidates of proximity closures (radius and graph depth)
//! - [`map_rays`]: a frame's depth rays as the map uses them
//! - [`closure_log`]: the record of closure attempts and `loops.csv`
//! - [`slam_tum`]: the `slam.tum` file
//! - [`edges_csv`]: the final graph's edges, `edges.csv`
//! - [`error`]

pub mod backend;
pub mod closure_log;
pub mod closures;
pub mod edges_csv;
pub mod error;
pub mod keyframe;
pub mod keyframes;
pub mod map_rays;
pub mod odometry;
pub mod proximity;
pub mod slam_tum;

pub use backend::{
    FrameInput, FrameOutcome, MAX_PROXIMITY_ATTEMPTS, RANSAC_SEED, REASSEMBLY_TOLERANCE_CELLS,
    SlamBackend,
};
pub use closure_log::{
    ClosureKind, ClosureReason, ClosureRecord, LOOPS_CSV_HEADER, write_loops_csv,
};
pub use edges_csv::{EDGES_CSV_HEADER, write_edges_csv};
pub use error::SlamError;
pub use keyframe::KeyframeInfo;
pub use keyframes::{KeyframeRule, KeyframeSelector};
pub use map_rays::map_rays;
pub use odometry::{OdometrySample, odometry_edge};
pub use slam_tum::write_slam_tum;
