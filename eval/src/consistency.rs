//! The state estimators measured against the truth over a run (issue 17): the robot EKF's and
//! the camera EKF's errors and their NEES, as `estimator_consistency.json` holds them.
//!
//! The simulator knows the truth, so an estimator can be checked for more than plausibility: its
//! errors normalised by its own covariance, the normalised estimation error squared
//! NEES = eᵀP⁻¹e, are χ²-distributed with as many degrees of freedom as e has components when
//! the filter is consistent (Bar-Shalom, Li & Kirubarajan, *Estimation with Applications to
//! Tracking and Navigation*, §5.4). One run gives one NEES per sample; a consistent filter keeps
//! 95 % of them inside the two-sided 95 % χ² band, an overconfident one lies above it, an
//! over-cautious one below. The reference measured nothing of the kind; this is ours.
//!
//! Four quantities, each at every control tick's published `state` against the ground truth at
//! its stamp:
//! - `robot_pose`: (x, y, θ) of the robot EKF, 3 degrees of freedom;
//! - `robot_yaw`: θ alone (the gyro bias shows here first);
//! - `camera_angle`: the camera EKF's joint angle γ relative to the base;
//! - `camera_heading`: θ + γ with the variance the state hands SLAM (the merged estimate's sum of
//!   the two yaw variances), the heading every keyframe is posed with;
//! - `robot_twist`: the robot EKF's body twist (vx, vy, ω), 3 degrees of freedom;
//! - `camera_rate`: the camera EKF's joint rate γ̇.
//!
//! An odometry edge integrates the twist between two keyframes, so how long the twist's errors
//! stay correlated decides how its variance grows (issue 17, item 3): `twist_correlation_s` is
//! each twist component's integrated autocorrelation time, Σ_{k≥1} ρ(k)·Δt with
//! ρ(k) = Σ eᵢeᵢ₊ₖ / Σ eᵢ², summed up to the first lag where ρ is no longer positive (at most
//! [`MAX_CORRELATION_S`]). The errors are not centred: a bias is an error that never decorrelates.
//! A white error gives 0; an exponentially correlated one with time constant τ gives about τ − Δt/2.

use std::path::Path;

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// Longest lag the correlation sum reaches, s.
pub const MAX_CORRELATION_S: f64 = 10.0;

/// The file the in-process executive writes.
pub const ESTIMATOR_CONSISTENCY_JSON: &str = "estimator_consistency.json";

/// The two-sided 95 % band of χ² with `dof` degrees of freedom (2.5 % and 97.5 % quantiles).
pub fn chi2_band_95(dof: usize) -> Option<[f64; 2]> {
    match dof {
        1 => Some([0.000_982_069, 5.023_886]),
        2 => Some([0.050_635_6, 7.377_759]),
        3 => Some([0.215_795_3, 9.348_404]),
        _ => None,
    }
}

/// One quantity's errors and NEES over a run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NeesStats {
    pub dof: usize,
    pub samples: u64,
    /// Mean NEES: `dof` for a consistent filter.
    pub mean_nees: f64,
    /// Shares of the samples inside, below and above the 95 % χ² band.
    pub in_band: f64,
    pub below_band: f64,
    pub above_band: f64,
    /// RMSE of the error, in the quantity's unit (degrees for angles, metres for positions; for
    /// `robot_pose`, of the position part).
    pub rmse: f64,
    /// Largest |error| (of the position part for `robot_pose`).
    pub max: f64,
    /// Error of the last sample (signed; its position norm for `robot_pose`).
    pub last: f64,
}

/// Accumulates one quantity's errors and NEES.
#[derive(Debug, Clone)]
pub struct NeesTrack {
    dof: usize,
    band: [f64; 2],
    /// Indices of the components whose error is reported as `rmse`/`max`/`last`, and the unit
    /// factor applied to them.
    report: (usize, usize, f64),
    samples: u64,
    nees_sum: f64,
    below: u64,
    above: u64,
    sq_sum: f64,
    max: f64,
    last: f64,
}

impl NeesTrack {
    /// A track of `dof` components (1 to 3) whose components `report.0..report.1` are
    /// summarised, scaled by `report.2` (`None` for another `dof`).
    pub fn new(dof: usize, report: (usize, usize, f64)) -> Option<Self> {
        let band = chi2_band_95(dof)?;
        Some(Self {
            dof,
            band,
            report,
            samples: 0,
            nees_sum: 0.0,
            below: 0,
            above: 0,
            sq_sum: 0.0,
            max: 0.0,
            last: 0.0,
        })
    }

