//! Geometric verification of an appearance candidate: RANSAC on 2-point SE(2) hypotheses over
//! word-matched features, refit on the inliers, covariance from the inlier residuals.

use nalgebra::Matrix3;
use rand_chacha::rand_core::RngCore;

use super::correspondence::{Pair, pairs};
use super::error::LoopError;
use super::rigid::{from_two, procrustes, residual2};
use super::settings::VerifySettings;
use super::signature::Signature;
use crate::graph::Pose2;

/// Refit rounds after RANSAC: refit on the inliers, recount, until the set stops changing.
const REFIT_ROUNDS: usize = 5;

/// An accepted closure.
#[derive(Clone, Debug, PartialEq)]
pub struct Match {
    /// The query camera's pose in the candidate camera's frame (`c ≈ T ⊕ q`): the measurement
    /// of a pose-graph edge candidate → query, in camera frames.
    pub transform: Pose2,
    /// One-to-one inlier pairs under `transform`.
    pub inliers: usize,
    /// Putative pairs RANSAC sampled from.
    pub correspondences: usize,
    /// Root-mean-square inlier distance, m.
    pub rms: f64,
    /// Covariance of `(x, y, θ)` of `transform`: `σ² (JᵀJ)⁻¹`, σ² from the inlier residuals
    /// (2n − 3 degrees of freedom, floored by [`VerifySettings::min_residual_sigma`]).
    pub covariance: Matrix3<f64>,
}

/// Why a candidate was not accepted.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Rejection {
    /// A side has fewer features than `min_inliers`: the check could never pass.
    TooFewFeatures {
        query: usize,
        candidate: usize,
        needed: usize,
    },
    /// Fewer word-matched pairs than `min_inliers`.
    TooFewCorrespondences { found: usize, needed: usize },
    /// The best hypothesis, refitted, explains too few pairs (e.g. perceptual aliasing).
    TooFewInliers { inliers: usize, needed: usize },
    /// The inliers do not determine a transform (e.g. all at one point).
    Degenerate,
}

/// The outcome of [`verify`].
#[derive(Clone, Debug, PartialEq)]
pub enum Verification {
    Accepted(Match),
    Rejected(Rejection),
}

impl Verification {
    /// The match, if accepted.
    pub fn accepted(&self) -> Option<&Match> {
        match self {
            Verification::Accepted(m) => Some(m),
            Verification::Rejected(_) => None,
        }
    }
}

/// A uniform index below `n` (n > 0) from 32 random bits (Lemire's multiply-shift; the bias is
/// below n / 2³², irrelevant for sampling).
fn index_below(rng: &mut impl RngCore, n: usize) -> usize {
    ((u64::from(rng.next_u32()) * n as u64) >> 32) as usize
}

/// Reusable buffers of the one-to-one inlier count.
struct Scratch {
    /// Best (r², pair index) per query feature.
    best_q: Vec<Option<(f64, usize)>>,
    /// Best (r², pair index) per candidate feature, after the query-side pass.
    best_c: Vec<Option<(f64, usize)>>,
}

impl Scratch {
    /// One-to-one inliers of `t`: each query feature keeps its closest pair within the
    /// threshold, then each candidate feature keeps the closest of the pairs that claim it (a
    /// greedy assignment: with repeated words, one point must not count twice). Returns the
    /// inlier pair indices in ascending order and the sum of their squared residuals.
    fn inliers(
        &mut self,
        t: &Pose2,
        query: &Signature,
        candidate: &Signature,
        pairs: &[Pair],
        thr2: f64,
    ) -> (Vec<usize>, f64) {
        self.best_q.iter_mut().for_each(|b| *b = None);
        self.best_c.iter_mut().for_each(|b| *b = None);
        let (qf, cf) = (query.features(), candidate.features());
        for (k, p) in pairs.iter().enumerate() {
            let r2 = residual2(t, qf[p.query].point, cf[p.candidate].point);
            if r2 < thr2 && self.best_q[p.query].is_none_or(|(b, _)| r2 < b) {
                self.best_q[p.query] = Some((r2, k));
            }
        }
        for &(r2, k) in self.best_q.iter().flatten() {
            let slot = &mut self.best_c[pairs[k].candidate];
            if slot.is_none_or(|(b, _)| r2 < b) {
                *slot = Some((r2, k));
            }
        }
        let mut chosen: Vec<usize> = self.best_c.iter().flatten().map(|&(_, k)| k).collect();
        chosen.sort_unstable();
        let sum = chosen
            .iter()
            .map(|&k| residual2(t, qf[pairs[k].query].point, cf[pairs[k].candidate].point))
            .sum();
        (chosen, sum)
    }
}

