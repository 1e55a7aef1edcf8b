//! The rotational part of ATE: the error of the SLAM keyframes' camera heading against the
//! truth, after the same rigid fit as the translational ATE (issue 17).
//!
//! ATE measures positions only, and a map built from keyframes whose heading is off by tens of
//! degrees (rotated, doubled walls) can still score a low ATE. So each matched keyframe's yaw,
//! rotated by the ATE fit, is compared with the true camera yaw at its stamp, wrapped to (−π, π].
//! The reference (`slam-and-metrics.md` §3.1) reports only the translational RMSE; this is ours.

use nalgebra::{Matrix3, Rotation3, UnitQuaternion};
use serde::{Deserialize, Serialize};

use model::angle::wrap;

use crate::ate::{AteError, AteStats, associate_some};
use crate::tum::TumPose;

/// Keyframe camera-heading error after the ATE's rigid fit, degrees.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct HeadingStats {
    pub rmse_deg: f64,
    /// Largest |error|.
    pub max_deg: f64,
    /// Signed error of the last matched keyframe: where the run ends up.
    pub final_deg: f64,
    pub matched: usize,
}

/// The yaw of a TUM orientation (x, y, z, w) after rotating it by `fit`.
fn fitted_yaw(fit: &Matrix3<f64>, q: [f64; 4]) -> f64 {
    let q = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q[3], q[0], q[1], q[2]));
    let r = fit * q.to_rotation_matrix().into_inner();
    let r = Rotation3::from_matrix_unchecked(r);
    r.euler_angles().2
}

/// Heading errors of `estimate` against `truth`, matched as the ATE matched them
/// (`max_difference`), rotated by the ATE's fitted rotation `ate.rotation`.
pub fn heading_error(
    truth: &[TumPose],
    estimate: &[TumPose],
    max_difference: f64,
    ate: &AteStats,
) -> Result<HeadingStats, AteError> {
    let matches = associate_some(truth, estimate, max_difference)?;
    let r = &ate.rotation;
    let fit = Matrix3::new(
        r[0][0], r[0][1], r[0][2], r[1][0], r[1][1], r[1][2], r[2][0], r[2][1], r[2][2],
    );
    // `associate` sorts by truth time, so the last match is the run's end.
    let errors: Vec<f64> = matches
        .iter()
        .map(|m| {
            let est = fitted_yaw(&fit, estimate[m.estimate].q);
            let tru = fitted_yaw(&Matrix3::identity(), truth[m.truth].q);
            wrap(est - tru).to_degrees()
        })
        .collect();
    let n = errors.len() as f64;
    Ok(HeadingStats {
        rmse_deg: (errors.iter().map(|e| e * e).sum::<f64>() / n).sqrt(),
        max_deg: errors.iter().fold(0.0, |m: f64, e| m.max(e.abs())),
        final_deg: errors[errors.len() - 1],
        matched: errors.len(),
    })
}
