//! Scan-matching odometry for the robot EKF (`odom/icp`): each scan matched against the one
//! before it, published as the body twist over that interval with a covariance that may be fused.
//!
//! Frame to frame, not frame to keyscan: the EKF fuses a twist per interval, and a keyscan
//! reference would make consecutive twists share one reference's noise (correlated errors the
//! message cannot express) and need a differenced covariance. Every valid scan becomes the next
//! reference whether or not its own match was trusted, so one bad match never spoils the next
//! interval and the published interval is always the one between two consecutive scans.
//!
//! The matcher's covariance is multiplied by `planner.slam.icp_covariance_scale`: σ²(JᵀJ)⁻¹
//! ignores the noise of the reference scan's lines and the beam sampling, and was measured
//! 2.5–5.6σ too confident on analytic synthetic scans; on the simulator's own scans its variance
//! is 3.4× too small (the root crate's `tests/icp_covariance.rs`, which reproduces it).
//!
//! Pure and deterministic: no clock (intervals come from the scan stamps), no allocation per call.

use model::config::Config;
use publishers::Message;
use publishers::msg::localization::IcpOdometry;
use publishers::msg::scan::Scan;
use publishers::msg::state::State;
use thiserror::Error;

use crate::icp::{Icp, IcpSettings, IcpSettingsError, IcpStatus, ScanPoints, Se2, to_odometry};

/// Shortest accepted interval between two scans, s. Below a millisecond two stamps are the same
/// sweep (or jitter), and dividing the match covariance by Δt² would only produce noise.
const MIN_INTERVAL_S: f64 = 1e-3;

/// Longest accepted interval, in scan periods: up to two dropped scans. Beyond that the prior
/// (the current twist × interval) may be off by more than the matcher's correspondence distance,
/// and an average over a long interval says little about the twist now.
const MAX_INTERVAL_PERIODS: f64 = 3.5;

/// Convergence thresholds of the matcher's Gauss-Newton steps, m and rad. The matcher's defaults
/// (1e-5) suit exact geometry; on scans of walls rasterised into 5 cm cells (the simulator's) the
/// iteration can cycle between two sets of correspondences with steps of ~0.1 mm and never get
/// there (2 % of consecutive-scan matches on synthetic room scans). A step of 0.3 mm / 0.3 mrad
/// is an order of magnitude below the match's own error (1–5 mm), so stopping there costs nothing
/// and none of those matches is lost.
const CONVERGENCE_STEP: f64 = 3e-4;

/// Why a [`ScanOdometry`] could not be built.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ScanOdometryError {
    /// A configuration value it depends on is outside its range.
    #[error("`{field}` = {value} must be {expected}")]
    OutOfRange {
        field: &'static str,
        value: f64,
        expected: &'static str,
    },
    /// The matcher's settings are invalid.
    #[error(transparent)]
    Icp(#[from] IcpSettingsError),
}

/// What became of the scans offered so far, one counter per outcome. Every offered scan lands in
/// exactly one of the outcome counters; `scans` is their sum.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ScanOdometryCounters {
    /// Scans offered.
    pub scans: u64,
    /// Twists returned for publication.
    pub published: u64,
    /// Scans with nothing to match against (the first valid one).
    pub no_reference: u64,
    /// Scans failing `validate()`; they are dropped and the reference kept.
    pub invalid_scan: u64,
    /// Intervals shorter than 1 ms, longer than 3.5 scan periods, or with the stamp going back.
    pub interval_out_of_range: u64,
    /// Too few points, lines or correspondences (either scan).
    pub too_few_points: u64,
    /// An unobserved direction (a corridor along its axis).
    pub degenerate: u64,
    /// The iteration limit was reached first.
    pub not_converged: u64,
    /// The match moved farther from the prior than the caps allow.
    pub correction_too_large: u64,
    /// The prior was not finite.
    pub invalid_prior: u64,
    /// A converged match whose twist or covariance the message refuses (beyond its bounds).
    pub rejected_output: u64,
}

/// The scan-matching odometry: the previous scan and the matcher.
#[derive(Debug, Clone)]
pub struct ScanOdometry {
    icp: Icp,
    covariance_scale: f64,
    max_interval_s: f64,
    /// The previous valid scan's points and stamp.
    reference: Option<(ScanPoints, u64)>,
    counters: ScanOdometryCounters,
}

