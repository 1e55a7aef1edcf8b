//! The EKF correction both filters share: a masked selection-matrix measurement, Mahalanobis
//! gating and the Joseph-form covariance update on fixed-size matrices (robot_localization's
//! `Ekf::correct`), plus the outcome every fusion reports and the counters that tally it.
//!
//! An input measures `M` state entries (its *slots*, in the order its message carries them); its
//! fusion mask turns slots off. Instead of shrinking the matrices to the fused slots (which would
//! need dynamic sizes), a slot that is off gets a zero row of H, a zero innovation and a unit,
//! uncorrelated variance: its gain column is then exactly zero and it changes nothing.

use model::config::estimation::StateField;
use nalgebra::{SMatrix, SVector};

use model::angle::wrap;

/// What happened to one measurement.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FuseOutcome {
    /// Predicted to the measurement's stamp and corrected; the filter's time moved to the stamp.
    Fused,
    /// Older than the filter's time but inside the lag window: corrected at the filter's time
    /// without prediction.
    Late,
    /// Rejected by the Mahalanobis gate; the filter is unchanged.
    Gated,
    /// Older than the lag window; dropped.
    TooOld,
    /// Non-finite values, an invalid covariance, or a correction that would have left the filter
    /// non-finite; dropped.
    Invalid,
    /// The input's fusion mask is empty; nothing was looked at.
    NothingToFuse,
}

/// Tallies of [`FuseOutcome`]s. `fused` and `late` are disjoint: the measurements that changed
/// the filter are `fused + late`. `NothingToFuse` is not counted.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct EkfCounters {
    pub fused: u64,
    pub late: u64,
    pub gated: u64,
    pub too_old: u64,
    pub invalid: u64,
}

impl EkfCounters {
    /// Counts one outcome.
    pub fn record(&mut self, outcome: FuseOutcome) {
        let counter = match outcome {
            FuseOutcome::Fused => &mut self.fused,
            FuseOutcome::Late => &mut self.late,
            FuseOutcome::Gated => &mut self.gated,
            FuseOutcome::TooOld => &mut self.too_old,
            FuseOutcome::Invalid => &mut self.invalid,
            FuseOutcome::NothingToFuse => return,
        };
        *counter = counter.saturating_add(1);
    }

    /// Field-wise sum.
    pub fn plus(self, other: Self) -> Self {
        Self {
            fused: self.fused.saturating_add(other.fused),
            late: self.late.saturating_add(other.late),
            gated: self.gated.saturating_add(other.gated),
            too_old: self.too_old.saturating_add(other.too_old),
            invalid: self.invalid.saturating_add(other.invalid),
        }
    }
}

/// Smallest variance a measurement may claim, robot_localization's floor: a smaller one would
/// make the filter trust it absolutely and the innovation covariance nearly singular.
pub const MIN_VARIANCE: f64 = 1e-9;

/// A configured variance floored at [`MIN_VARIANCE`]; a non-finite one becomes the floor too
/// (configurations are validated before they get here; this only keeps the filter finite).
pub fn floored_variance(v: f64) -> f64 {
    if v.is_finite() {
        v.max(MIN_VARIANCE)
    } else {
        MIN_VARIANCE
    }
}

/// Relative tolerance of a measurement covariance's symmetry (as `publishers::validate`).
const SYMMETRY_TOLERANCE: f64 = 1e-9;

/// A state estimate: mean and covariance.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Gaussian<const N: usize> {
    pub mean: SVector<f64, N>,
    pub cov: SMatrix<f64, N, N>,
}

impl<const N: usize> Gaussian<N> {
    /// Every entry finite and every variance non-negative: the invariant a filter keeps.
    pub fn is_valid(&self) -> bool {
        self.mean.iter().all(|v| v.is_finite())
            && self.cov.iter().all(|v| v.is_finite())
            && (0..N).all(|i| self.cov[(i, i)] >= 0.0)
    }
}

/// Which state entries an input's `M` slots measure and which of them it fuses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Selection<const M: usize> {
    #[serde(with = "serde_big_array::BigArray")]
    state_index: [usize; M],
    #[serde(with = "serde_big_array::BigArray")]
    fused: [bool; M],
}

impl<const M: usize> Selection<M> {
    /// Slot `j` measures state entry `state_index[j]` and is fused if `fused[j]`.
    pub const fn new(state_index: [usize; M], fused: [bool; M]) -> Self {
        Self { state_index, fused }
    }