    /// Takes one error `e` (estimate − truth, angles wrapped) with covariance `cov` (row-major,
    /// `dof`²). A sample whose covariance is not positive-definite counts as above the band.
    pub fn push(&mut self, e: &[f64], cov: &[f64]) {
        debug_assert_eq!((e.len(), cov.len()), (self.dof, self.dof * self.dof));
        let p = DMatrix::from_row_slice(self.dof, self.dof, cov);
        let v = DVector::from_column_slice(e);
        let nees = p
            .cholesky()
            .map(|c| v.dot(&c.solve(&v)))
            .unwrap_or(f64::INFINITY);
        self.samples += 1;
        if nees.is_finite() {
            self.nees_sum += nees;
        }
        if nees < self.band[0] {
            self.below += 1;
        } else if nees > self.band[1] {
            self.above += 1;
        }
        let (a, b, scale) = self.report;
        let part = &e[a..b];
        let norm = part.iter().map(|x| x * x).sum::<f64>().sqrt() * scale;
        self.sq_sum += norm * norm;
        self.max = self.max.max(norm);
        self.last = if part.len() == 1 {
            part[0] * scale
        } else {
            norm
        };
    }

    pub fn stats(&self) -> NeesStats {
        let n = self.samples.max(1) as f64;
        NeesStats {
            dof: self.dof,
            samples: self.samples,
            mean_nees: self.nees_sum / n,
            in_band: (self.samples - self.below - self.above) as f64 / n,
            below_band: self.below as f64 / n,
            above_band: self.above as f64 / n,
            rmse: (self.sq_sum / n).sqrt(),
            max: self.max,
            last: self.last,
        }
    }
}

/// The four quantities of a run, as `estimator_consistency.json` holds them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EstimatorConsistency {
    pub robot_pose: NeesStats,
    pub robot_yaw: NeesStats,
    pub camera_angle: NeesStats,
    pub camera_heading: NeesStats,
    /// The body twist (vx, vy, ω); `None` in files written before it was measured.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robot_twist: Option<NeesStats>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub camera_rate: Option<NeesStats>,
    /// Integrated autocorrelation time of the errors of vx, vy, ω and γ̇, s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub twist_correlation_s: Option<[f64; 4]>,
    /// Published states with no truth sample within 5 ms, left out (0 in lockstep).
    #[serde(default)]
    pub unpaired: u64,
}

/// The executive's side: feeds each state/truth pair into the four tracks.
#[derive(Debug, Clone)]
pub struct ConsistencyTrack {
    robot_pose: NeesTrack,
    robot_yaw: NeesTrack,
    camera_angle: NeesTrack,
    camera_heading: NeesTrack,
    robot_twist: NeesTrack,
    camera_rate: NeesTrack,
    /// Twist errors (vx, vy, ω, γ̇) in sample order, for their correlation times.
    twist_errors: Vec<[f64; 4]>,
    /// First and last stamp, ns, for the mean sample spacing.
    span_ns: Option<(u64, u64)>,
}

impl Default for ConsistencyTrack {
    fn default() -> Self {
        let deg = 1f64.to_degrees();
        let track = |dof, report| NeesTrack::new(dof, report).expect("dof 1 or 3");
        Self {
            robot_pose: track(3, (0, 2, 1.0)),
            robot_yaw: track(1, (0, 1, deg)),
            camera_angle: track(1, (0, 1, deg)),
            camera_heading: track(1, (0, 1, deg)),
            robot_twist: track(3, (0, 2, 1.0)),
            camera_rate: track(1, (0, 1, deg)),
            twist_errors: Vec::new(),
            span_ns: None,
        }
    }
}

fn wrap(a: f64) -> f64 {
    model::angle::wrap(a)
}

/// One estimate of the state, as the control node publishes it.
#[derive(Debug, Clone, Copy)]
pub struct EstimateSample {
    /// Robot x, y, θ and their row-major covariance.
    pub robot_pose: [f64; 3],
    pub robot_pose_cov: [f64; 9],
    /// Joint angle γ and its variance.
    pub camera_angle: f64,
    pub camera_angle_var: f64,
    /// Variance of the heading handed to SLAM (θ + γ).
    pub camera_heading_var: f64,
    /// Body twist vx, vy, ω and its row-major covariance.
    pub robot_twist: [f64; 3],
    pub robot_twist_cov: [f64; 9],
    /// Joint rate γ̇ and its variance.
    pub camera_rate: f64,
    pub camera_rate_var: f64,
}