impl ScanOdometry {
    /// Odometry for the lidar of `config`: the default matcher settings but
    /// [`CONVERGENCE_STEP`], and the configured covariance scale.
    pub fn new(config: &Config) -> Result<Self, ScanOdometryError> {
        let scale = config.planner.slam.icp_covariance_scale;
        if !(scale.is_finite() && scale >= 1.0) {
            return Err(ScanOdometryError::OutOfRange {
                field: "planner.slam.icp_covariance_scale",
                value: scale,
                expected: "finite and >= 1",
            });
        }
        let rate = config.sensors.lidar.rate_hz;
        if !(rate.is_finite() && rate > 0.0 && MAX_INTERVAL_PERIODS / rate > MIN_INTERVAL_S) {
            return Err(ScanOdometryError::OutOfRange {
                field: "sensors.lidar.rate_hz",
                value: rate,
                expected: "finite, > 0 and below 3500",
            });
        }
        Ok(Self {
            icp: Icp::new(IcpSettings {
                convergence_translation: CONVERGENCE_STEP,
                convergence_rotation: CONVERGENCE_STEP,
                ..IcpSettings::default()
            })?,
            covariance_scale: scale,
            max_interval_s: MAX_INTERVAL_PERIODS / rate,
            reference: None,
            counters: ScanOdometryCounters::default(),
        })
    }

    /// Matches `scan` against the previous valid scan with a motion prior from the state's body
    /// twist × interval (no motion without a state); returns the twist to publish on `odom/icp`
    /// (stamped with this scan's stamp, `seq` 0 for the publisher to set), with the matcher's
    /// covariance converted to twist covariance over the interval and scaled by
    /// `icp_covariance_scale`, or `None` when the match is not trustworthy (degenerate, not
    /// converged, too few points, first scan, interval out of range). Counts each outcome.
    pub fn offer(&mut self, scan: &Scan, state: Option<&State>) -> Option<IcpOdometry> {
        self.counters.scans += 1;
        if scan.validate().is_err() {
            self.counters.invalid_scan += 1;
            return None;
        }
        let stamp = scan.header.stamp_ns;
        let current = ScanPoints::from_scan(scan);
        let Some((reference, ref_stamp)) = self.reference.replace((current, stamp)) else {
            self.counters.no_reference += 1;
            return None;
        };
        // A stamp going back also lands here (as a huge or negative interval): the new scan is
        // the reference from now on, so odometry resumes at the next interval.
        let interval = (stamp as i128 - ref_stamp as i128) as f64 * 1e-9;
        if !(MIN_INTERVAL_S..=self.max_interval_s).contains(&interval) {
            self.counters.interval_out_of_range += 1;
            return None;
        }
        let prior = state
            .map(|s| exp(s.robot_twist, interval))
            .unwrap_or(Se2::IDENTITY);
        let result = self.icp.align(&reference, &current, prior);
        let c = &mut self.counters;
        match result.status {
            IcpStatus::Converged => {}
            IcpStatus::Degenerate { .. } => c.degenerate += 1,
            IcpStatus::TooFewPoints { .. } => c.too_few_points += 1,
            IcpStatus::CorrectionTooLarge { .. } => c.correction_too_large += 1,
            IcpStatus::NotConverged => c.not_converged += 1,
            IcpStatus::InvalidPrior => c.invalid_prior += 1,
        }
        if !result.is_converged() {
            return None;
        }
        let scaled = to_odometry(&result, interval, stamp).and_then(|mut msg| {
            for v in &mut msg.twist_cov {
                *v *= self.covariance_scale;
            }
            msg.validate().ok().map(|()| msg)
        });
        match scaled {
            Some(msg) => {
                c.published += 1;
                Some(msg)
            }
            None => {
                c.rejected_output += 1;
                None
            }
        }
    }

    /// The outcome counters.
    pub fn counters(&self) -> ScanOdometryCounters {
        self.counters
    }
}

/// The motion of holding the body twist (vx, vy, ω) for `dt` (the SE(2) exponential), as the pose
/// of the new body frame in the old one; the identity if the twist is not finite, which leaves
/// the matcher to find the motion from nothing rather than from garbage.
fn exp(twist: [f64; 3], dt: f64) -> Se2 {
    let [vx, vy, w] = twist.map(|v| v * dt);
    if !(vx.is_finite() && vy.is_finite() && w.is_finite()) {
        return Se2::IDENTITY;
    }
    // t = V(θ)·v with V = [[a, −b], [b, a]], a = sin θ/θ, b = (1 − cos θ)/θ.
    let (a, b) = if w.abs() < 1e-6 {
        // Taylor series: the closed form loses all digits as θ → 0.
        (1.0 - w * w / 6.0, w / 2.0 - w * w * w / 24.0)
    } else {
        (w.sin() / w, (1.0 - w.cos()) / w)
    };
    Se2::new(a * vx - b * vy, b * vx + a * vy, w)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scan_odometry_exp_inverts_the_se2_log() {
        for twist in [[0.4, -0.1, 0.8], [0.3, 0.2, 1e-9], [0.0, 0.0, -0.5]] {
            let t = exp(twist, 0.1);
            let log = t.log();
            for k in 0..3 {
                assert!(
                    (log[k] - twist[k] * 0.1).abs() < 1e-12,
                    "{twist:?}: {log:?}"
                );
            }
        }
        assert_eq!(exp([f64::NAN, 0.0, 0.0], 0.1), Se2::IDENTITY);
    }
}
