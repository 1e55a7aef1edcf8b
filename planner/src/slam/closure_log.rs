//! The record of every loop-closure attempt, and `loops.csv`, the run file that lists them.

use std::io::{self, Write};

/// Where a closure hypothesis came from (RTAB-Map counts the two separately, reference §2.3).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ClosureKind {
    /// Appearance: tf-idf place match, verified on the features (a global closure).
    Visual,
    /// Space: ICP of the scans of nodes near the current optimised pose (a local closure).
    Proximity,
}

impl ClosureKind {
    pub fn as_str(self) -> &'static str {
        match self {
            ClosureKind::Visual => "visual",
            ClosureKind::Proximity => "proximity",
        }
    }
}

/// Why an attempt ended as it did, one value per row of `loops.csv`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ClosureReason {
    /// Kept: the optimised graph fits within the σ limit.
    Accepted,
    /// Visual: a side had fewer features than the inliers needed.
    TooFewFeatures,
    /// Visual: fewer word-matched pairs than the inliers needed.
    TooFewCorrespondences,
    /// Visual: the best rigid fit explained too few pairs (perceptual aliasing).
    TooFewInliers,
    /// Visual: the inliers do not determine a transform.
    Degenerate,
    /// Proximity: too few scan points or correspondences.
    IcpTooFewPoints,
    /// Proximity: a direction is unobserved (a corridor).
    IcpDegenerate,
    /// Proximity: the match lies farther from the graph's prior than the matcher's caps.
    IcpCorrectionTooLarge,
    /// Proximity: the matcher did not converge.
    IcpNotConverged,
    /// Proximity: the prior from the graph was not finite.
    IcpInvalidPrior,
    /// The closure would move the current node by more than `max_loop_closure_distance`.
    TooFar,
    /// After optimising with the closure, an edge's error exceeded `optimize_max_error` σ.
    MaxError,
    /// The measurement's covariance was not a valid edge uncertainty.
    BadCovariance,
    /// The optimisation failed (singular system); the graph was left as it was.
    OptimizationFailed,
}

impl ClosureReason {
    pub fn as_str(self) -> &'static str {
        match self {
            ClosureReason::Accepted => "accepted",
            ClosureReason::TooFewFeatures => "too_few_features",
            ClosureReason::TooFewCorrespondences => "too_few_correspondences",
            ClosureReason::TooFewInliers => "too_few_inliers",
            ClosureReason::Degenerate => "degenerate",
            ClosureReason::IcpTooFewPoints => "icp_too_few_points",
            ClosureReason::IcpDegenerate => "icp_degenerate",
            ClosureReason::IcpCorrectionTooLarge => "icp_correction_too_large",
            ClosureReason::IcpNotConverged => "icp_not_converged",
            ClosureReason::IcpInvalidPrior => "icp_invalid_prior",
            ClosureReason::TooFar => "too_far",
            ClosureReason::MaxError => "max_error",
            ClosureReason::BadCovariance => "bad_covariance",
            ClosureReason::OptimizationFailed => "optimization_failed",
        }
    }
}

/// One closure attempt, a row of `loops.csv`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClosureRecord {
    /// Stamp of the keyframe that made the attempt, ns.
    pub stamp_ns: u64,
    pub kind: ClosureKind,
    /// The new keyframe (the query).
    pub from: u32,
    /// The older keyframe it was matched against.
    pub to: u32,
    pub accepted: bool,
    pub reason: ClosureReason,
    /// Visual: the tf-idf cosine of the place; proximity: the scan matcher's inlier ratio.
    pub score: f64,
    /// Visual: inlier features of the rigid fit; proximity: kept scan correspondences. 0 when
    /// the check failed before counting.
    pub inliers: u32,
    /// The worst edge error after optimising with the closure, σ (what the `optimize_max_error`
    /// rule tests); NaN when the attempt never reached the optimiser.
    pub error_sigma: f64,
}

impl ClosureRecord {
    /// The record of an attempt before its outcome is known: not accepted, nothing optimised yet
    /// (`reason` and `accepted` are set when it is decided).
    pub fn attempt(
        stamp_ns: u64,
        kind: ClosureKind,
        from: u32,
        to: u32,
        score: f64,
        inliers: usize,
    ) -> Self {
        Self {
            stamp_ns,
            kind,
            from,
            to,
            accepted: false,
            reason: ClosureReason::Accepted,
            score,
            inliers: u32::try_from(inliers).unwrap_or(u32::MAX),
            error_sigma: f64::NAN,
        }
    }
}

/// Header of `loops.csv`.
pub const LOOPS_CSV_HEADER: &str = "stamp_s,kind,from,to,accepted,reason,score,inliers,error_sigma";

/// Writes `loops.csv` through the `csv` crate: the header, then one row per record in order.
/// Stamps are seconds with nanosecond digits (exact, from the integer), score and σ with six
/// decimals (`NaN` when not applicable), `accepted` as `true`/`false`.
pub fn write_loops_csv(records: &[ClosureRecord], out: &mut impl Write) -> io::Result<()> {
    let mut w = csv::Writer::from_writer(out);
    w.write_record(LOOPS_CSV_HEADER.split(','))?;
    for r in records {
        w.write_record([
            format!(
                "{}.{:09}",
                r.stamp_ns / 1_000_000_000,
                r.stamp_ns % 1_000_000_000
            ),
            r.kind.as_str().to_owned(),
            r.from.to_string(),
            r.to.to_string(),
            r.accepted.to_string(),
            r.reason.as_str().to_owned(),
            format!("{:.6}", r.score),
            r.inliers.to_string(),
            format!("{:.6}", r.error_sigma),
        ])?;
    }
    w.flush()
}
