//! The odometry edge between consecutive keyframes, from the control node's `state`.
//!
//! The camera pose SLAM uses is [x, y, θ + γ] either way; what differs between the paper's
//! scenarios is the uncertainty the edge carries (paper §III-D, DESIGN §6):
//! - `Merged` (x_sum): the merged pose covariance, whose yaw variance is the robot's plus the
//!   camera's;
//! - `RobotWithExactCamera` (`_NC`): the robot pose covariance, γ taken as exact.
//!
//! The control node publishes absolute (odometry-frame) covariances. The edge's covariance is the
//! growth between the two keyframes, Σ_k − Σ_{k−1}, with its translation block rotated into the
//! later keyframe's camera frame: the graph's residual is the right perturbation `δ` of
//! `x_to = x_from ⊕ z ⊕ δ`, whose translation is in the `to` frame ([`crate::graph::residual`]).
//! This is exact for a dead-reckoning estimate whose covariance only accumulates, which is what an
//! odometry chain is; when a loop-closure fix shrank the covariance in between, the difference is
//! not positive and is floored per axis ([`VARIANCE_FLOOR`]): our choice, as RTAB-Map's link
//! covariance for an external odometry is not specified in the reference.

use nalgebra::Matrix3;
use publishers::msg::state::{SlamSource, State};

use crate::graph::{Edge, EdgeKind, GraphError, Pose2};

/// Smallest variance an odometry edge claims on each axis (m², m², rad²): 1 mm and 1 mrad.
pub const VARIANCE_FLOOR: [f64; 3] = [1e-6, 1e-6, 1e-6];

/// A keyframe's camera pose and its absolute covariance, as `state` gives them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OdometrySample {
    pub camera: Pose2,
    /// Row-major 3×3 (x, y, heading) in the odometry frame.
    pub covariance: [f64; 9],
}

impl OdometrySample {
    /// The camera pose and covariance of `state`, by its `slam_source`; `None` for an unknown
    /// source.
    pub fn from_state(state: &State) -> Option<Self> {
        let [x, y, theta] = state.robot_pose;
        let heading = model::angle::wrap(theta + state.camera_angle);
        let covariance = match SlamSource::from_wire(state.slam_source)? {
            SlamSource::Merged => state.merged_pose_cov,
            SlamSource::RobotWithExactCamera => state.robot_pose_cov,
        };
        Some(Self {
            camera: Pose2::new(x, y, heading),
            covariance,
        })
    }
}

/// `m` (symmetric) with its eigenvalues raised to at least the smallest of `floor` and its
/// diagonal to at least `floor`: the nearest positive-definite matrix that claims no more
/// certainty than the floor. A NaN anywhere gives the floor itself. (Clamping only the cross
/// terms pairwise is not enough: three pairwise-bounded correlations can still be indefinite.)
pub fn with_eigenvalue_floor(m: &Matrix3<f64>, floor: &[f64; 3]) -> Matrix3<f64> {
    let diagonal = Matrix3::from_diagonal(&nalgebra::Vector3::from(*floor));
    if m.iter().any(|v| !v.is_finite()) {
        return diagonal;
    }
    let smallest = floor.iter().copied().fold(f64::INFINITY, f64::min);
    let eigen = nalgebra::SymmetricEigen::new((m + m.transpose()) * 0.5);
    let clamped = eigen.eigenvalues.map(|l| l.max(smallest));
    let mut out =
        eigen.eigenvectors * Matrix3::from_diagonal(&clamped) * eigen.eigenvectors.transpose();
    out = (out + out.transpose()) * 0.5;
    for (i, f) in floor.iter().enumerate() {
        if out[(i, i)] < *f {
            // Raising a diagonal entry of a positive-definite matrix keeps it positive definite.
            out[(i, i)] = *f;
        }
    }
    out
}

/// The odometry edge from keyframe node `from` (sample `a`) to node `to` (sample `b`).
pub fn odometry_edge(
    from: u32,
    to: u32,
    a: &OdometrySample,
    b: &OdometrySample,
) -> Result<Edge, GraphError> {
    let measurement = a.camera.between(&b.camera);
    let growth = Matrix3::from_row_slice(&b.covariance) - Matrix3::from_row_slice(&a.covariance);
    let (s, c) = b.camera.theta.sin_cos();
    // Rotation of world vectors into the later camera frame (the residual's), heading unchanged.
    let r = Matrix3::new(c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0);
    let mut cov = r * growth * r.transpose();
    cov = (cov + cov.transpose()) * 0.5;
    let cov = with_eigenvalue_floor(&cov, &VARIANCE_FLOOR);
    Edge::from_covariance(EdgeKind::Odometry, from, to, measurement, cov)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_indefinite_growth_becomes_positive_definite_and_a_definite_one_stays() {
        // Pairwise correlations of 0.99, 0.99 and −0.99: each pair is fine, the whole is not.
        let bad = Matrix3::new(1.0, 0.99, 0.99, 0.99, 1.0, -0.99, 0.99, -0.99, 1.0);
        assert!(bad.cholesky().is_none());
        let fixed = with_eigenvalue_floor(&bad, &VARIANCE_FLOOR);
        assert!(fixed.cholesky().is_some(), "{fixed}");
        assert!(fixed.symmetric_eigen().eigenvalues.min() >= 0.99e-6);
        let good = Matrix3::new(2.0, 0.3, 0.0, 0.3, 1.0, 0.1, 0.0, 0.1, 0.5);
        assert!(
            (with_eigenvalue_floor(&good, &VARIANCE_FLOOR) - good)
                .abs()
                .max()
                < 1e-14
        );
        let nan = Matrix3::new(f64::NAN, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0);
        assert_eq!(
            with_eigenvalue_floor(&nan, &VARIANCE_FLOOR),
            Matrix3::from_diagonal(&nalgebra::Vector3::from(VARIANCE_FLOOR))
        );
    }
}
