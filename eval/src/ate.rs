//! Absolute trajectory error (ATE) of an estimated trajectory against ground truth, as the paper
//! computed it with the TUM benchmark's `evaluate_ate.py` (reference `slam-and-metrics.md` §3.1,
//! `original-implementation.md` §7.2).
//!
//! Three steps, each as the TUM tool does them:
//! 1. associate poses by timestamp: every pair closer than `max_difference` is a candidate, and
//!    candidates are taken greedily, closest first, each pose used at most once (`associate.py`);
//! 2. fit a rigid motion (rotation + translation, **no scale**) in 3-D with Horn's closed form via
//!    the SVD of the cross-covariance, with the determinant correction against reflections;
//! 3. report statistics of the translational residuals ‖R·pᵢ + t − qᵢ‖ (the table uses the RMSE).
//!
//! 3-D rather than SE(2): it is what the paper ran, and it equals the planar fit when z is constant
//! (reference §3.1, "SE(2) version").

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::tum::TumPose;

/// The TUM tool's default largest timestamp difference for a match, s; the paper kept it
/// (reference §3.1). evo's default is 0.01 s.
pub const DEFAULT_MAX_DIFFERENCE_S: f64 = 0.02;

/// A matched pair: indices into the ground-truth and estimated trajectories.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Association {
    pub truth: usize,
    pub estimate: usize,
}

/// ATE statistics over the matched poses, metres (evo's and TUM's set, plus the match count).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AteStats {
    pub rmse: f64,
    pub mean: f64,
    /// Middle residual; the mean of the two middle ones for an even count (as numpy's median).
    pub median: f64,
    pub std: f64,
    pub min: f64,
    pub max: f64,
    pub sse: f64,
    pub matched: usize,
    /// The fitted rotation (row-major) and translation taking the estimate onto the truth.
    pub rotation: [[f64; 3]; 3],
    pub translation: [f64; 3],
}

/// Why the ATE could not be computed.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum AteError {
    #[error("max timestamp difference must be finite and > 0, got {0}")]
    MaxDifference(f64),
    #[error("{which} pose {index} has a non-finite timestamp or position")]
    NonFinite { which: &'static str, index: usize },
    #[error(
        "no estimated pose is within {max_difference} s of a ground-truth pose \
         ({truth} truth, {estimate} estimated poses)"
    )]
    NoMatches {
        truth: usize,
        estimate: usize,
        max_difference: f64,
    },
    #[error("the SVD of the cross-covariance did not converge")]
    Svd,
}

/// Matches estimated to ground-truth poses by timestamp, as the TUM `associate.py` does:
/// candidates are pairs with |t_truth − t_est| < `max_difference`, taken closest first (ties by
/// truth time, then estimate time), each pose at most once; the result is sorted by truth time.
pub fn associate(
    truth: &[TumPose],
    estimate: &[TumPose],
    max_difference: f64,
) -> Result<Vec<Association>, AteError> {
    if !(max_difference.is_finite() && max_difference > 0.0) {
        return Err(AteError::MaxDifference(max_difference));
    }
    check_finite("ground-truth", truth)?;
    check_finite("estimated", estimate)?;

    // Truth indices by time, so each estimate finds its window by binary search instead of the
    // tool's all-pairs scan (same candidates, n log n).
    let mut by_time: Vec<usize> = (0..truth.len()).collect();
    by_time.sort_by(|&a, &b| truth[a].t.total_cmp(&truth[b].t).then(a.cmp(&b)));

    let mut candidates: Vec<(f64, usize, usize)> = Vec::new();
    for (e, pose) in estimate.iter().enumerate() {
        let lo = pose.t - max_difference;
        let start = by_time.partition_point(|&i| truth[i].t <= lo);
        for &g in &by_time[start..] {
            let diff = (truth[g].t - pose.t).abs();
            if truth[g].t >= pose.t + max_difference {
                break;
            }
            if diff < max_difference {
                candidates.push((diff, g, e));
            }
        }
    }
    candidates.sort_by(|a, b| {
        a.0.total_cmp(&b.0)
            .then(truth[a.1].t.total_cmp(&truth[b.1].t))
            .then(estimate[a.2].t.total_cmp(&estimate[b.2].t))
            .then(a.1.cmp(&b.1))
            .then(a.2.cmp(&b.2))
    });

    let mut truth_used = vec![false; truth.len()];
    let mut estimate_used = vec![false; estimate.len()];
    let mut matches = Vec::new();
    for (_, g, e) in candidates {
        if !truth_used[g] && !estimate_used[e] {
            truth_used[g] = true;
            estimate_used[e] = true;
            matches.push(Association {
                truth: g,
                estimate: e,
            });
        }
    }
    matches.sort_by(|a, b| {
        truth[a.truth]
            .t
            .total_cmp(&truth[b.truth].t)
            .then(a.truth.cmp(&b.truth))
    });
    Ok(matches)
}