    /// Slot `j`, the state field `slots[j]` at state entry `state_index[j]`, is fused if the
    /// configuration's mask `fuse` holds that field. Fields the input does not carry are ignored
    /// (the configuration's validation rejects them).
    pub fn from_mask(slots: [StateField; M], state_index: [usize; M], fuse: &[StateField]) -> Self {
        Self {
            state_index,
            fused: slots.map(|field| fuse.contains(&field)),
        }
    }

    /// No slot is fused.
    pub fn is_empty(&self) -> bool {
        !self.fused.iter().any(|&f| f)
    }
}

/// Why [`correct`] refused a measurement; the prior is then to be kept unchanged.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rejection {
    /// d² ≥ threshold².
    Gated,
    /// Non-finite values, a negative or asymmetric or indefinite covariance, a singular
    /// innovation covariance, or a non-finite result.
    Invalid,
}

/// A measurement checked and ready to fuse: the values of the fused slots and their covariance,
/// restricted to those slots (unit variance, no correlation for the others), variances floored at
/// [`MIN_VARIANCE`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurement<const M: usize> {
    selection: Selection<M>,
    z: SVector<f64, M>,
    r: SMatrix<f64, M, M>,
}

impl<const M: usize> Measurement<M> {
    /// Checks `z` and `r` on the fused slots (entries of slots that are off are ignored, whatever
    /// they hold): finite values, a symmetric covariance with non-negative variances that is
    /// positive semi-definite. Negative variances are invalid (robot_localization takes their
    /// absolute value, but a negative variance is a broken sender, not a sign slip).
    pub fn new(
        selection: &Selection<M>,
        z: &[f64; M],
        r: &SMatrix<f64, M, M>,
    ) -> Result<Self, Rejection> {
        let mut values = SVector::<f64, M>::zeros();
        let mut cov = SMatrix::<f64, M, M>::identity();
        let mut max_variance = MIN_VARIANCE;
        for j in 0..M {
            if !selection.fused[j] {
                continue;
            }
            if !z[j].is_finite() {
                return Err(Rejection::Invalid);
            }
            values[j] = z[j];
            for k in 0..M {
                if !selection.fused[k] {
                    continue;
                }
                let (a, b) = (r[(j, k)], r[(k, j)]);
                if !a.is_finite() || !b.is_finite() {
                    return Err(Rejection::Invalid);
                }
                if (a - b).abs() > SYMMETRY_TOLERANCE * (1.0 + a.abs().max(b.abs())) {
                    return Err(Rejection::Invalid);
                }
                cov[(j, k)] = 0.5 * (a + b);
            }
            if cov[(j, j)] < 0.0 {
                return Err(Rejection::Invalid);
            }
            cov[(j, j)] = cov[(j, j)].max(MIN_VARIANCE);
            max_variance = max_variance.max(cov[(j, j)]);
        }
        // Semi-definite up to rounding: a perfectly correlated pair is a legal (singular)
        // covariance, so R + δI is tested, δ far below any variance that matters.
        let jitter = SMatrix::<f64, M, M>::identity() * (MIN_VARIANCE * max_variance);
        if (cov + jitter).cholesky().is_none() {
            return Err(Rejection::Invalid);
        }
        Ok(Self {
            selection: *selection,
            z: values,
            r: cov,
        })
    }
}

/// One EKF correction of `prior` by `measurement`.
///
/// `angles[i]` marks state entries that are angles in (−π, π]: their innovations and corrected
/// values are wrapped. The measurement is [`Rejection::Gated`] if its squared Mahalanobis
/// distance d² = νᵀS⁻¹ν is ≥ `threshold_sq`, and [`Rejection::Invalid`] if S is not positive
/// definite or the result is not finite.
pub fn correct<const N: usize, const M: usize>(
    prior: &Gaussian<N>,
    measurement: &Measurement<M>,
    angles: &[bool; N],
    threshold_sq: f64,
) -> Result<Gaussian<N>, Rejection> {
    let Measurement { selection, z, r } = measurement;
    let mut h = SMatrix::<f64, M, N>::zeros();
    let mut innovation = SVector::<f64, M>::zeros();
    for j in 0..M {
        if !selection.fused[j] {
            continue;
        }
        let i = selection.state_index[j];
        if i >= N {
            return Err(Rejection::Invalid);
        }
        h[(j, i)] = 1.0;
        let nu = z[j] - prior.mean[i];
        innovation[j] = if angles[i] { wrap(nu) } else { nu };
    }

    let hp = h * prior.cov;
    let s = symmetric(&(hp * h.transpose() + r));
    let chol = s.cholesky().ok_or(Rejection::Invalid)?;
    let d_sq = innovation.dot(&chol.solve(&innovation));
    if !d_sq.is_finite() {
        return Err(Rejection::Invalid);
    }
    if d_sq >= threshold_sq {
        return Err(Rejection::Gated);
    }

    // K = P Hᵀ S⁻¹ = (S⁻¹ H P)ᵀ, P and S being symmetric.
    let gain: SMatrix<f64, N, M> = chol.solve(&hp).transpose();
    let mut mean = prior.mean + gain * innovation;
    for i in 0..N {
        if angles[i] {
            mean[i] = wrap(mean[i]);
        }
    }
    // Joseph form: stays symmetric PSD in floating point, unlike (I − KH)P.
    let a = SMatrix::<f64, N, N>::identity() - gain * h;
    let cov = symmetric(&(a * prior.cov * a.transpose() + gain * r * gain.transpose()));
    let posterior = Gaussian { mean, cov };
    if posterior.is_valid() {
        Ok(posterior)
    } else {
        Err(Rejection::Invalid)
    }
}

