//! Loop closures per metre travelled, the paper's measure of how often the SLAM back end
//! re-recognised places (reference `slam-and-metrics.md` §3.4, `original-implementation.md` §7.3).
//!
//! The paper divides (global + proximity closures at the end of the run) by the path length, the
//! sum of planar (x, y) step lengths between consecutive poses. It took those poses from
//! `rtabmap_odom.txt` (odometry of the graph nodes); we measure the ground-truth path
//! (`ground_truth.tum`), as the issue asks, so drift cannot change the denominator. Callers pass
//! the count of *accepted* closures (rejected ones never entered the paper's count either).

use thiserror::Error;

use crate::tum::TumPose;

/// Why loops per metre could not be computed.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum LoopsError {
    #[error("path length must be finite and > 0 m, got {0}")]
    PathLength(f64),
}

/// Planar path length of a trajectory in file order, m: Σ ‖(xᵢ₊₁, yᵢ₊₁) − (xᵢ, yᵢ)‖. z is ignored
/// as in the notebook. Fewer than two poses give 0.
pub fn path_length_m(poses: &[TumPose]) -> f64 {
    poses
        .windows(2)
        .map(|w| (w[1].p[0] - w[0].p[0]).hypot(w[1].p[1] - w[0].p[1]))
        .sum()
}

/// Accepted loop closures per metre of `path_length_m`.
pub fn loops_per_metre(accepted_closures: u64, path_length_m: f64) -> Result<f64, LoopsError> {
    if !(path_length_m.is_finite() && path_length_m > 0.0) {
        return Err(LoopsError::PathLength(path_length_m));
    }
    Ok(accepted_closures as f64 / path_length_m)
}
