//! What the back end keeps of each keyframe, so that closures and the map can be recomputed after
//! the frame's messages are gone.

use crate::graph::Pose2;
use crate::icp::ScanPoints;
use crate::loops::Signature;
use crate::mapping::DepthRays;

use super::odometry::OdometrySample;

/// A keyframe's lidar scan, in the frame it was taken in.
#[derive(Debug, Clone)]
pub struct KeyframeScan {
    /// The valid returns in the base frame at the scan's instant.
    pub points: ScanPoints,
    /// That base frame's pose in the keyframe's camera frame: `camera⁻¹ ⊕ base_at_scan`, both
    /// odometry-frame poses. It holds the joint angle (−γ) and the motion between the scan and
    /// the frame, which odometry measures well over a fraction of a second.
    pub in_camera: Pose2,
}

/// One keyframe (graph node `id`).
#[derive(Debug, Clone)]
pub struct Keyframe {
    pub id: u32,
    pub stamp_ns: u64,
    /// The camera pose and covariance in the odometry frame.
    pub odometry: OdometrySample,
    /// Camera joint angle γ, rad.
    pub camera_angle: f64,
    pub signature: Signature,
    /// The rays the map is built from (see [`super::map_rays`]).
    pub rays: DepthRays,
    /// The map-frame camera pose its rays are in the grid at.
    pub drawn: Pose2,
    pub scan: Option<KeyframeScan>,
}

/// A keyframe as callers see it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KeyframeInfo {
    pub id: u32,
    pub stamp_ns: u64,
    /// The optimised camera pose in the map frame.
    pub pose: Pose2,
    /// Camera joint angle γ, rad (base heading = `pose.theta − camera_angle`).
    pub camera_angle: f64,
    /// Visual words (features) of its signature.
    pub words: usize,
}