/// (A + Aᵀ)/2: removes the asymmetry rounding leaves in a product that should be symmetric.
pub fn symmetric<const N: usize>(a: &SMatrix<f64, N, N>) -> SMatrix<f64, N, N> {
    (a + a.transpose()) * 0.5
}

#[cfg(test)]
mod tests {
    use nalgebra::{Matrix2, Matrix3, SMatrix, Vector3};

    use super::*;

    fn prior() -> Gaussian<3> {
        Gaussian {
            mean: Vector3::new(1.0, -2.0, 0.5),
            cov: Matrix3::new(2.0, 0.3, 0.1, 0.3, 1.5, -0.2, 0.1, -0.2, 0.8),
        }
    }

    const ALL: Selection<2> = Selection::new([0, 2], [true, true]);

    fn correct<const M: usize>(
        prior: &Gaussian<3>,
        selection: &Selection<M>,
        angles: &[bool; 3],
        z: &[f64; M],
        r: &SMatrix<f64, M, M>,
        threshold_sq: f64,
    ) -> Result<Gaussian<3>, Rejection> {
        let m = Measurement::new(selection, z, r)?;
        super::correct(prior, &m, angles, threshold_sq)
    }
    const NO_ANGLES: [bool; 3] = [false; 3];

    fn close(a: &[f64], b: &[f64], tol: f64) {
        for (x, y) in a.iter().zip(b) {
            assert!((x - y).abs() <= tol, "{a:?} vs {b:?}");
        }
    }

    #[test]
    fn joseph_update_equals_the_textbook_update_on_a_well_conditioned_case() {
        let p = prior();
        let z = [1.4, 0.1];
        let r = Matrix2::new(0.5, 0.1, 0.1, 0.7);
        let post = correct(&p, &ALL, &NO_ANGLES, &z, &r, f64::INFINITY).unwrap();

        // Textbook: K = P Hᵀ (H P Hᵀ + R)⁻¹, x += K (z − Hx), P = (I − K H) P.
        let h = SMatrix::<f64, 2, 3>::new(1.0, 0.0, 0.0, 0.0, 0.0, 1.0);
        let s = h * p.cov * h.transpose() + r;
        let k = p.cov * h.transpose() * s.try_inverse().unwrap();
        let nu = nalgebra::Vector2::new(z[0], z[1]) - h * p.mean;
        let mean = p.mean + k * nu;
        let cov = (Matrix3::identity() - k * h) * p.cov;
        close(post.mean.as_slice(), mean.as_slice(), 1e-12);
        close(post.cov.as_slice(), cov.as_slice(), 1e-12);
        // And it moved: the update is not a no-op.
        assert!((post.mean[0] - p.mean[0]).abs() > 0.05);
    }

    #[test]
    fn a_slot_that_is_off_changes_nothing_whatever_it_holds() {
        let p = prior();
        let only_first = Selection::new([0, 2], [true, false]);
        let r = Matrix2::new(0.5, 0.0, 0.0, 0.7);
        let a = correct(&p, &only_first, &NO_ANGLES, &[1.4, 0.1], &r, f64::INFINITY).unwrap();
        let junk = Matrix2::new(0.5, f64::NAN, -3.0, f64::INFINITY);
        let b = correct(
            &p,
            &only_first,
            &NO_ANGLES,
            &[1.4, f64::NAN],
            &junk,
            f64::INFINITY,
        )
        .unwrap();
        assert_eq!(a, b);
        // A scalar update by hand.
        let k = p.cov.column(0) / (p.cov[(0, 0)] + 0.5);
        let expected = p.mean + k * (1.4 - p.mean[0]);
        close(a.mean.as_slice(), expected.as_slice(), 1e-12);
    }