/// [`associate`], with no match at all an error: every metric over the matches needs one.
pub fn associate_some(
    truth: &[TumPose],
    estimate: &[TumPose],
    max_difference: f64,
) -> Result<Vec<Association>, AteError> {
    let matches = associate(truth, estimate, max_difference)?;
    if matches.is_empty() {
        return Err(AteError::NoMatches {
            truth: truth.len(),
            estimate: estimate.len(),
            max_difference,
        });
    }
    Ok(matches)
}

/// ATE of `estimate` against `truth`: association within `max_difference` seconds, rigid fit
/// without scale, statistics of the translational residuals.
pub fn ate(
    truth: &[TumPose],
    estimate: &[TumPose],
    max_difference: f64,
) -> Result<AteStats, AteError> {
    let matches = associate_some(truth, estimate, max_difference)?;
    let q: Vec<Vector3<f64>> = matches
        .iter()
        .map(|m| Vector3::from(truth[m.truth].p))
        .collect();
    let p: Vec<Vector3<f64>> = matches
        .iter()
        .map(|m| Vector3::from(estimate[m.estimate].p))
        .collect();
    let (r, t) = horn_rigid(&p, &q)?;

    let mut errors: Vec<f64> = p
        .iter()
        .zip(&q)
        .map(|(pi, qi)| (r * pi + t - qi).norm())
        .collect();
    let n = errors.len() as f64;
    let sse: f64 = errors.iter().map(|e| e * e).sum();
    let mean = errors.iter().sum::<f64>() / n;
    // Population std, as numpy's default (evo and TUM both use it).
    let std = (errors.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / n).sqrt();
    errors.sort_by(f64::total_cmp);
    let mid = errors.len() / 2;
    let median = if errors.len() % 2 == 1 {
        errors[mid]
    } else {
        0.5 * (errors[mid - 1] + errors[mid])
    };
    Ok(AteStats {
        rmse: (sse / n).sqrt(),
        mean,
        median,
        std,
        min: errors[0],
        max: errors[errors.len() - 1],
        sse,
        matched: errors.len(),
        rotation: [
            [r[(0, 0)], r[(0, 1)], r[(0, 2)]],
            [r[(1, 0)], r[(1, 1)], r[(1, 2)]],
            [r[(2, 0)], r[(2, 1)], r[(2, 2)]],
        ],
        translation: [t.x, t.y, t.z],
    })
}

/// The rotation R and translation t minimising Σ‖R·pᵢ + t − qᵢ‖² (Horn / Umeyama with c = 1).
///
/// Degenerate sets (one point, collinear points) have many minimisers; any one the SVD yields
/// gives the same residuals, so unlike evo this does not refuse them.
fn horn_rigid(
    p: &[Vector3<f64>],
    q: &[Vector3<f64>],
) -> Result<(Matrix3<f64>, Vector3<f64>), AteError> {
    let n = p.len() as f64;
    let p_mean = p.iter().sum::<Vector3<f64>>() / n;
    let q_mean = q.iter().sum::<Vector3<f64>>() / n;
    let mut w = Matrix3::zeros();
    for (pi, qi) in p.iter().zip(q) {
        w += (qi - q_mean) * (pi - p_mean).transpose();
    }
    let svd = w.try_svd(true, true, 1e-15, 10_000).ok_or(AteError::Svd)?;
    let (u, v_t) = match (svd.u, svd.v_t) {
        (Some(u), Some(v_t)) => (u, v_t),
        _ => return Err(AteError::Svd),
    };
    // Flip the weakest axis when U·Vᵀ would be a reflection: the best *proper* rotation. The
    // weakest is looked up rather than assumed last, so the SVD's ordering does not matter.
    let mut s = Matrix3::identity();
    if u.determinant() * v_t.determinant() < 0.0 {
        let sv = svd.singular_values;
        let weakest = (0..3).fold(0, |k, i| if sv[i] < sv[k] { i } else { k });
        s[(weakest, weakest)] = -1.0;
    }
    let r = u * s * v_t;
    Ok((r, q_mean - r * p_mean))
}

fn check_finite(which: &'static str, poses: &[TumPose]) -> Result<(), AteError> {
    match poses
        .iter()
        .position(|x| !(x.t.is_finite() && x.p.iter().all(|v| v.is_finite())))
    {
        Some(index) => Err(AteError::NonFinite { which, index }),
        None => Ok(()),
    }
}
