//! The filter both EKFs are built on: an estimate, the filter's time and the policy for
//! measurements that arrive in any order across streams.
//!
//! The filter's time is the newest stamp fused in order. A measurement at or after it predicts
//! the estimate to its stamp and corrects ([`FuseOutcome::Fused`]). One older than the filter's
//! time by at most the lag window is corrected at the filter's time without prediction
//! (robot_localization without `smooth_lagged_data`; [`FuseOutcome::Late`]). One older than
//! that is dropped ([`FuseOutcome::TooOld`]). The very first measurement has nothing to predict
//! from: it corrects the initial estimate and starts the filter's time. A rejected measurement
//! (gated or invalid) changes nothing, not even the filter's time: prediction and correction run
//! on a copy that is kept only on success.

use nalgebra::SMatrix;

use super::fusion::{
    EkfCounters, FuseOutcome, Gaussian, Measurement, Rejection, Selection, correct,
};

/// How an estimate moves forward in time.
pub trait ProcessModel<const N: usize> {
    /// The estimate `dt` ≥ 0 seconds later (angles wrapped, covariance symmetric).
    fn predict(&self, estimate: &Gaussian<N>, dt: f64) -> Gaussian<N>;
}

/// One input stream of a filter: its fusion mask, its gate and its tallies.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Input<const M: usize> {
    pub selection: Selection<M>,
    /// Mahalanobis threshold squared; d² ≥ this is rejected.
    pub threshold_sq: f64,
    pub counters: EkfCounters,
}

impl<const M: usize> Input<M> {
    /// `threshold` in σ, as configured; NaN means no gate (robot_localization's default), and
    /// a negative one rejects everything, as zero does.
    pub fn new(selection: Selection<M>, threshold: f64) -> Self {
        let threshold_sq = if threshold.is_nan() {
            f64::INFINITY
        } else {
            threshold.max(0.0).powi(2)
        };
        Self {
            selection,
            threshold_sq,
            counters: EkfCounters::default(),
        }
    }
}

/// An estimate with its time base and lag policy.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Filter<const N: usize, P> {
    estimate: Gaussian<N>,
    /// Newest stamp fused in order; `None` before the first measurement.
    time_ns: Option<u64>,
    max_lag_ns: u64,
    #[serde(with = "serde_big_array::BigArray")]
    angles: [bool; N],
    model: P,
}

impl<const N: usize, P: ProcessModel<N>> Filter<N, P> {
    /// `initial` must be valid (finite, non-negative variances). `angles` marks wrapped entries.
    pub fn new(initial: Gaussian<N>, model: P, angles: [bool; N], max_lag_s: f64) -> Self {
        Self {
            estimate: initial,
            time_ns: None,
            max_lag_ns: seconds_to_ns(max_lag_s),
            angles,
            model,
        }
    }

    /// The estimate at the filter's time.
    pub fn estimate(&self) -> &Gaussian<N> {
        &self.estimate
    }

    /// The newest stamp fused in order, if any.
    pub fn time_ns(&self) -> Option<u64> {
        self.time_ns
    }

    /// Fuses measurement `z` (covariance `r`) stamped `stamp_ns` from `input` and counts the
    /// outcome there.
    pub fn fuse<const M: usize>(
        &mut self,
        input: &mut Input<M>,
        stamp_ns: u64,
        z: &[f64; M],
        r: &SMatrix<f64, M, M>,
    ) -> FuseOutcome {
        let outcome = self.try_fuse(input, stamp_ns, z, r);
        input.counters.record(outcome);
        outcome
    }

    fn try_fuse<const M: usize>(
        &mut self,
        input: &Input<M>,
        stamp_ns: u64,
        z: &[f64; M],
        r: &SMatrix<f64, M, M>,
    ) -> FuseOutcome {
        if input.selection.is_empty() {
            return FuseOutcome::NothingToFuse;
        }
        // Bad data is reported as such before its age is looked at.
        let Ok(measurement) = Measurement::new(&input.selection, z, r) else {
            return FuseOutcome::Invalid;
        };
        let (prior, in_order) = match self.time_ns {
            None => (self.estimate, true),
            Some(t) if stamp_ns >= t => {
                let dt = (stamp_ns - t) as f64 * 1e-9;
                (self.model.predict(&self.estimate, dt), true)
            }
            Some(t) if t - stamp_ns <= self.max_lag_ns => (self.estimate, false),
            Some(_) => return FuseOutcome::TooOld,
        };
        if !prior.is_valid() {
            return FuseOutcome::Invalid;
        }
        match correct(&prior, &measurement, &self.angles, input.threshold_sq) {
            Ok(posterior) => {
                self.estimate = posterior;
                if in_order {
                    self.time_ns = Some(stamp_ns);
                    FuseOutcome::Fused
                } else {
                    FuseOutcome::Late
                }
            }
            Err(Rejection::Gated) => FuseOutcome::Gated,
            Err(Rejection::Invalid) => FuseOutcome::Invalid,
        }
    }

    /// The estimate predicted to `now_ns`, and the stamp it holds for. Before the first
    /// measurement there is no time base: the initial estimate, stamped `now_ns`. At or before
    /// the filter's time, or if the prediction would not be finite (an absurd gap): the current
    /// estimate at the filter's time.
    pub fn predicted(&self, now_ns: u64) -> (u64, Gaussian<N>) {
        match self.time_ns {
            None => (now_ns, self.estimate),
            Some(t) if now_ns > t => {
                let predicted = self
                    .model
                    .predict(&self.estimate, (now_ns - t) as f64 * 1e-9);
                if predicted.is_valid() {
                    (now_ns, predicted)
                } else {
                    (t, self.estimate)
                }
            }
            Some(t) => (t, self.estimate),
        }
    }
}

/// Seconds (finite, ≥ 0) to nanoseconds, rounded; negative or NaN gives 0, too large saturates.
pub fn seconds_to_ns(seconds: f64) -> u64 {
    // `as` saturates and maps NaN to 0.
    (seconds * 1e9).round() as u64
}