/// Checks that `candidate` shows the same place as `query` and, if so, measures the relative
/// camera transform.
///
/// Deterministic given the RNG's state: pairs come in word order, the sampler is the only
/// randomness, and ties between hypotheses keep the first found. Errors only on bad settings;
/// any input signature, however poor, gives a [`Verification`].
pub fn verify(
    query: &Signature,
    candidate: &Signature,
    settings: &VerifySettings,
    rng: &mut impl RngCore,
) -> Result<Verification, LoopError> {
    settings.validate()?;
    let needed = settings.min_inliers;
    if query.len() < needed || candidate.len() < needed {
        return Ok(Verification::Rejected(Rejection::TooFewFeatures {
            query: query.len(),
            candidate: candidate.len(),
            needed,
        }));
    }
    let pairs = pairs(
        query,
        candidate,
        settings.max_pairs_per_word,
        settings.max_correspondences,
    );
    if pairs.len() < needed {
        return Ok(Verification::Rejected(Rejection::TooFewCorrespondences {
            found: pairs.len(),
            needed,
        }));
    }
    let (qf, cf) = (query.features(), candidate.features());
    let thr = settings.inlier_distance;
    let thr2 = thr * thr;
    let mut scratch = Scratch {
        best_q: vec![None; qf.len()],
        best_c: vec![None; cf.len()],
    };

    // RANSAC: the hypothesis with the most inliers, then the smaller residual sum.
    let mut best: Option<(Pose2, usize, f64)> = None;
    for _ in 0..settings.iterations {
        let i = index_below(rng, pairs.len());
        let j = index_below(rng, pairs.len());
        let (a, b) = (pairs[i], pairs[j]);
        if a.query == b.query || a.candidate == b.candidate {
            continue;
        }
        let (q0, q1) = (qf[a.query].point, qf[b.query].point);
        let (c0, c1) = (cf[a.candidate].point, cf[b.candidate].point);
        let dq = (q1[0] - q0[0]).hypot(q1[1] - q0[1]);
        let dc = (c1[0] - c0[0]).hypot(c1[1] - c0[1]);
        // A rigid motion keeps distances: a sample that does not cannot be two true matches.
        if dq < settings.min_sample_separation || (dq - dc).abs() > 2.0 * thr {
            continue;
        }
        let Some(t) = from_two(q0, q1, c0, c1) else {
            continue;
        };
        let (inl, sum) = scratch.inliers(&t, query, candidate, &pairs, thr2);
        let better = match best {
            None => true,
            Some((_, n, s)) => inl.len() > n || (inl.len() == n && sum < s),
        };
        if better {
            best = Some((t, inl.len(), sum));
        }
    }
    let Some((mut t, _, _)) = best else {
        return Ok(Verification::Rejected(Rejection::TooFewInliers {
            inliers: 0,
            needed,
        }));
    };

    // Refit on the inliers until the set is stable: the 2-point sample carries its two points'
    // noise, the least-squares fit averages all inliers'. The fit always replaces the sample, and
    // the transform returned is the least-squares fit of the inlier set returned.
    let (mut inl, _) = scratch.inliers(&t, query, candidate, &pairs, thr2);
    for round in 0..REFIT_ROUNDS {
        let fit = procrustes(
            inl.iter()
                .map(|&k| (qf[pairs[k].query].point, cf[pairs[k].candidate].point)),
        );
        let Some(refit) = fit else {
            return Ok(Verification::Rejected(Rejection::Degenerate));
        };
        t = refit;
        if round + 1 == REFIT_ROUNDS {
            break;
        }
        let (next, _) = scratch.inliers(&t, query, candidate, &pairs, thr2);
        if next == inl || next.len() < 2 {
            break;
        }
        inl = next;
    }
    if inl.len() < needed {
        return Ok(Verification::Rejected(Rejection::TooFewInliers {
            inliers: inl.len(),
            needed,
        }));
    }

    match covariance(&t, &inl, &pairs, query, candidate, settings) {
        Some((covariance, rms)) => Ok(Verification::Accepted(Match {
            transform: t,
            inliers: inl.len(),
            correspondences: pairs.len(),
            rms,
            covariance,
        })),
        None => Ok(Verification::Rejected(Rejection::Degenerate)),
    }
}

/// `σ² (JᵀJ)⁻¹` of the fit at `t`, and the RMS inlier distance.
///
/// The residual of pair (q, c) is `R(θ) q + t − c`; its Jacobian in `(x, y, θ)` is
/// `[I₂ | R′(θ) q]`, with `R′ q = (−(Rq)_y, (Rq)_x)`. σ² is the per-axis residual variance with
/// 2n − 3 degrees of freedom, floored so few, lucky residuals cannot claim a near-exact closure.
fn covariance(
    t: &Pose2,
    inliers: &[usize],
    pairs: &[Pair],
    query: &Signature,
    candidate: &Signature,
    settings: &VerifySettings,
) -> Option<(Matrix3<f64>, f64)> {
    let (qf, cf) = (query.features(), candidate.features());
    let (s, c) = t.theta.sin_cos();
    let mut jtj = Matrix3::<f64>::zeros();
    let mut sum2 = 0.0;
    for &k in inliers {
        let q = qf[pairs[k].query].point;
        sum2 += residual2(t, q, cf[pairs[k].candidate].point);
        let (a, b) = (c * q[0] - s * q[1], s * q[0] + c * q[1]);
        let rows = [[1.0, 0.0, -b], [0.0, 1.0, a]];
        for row in rows {
            for i in 0..3 {
                for j in 0..3 {
                    jtj[(i, j)] += row[i] * row[j];
                }
            }
        }
    }
    let n = inliers.len();
    let dof = (2 * n).checked_sub(3).filter(|&d| d > 0)? as f64;
    let sigma2 = (sum2 / dof).max(settings.min_residual_sigma * settings.min_residual_sigma);
    let cov = jtj.try_inverse()? * sigma2;
    let cov = (cov + cov.transpose()) * 0.5;
    let ok = cov.iter().all(|v| v.is_finite()) && (0..3).all(|i| cov[(i, i)] > 0.0);
    ok.then_some((cov, (sum2 / n as f64).sqrt()))
}