    #[test]
    fn gate_rejects_at_the_threshold_and_accepts_below() {
        let p = prior();
        let one = Selection::new([0, 2], [true, false]);
        let r = Matrix2::new(0.5, 0.0, 0.0, 1.0);
        let sigma = (p.cov[(0, 0)] + 0.5_f64).sqrt();
        let at = |d: f64| [p.mean[0] + d * sigma, 0.0];
        assert!(correct(&p, &one, &NO_ANGLES, &at(2.999), &r, 9.0).is_ok());
        assert_eq!(
            correct(&p, &one, &NO_ANGLES, &at(3.001), &r, 9.0),
            Err(Rejection::Gated)
        );
        assert_eq!(
            correct(&p, &one, &NO_ANGLES, &at(-3.001), &r, 9.0),
            Err(Rejection::Gated)
        );
    }

    #[test]
    fn invalid_covariances_are_rejected() {
        let p = prior();
        let z = [1.0, 0.5];
        for bad in [
            Matrix2::new(-0.1, 0.0, 0.0, 1.0),
            Matrix2::new(f64::NAN, 0.0, 0.0, 1.0),
            Matrix2::new(1.0, 0.2, 0.3, 1.0),
            // Symmetric with positive variances, but indefinite.
            Matrix2::new(1.0, 2.0, 2.0, 1.0),
        ] {
            assert_eq!(
                correct(&p, &ALL, &NO_ANGLES, &z, &bad, f64::INFINITY),
                Err(Rejection::Invalid),
                "{bad}"
            );
        }
        assert_eq!(
            correct(
                &p,
                &ALL,
                &NO_ANGLES,
                &[f64::INFINITY, 0.0],
                &Matrix2::identity(),
                1e9
            ),
            Err(Rejection::Invalid)
        );
        // Singular but semi-definite is a covariance.
        assert!(
            correct(
                &p,
                &ALL,
                &NO_ANGLES,
                &z,
                &Matrix2::new(1.0, 1.0, 1.0, 1.0),
                1e9
            )
            .is_ok()
        );
    }

    #[test]
    fn tiny_variances_are_floored() {
        let p = prior();
        let one = Selection::new([0, 2], [true, false]);
        let zero = correct(&p, &one, &NO_ANGLES, &[1.5, 0.0], &Matrix2::zeros(), 1e9).unwrap();
        let floor = Matrix2::new(MIN_VARIANCE, 0.0, 0.0, 0.0);
        let floored = correct(&p, &one, &NO_ANGLES, &[1.5, 0.0], &floor, 1e9).unwrap();
        assert_eq!(zero, floored);
        assert!(zero.cov[(0, 0)] >= MIN_VARIANCE * 0.5 && zero.cov[(0, 0)] < 2e-9);
    }

    #[test]
    fn angle_innovations_are_wrapped() {
        let mut p = prior();
        p.mean[2] = 3.1;
        let yaw = Selection::new([2], [true]);
        let angles = [false, false, true];
        let r = SMatrix::<f64, 1, 1>::new(0.8);
        // −3.1 is 0.083 rad from 3.1 across ±π, not 6.2 rad.
        let post = correct(&p, &yaw, &angles, &[-3.1], &r, 1.0).unwrap();
        let moved = wrap(post.mean[2] - 3.1);
        assert!(moved > 0.0 && moved < 0.083, "{}", post.mean[2]);
        assert!(post.mean[2] > -std::f64::consts::PI && post.mean[2] <= std::f64::consts::PI);
    }

    #[test]
    fn counters_tally_outcomes() {
        let mut c = EkfCounters::default();
        for o in [
            FuseOutcome::Fused,
            FuseOutcome::Fused,
            FuseOutcome::Late,
            FuseOutcome::Gated,
            FuseOutcome::TooOld,
            FuseOutcome::Invalid,
            FuseOutcome::NothingToFuse,
        ] {
            c.record(o);
        }
        let expected = EkfCounters {
            fused: 2,
            late: 1,
            gated: 1,
            too_old: 1,
            invalid: 1,
        };
        assert_eq!(c, expected);
        assert_eq!(c.plus(c).fused, 4);
    }
}