/// The truth at an estimate's stamp.
#[derive(Debug, Clone, Copy)]
pub struct TrueSample {
    pub stamp_ns: u64,
    /// Base pose x, y, θ.
    pub pose: [f64; 3],
    /// Body twist vx, vy, ω.
    pub twist: [f64; 3],
    /// Joint angle γ and rate γ̇.
    pub camera_angle: f64,
    pub camera_rate: f64,
}

/// Σ_{k≥1} ρ(k)·`dt` of `e`, up to the first lag with ρ ≤ 0 and at most `max_lag` lags.
pub fn integrated_correlation_time(e: &[f64], dt: f64, max_lag: usize) -> f64 {
    let energy: f64 = e.iter().map(|x| x * x).sum();
    if energy <= 0.0 || !energy.is_finite() {
        return 0.0;
    }
    let mut sum = 0.0;
    for k in 1..=max_lag.min(e.len().saturating_sub(1)) {
        let rho = e.iter().zip(&e[k..]).map(|(a, b)| a * b).sum::<f64>() / energy;
        if rho <= 0.0 {
            break;
        }
        sum += rho;
    }
    sum * dt
}

impl ConsistencyTrack {
    /// Takes an estimate and the truth at its stamp (stamps increasing).
    pub fn push(&mut self, est: &EstimateSample, truth: &TrueSample) {
        let (true_pose, true_angle) = (truth.pose, truth.camera_angle);
        let e = [
            est.robot_pose[0] - true_pose[0],
            est.robot_pose[1] - true_pose[1],
            wrap(est.robot_pose[2] - true_pose[2]),
        ];
        self.robot_pose.push(&e, &est.robot_pose_cov);
        self.robot_yaw.push(&e[2..], &[est.robot_pose_cov[8]]);
        let eg = wrap(est.camera_angle - true_angle);
        self.camera_angle.push(&[eg], &[est.camera_angle_var]);
        self.camera_heading
            .push(&[wrap(e[2] + eg)], &[est.camera_heading_var]);
        let et = [
            est.robot_twist[0] - truth.twist[0],
            est.robot_twist[1] - truth.twist[1],
            est.robot_twist[2] - truth.twist[2],
        ];
        self.robot_twist.push(&et, &est.robot_twist_cov);
        let er = est.camera_rate - truth.camera_rate;
        self.camera_rate.push(&[er], &[est.camera_rate_var]);
        self.twist_errors.push([et[0], et[1], et[2], er]);
        self.span_ns = Some(match self.span_ns {
            None => (truth.stamp_ns, truth.stamp_ns),
            Some((first, _)) => (first, truth.stamp_ns),
        });
    }

    /// Mean spacing of the samples, s (0 with fewer than two).
    fn sample_period_s(&self) -> f64 {
        match self.span_ns {
            Some((first, last)) if self.twist_errors.len() > 1 => {
                (last - first) as f64 * 1e-9 / (self.twist_errors.len() - 1) as f64
            }
            _ => 0.0,
        }
    }

    fn correlation_times(&self) -> [f64; 4] {
        let dt = self.sample_period_s();
        if dt <= 0.0 {
            return [0.0; 4];
        }
        let max_lag = (MAX_CORRELATION_S / dt).round() as usize;
        std::array::from_fn(|i| {
            let e: Vec<f64> = self.twist_errors.iter().map(|v| v[i]).collect();
            integrated_correlation_time(&e, dt, max_lag)
        })
    }

    pub fn stats(&self) -> EstimatorConsistency {
        EstimatorConsistency {
            robot_pose: self.robot_pose.stats(),
            robot_yaw: self.robot_yaw.stats(),
            camera_angle: self.camera_angle.stats(),
            camera_heading: self.camera_heading.stats(),
            robot_twist: Some(self.robot_twist.stats()),
            camera_rate: Some(self.camera_rate.stats()),
            twist_correlation_s: Some(self.correlation_times()),
            unpaired: 0,
        }
    }
}

/// Reads `estimator_consistency.json` from `dir`: `Ok(None)` when there is none (a run whose
/// executive did not measure it, such as the multi-process `swivel run`).
pub fn read_estimator_consistency(dir: &Path) -> Result<Option<EstimatorConsistency>, String> {
    crate::optional_json::read_optional_json(&dir.join(ESTIMATOR_CONSISTENCY_JSON))
}
