//! Turning a verified match into a loop-closure edge between two keyframes' camera poses.
//!
//! Graph nodes are camera poses `[x, y, θ + γ]`. The edge residual ([`crate::graph::residual`])
//! is the error `δ` with `x_to = x_from ⊕ z ⊕ δ`: a right perturbation, in the `to` node's frame.
//! The visual verifier and the scan matcher both report the covariance of their transform's global
//! parameters `(x, y, θ)` (`t_true = t + dt`), so each covariance is carried into that right
//! perturbation before it becomes an edge: `dt = R(θ)·δ_t`.
//!
//! A scan is matched in the frame it was taken in: the base frame at the scan's instant, whose
//! pose in the keyframe's camera frame the keyframe keeps (`s`, see [`super::keyframe`]). A match
//! `T` (the newer scan's frame in the older one's) gives the camera-pose edge `z = s_old ⊕ T ⊕
//! s_new⁻¹`; a right perturbation `δ` of `T` is `Ad(s_new)·δ` on `z`.

use nalgebra::Matrix3;

use crate::graph::{Edge, EdgeKind, GraphError, Pose2};
use crate::icp::Se2;
use crate::loops::Match;

pub fn to_se2(p: &Pose2) -> Se2 {
    Se2::new(p.x, p.y, p.theta)
}

pub fn to_pose2(t: &Se2) -> Pose2 {
    Pose2::new(t.x, t.y, t.theta)
}

/// The covariance of the right perturbation of `t`, from the covariance of its global
/// parameters: `G Σ Gᵀ`, `G = diag(R(θ)ᵀ, 1)`.
pub fn right_perturbation_covariance(t: &Pose2, global: &Matrix3<f64>) -> Matrix3<f64> {
    let (s, c) = t.theta.sin_cos();
    let g = Matrix3::new(c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0);
    symmetric(&(g * global * g.transpose()))
}

/// The adjoint of `a`: how a right perturbation `δ` moves when conjugated, `a ⊕ δ ⊕ a⁻¹ ≈
/// Ad(a)·δ`, with `Ad(a) = [[R, (t_y, −t_x)ᵀ], [0, 1]]`.
pub fn adjoint(a: &Pose2) -> Matrix3<f64> {
    let (s, c) = a.theta.sin_cos();
    Matrix3::new(c, -s, a.y, s, c, -a.x, 0.0, 0.0, 1.0)
}

/// The visual closure edge `older → newer` from a verification of the newer keyframe's
/// signature (the query) against the older one's: [`Match::transform`] is already the newer camera
/// pose in the older camera's frame.
pub fn visual_edge(older: u32, newer: u32, m: &Match) -> Result<Edge, GraphError> {
    let z = m.transform;
    Edge::from_covariance(
        EdgeKind::LoopClosure,
        older,
        newer,
        z,
        right_perturbation_covariance(&z, &m.covariance),
    )
}

/// The proximity closure edge `older → newer` from a scan match `t` (the newer scan's frame in
/// the older scan's, global-parameter covariance `cov`, already scaled), with `s_older` and
/// `s_newer` each scan frame's pose in its keyframe's camera frame.
pub fn proximity_edge(
    older: u32,
    newer: u32,
    s_older: &Pose2,
    s_newer: &Pose2,
    t: &Pose2,
    cov: &Matrix3<f64>,
) -> Result<Edge, GraphError> {
    let z = s_older.compose(t).compose(&s_newer.inverse());
    let ad = adjoint(s_newer);
    let on_t = right_perturbation_covariance(t, cov);
    Edge::from_covariance(
        EdgeKind::LoopClosure,
        older,
        newer,
        z,
        symmetric(&(ad * on_t * ad.transpose())),
    )
}

/// The prior of a scan match from the graph's current poses: the newer scan frame in the older.
pub fn scan_prior(
    older_camera: &Pose2,
    s_older: &Pose2,
    newer_camera: &Pose2,
    s_newer: &Pose2,
) -> Pose2 {
    older_camera
        .compose(s_older)
        .between(&newer_camera.compose(s_newer))
}

/// How far a closure would move the newer node: the distance between the position the closure
/// implies for it (`older ⊕ z`) and its current estimate, m.
pub fn implied_correction(older: &Pose2, newer: &Pose2, z: &Pose2) -> f64 {
    older.compose(z).distance(newer)
}

fn symmetric(m: &Matrix3<f64>) -> Matrix3<f64> {
    (m + m.transpose()) * 0.5
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `a ⊕ δ ⊕ a⁻¹` against `Ad(a)·δ` for a small δ.
    #[test]
    fn adjoint_matches_conjugation() {
        let a = Pose2::new(0.7, -1.2, 2.1);
        let d = Pose2::new(1e-6, -2e-6, 1.5e-6);
        let c = a.compose(&d).compose(&a.inverse());
        let lin = adjoint(&a) * nalgebra::Vector3::new(d.x, d.y, d.theta);
        for (got, want) in [(c.x, lin.x), (c.y, lin.y), (c.theta, lin.z)] {
            assert!((got - want).abs() < 1e-11, "{got} {want}");
        }
    }

    /// A global-parameter variance only along world x becomes, in the frame of a transform
    /// turned by π/2, a variance only along its −y axis.
    #[test]
    fn right_perturbation_rotates_translation_into_the_transform_frame() {
        let t = Pose2::new(1.0, 2.0, std::f64::consts::FRAC_PI_2);
        let global = Matrix3::from_diagonal(&nalgebra::Vector3::new(4.0, 1.0, 0.5));
        let r = right_perturbation_covariance(&t, &global);
        assert!((r[(0, 0)] - 1.0).abs() < 1e-12 && (r[(1, 1)] - 4.0).abs() < 1e-12);
        assert_eq!(r[(2, 2)], 0.5);
    }

    /// The edge of a scan match reproduces the camera poses the scans were taken from.
    #[test]
    fn proximity_edge_is_the_relative_camera_pose() {
        let (older, newer) = (Pose2::new(1.0, 1.0, 0.3), Pose2::new(1.4, 0.8, 1.2));
        let (s_o, s_n) = (Pose2::new(0.02, 0.0, -0.5), Pose2::new(-0.01, 0.03, 0.4));
        let t = scan_prior(&older, &s_o, &newer, &s_n);
        let e = proximity_edge(0, 5, &s_o, &s_n, &t, &(Matrix3::identity() * 1e-4)).unwrap();
        let want = older.between(&newer);
        assert!((e.measurement.x - want.x).abs() < 1e-12);
        assert!((e.measurement.y - want.y).abs() < 1e-12);
        assert!((e.measurement.theta - want.theta).abs() < 1e-12);
    }
}
