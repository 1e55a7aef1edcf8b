//! Point-to-line ICP between two scans: Gauss-Newton on (tx, ty, θ) from a motion prior, with
//! trimming, a fit covariance and typed failures.

use nalgebra::{Matrix3, SymmetricEigen, Vector3};

use super::kdtree::KdTree;
use super::lines::fit_line;
use super::points::{MAX_POINTS, ScanPoints};
use super::se2::Se2;
use super::settings::{IcpSettings, IcpSettingsError};

/// How an alignment ended. Anything but `Converged` must not be fused.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum IcpStatus {
    /// The steps became smaller than the convergence thresholds and every check passed.
    Converged,
    /// One direction is (almost) unobserved: the smallest eigenvalue of the information matrix,
    /// with rotation scaled to metres at the scan's RMS radius, over the largest is `ratio`.
    Degenerate { ratio: f64 },
    /// Too few points, lines or correspondences: `found` where `required` were needed.
    TooFewPoints { found: usize, required: usize },
    /// The result is farther from the prior than the caps allow.
    CorrectionTooLarge { translation: f64, rotation: f64 },
    /// The iteration limit was reached first.
    NotConverged,
    /// The prior is not finite.
    InvalidPrior,
}

/// The outcome of [`Icp::align`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IcpResult {
    /// Pose of the current scan in the reference scan's frame (maps current points onto the
    /// reference); the prior when no iteration ran.
    pub transform: Se2,
    /// Covariance of (x, y, θ) of `transform`: σ²·(JᵀJ)⁻¹ with σ² the residual variance of the
    /// kept correspondences. Large along a poorly constrained direction; symmetric and finite.
    pub covariance: Matrix3<f64>,
    /// Current points with a correspondence within the maximum distance, over all current points.
    pub inlier_ratio: f64,
    /// Correspondences kept after trimming in the last evaluation.
    pub inliers: usize,
    /// Gauss-Newton steps taken.
    pub iterations: u32,
    /// RMS point-to-line residual of the kept correspondences, m.
    pub rms_residual: f64,
    /// Smallest over largest eigenvalue of the normalised information matrix (1 = isotropic).
    pub eigen_ratio: f64,
    pub status: IcpStatus,
}

impl IcpResult {
    /// Whether the result may be fused.
    pub fn is_converged(&self) -> bool {
        self.status == IcpStatus::Converged
    }
}

/// A validated scan matcher. Stateless between calls: every buffer is a fixed-size array on the
/// stack of [`Icp::align`], so a call allocates nothing and depends only on its arguments.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Icp {
    settings: IcpSettings,
}

/// The reference scan prepared for matching: its points that have a line, with the lines.
struct Reference {
    points: [[f64; 2]; MAX_POINTS],
    anchors: [[f64; 2]; MAX_POINTS],
    normals: [[f64; 2]; MAX_POINTS],
    len: usize,
    tree: KdTree,
}

/// The normal equations at one transform.
struct Linearization {
    info: Matrix3<f64>,
    grad: Vector3<f64>,
    sum_r2: f64,
    /// Sum of |R·p|² over the kept pairs, for the rotation scale.
    sum_rho2: f64,
    matched: usize,
    kept: usize,
}

impl Icp {
    /// A matcher with `settings`, if they are valid.
    pub fn new(settings: IcpSettings) -> Result<Self, IcpSettingsError> {
        settings.validate()?;
        Ok(Self { settings })
    }

    /// The settings.
    pub fn settings(&self) -> &IcpSettings {
        &self.settings
    }

    /// Aligns `current` to `reference`, starting from `prior` (the motion between the two scans
    /// from the state estimate, as the pose of the current scan in the reference frame).
    pub fn align(&self, reference: &ScanPoints, current: &ScanPoints, prior: Se2) -> IcpResult {
        let s = &self.settings;
        let mut result = IcpResult {
            transform: prior,
            covariance: Matrix3::zeros(),
            inlier_ratio: 0.0,
            inliers: 0,
            iterations: 0,
            rms_residual: 0.0,
            eigen_ratio: 0.0,
            status: IcpStatus::NotConverged,
        };
        if !prior.is_finite() {
            result.status = IcpStatus::InvalidPrior;
            return result;
        }
        let refs = self.prepare(reference);
        let found = refs.len.min(current.len());
        if found < s.min_inliers {
            result.status = IcpStatus::TooFewPoints {
                found,
                required: s.min_inliers,
            };
            return result;
        }

        let cur = current.as_slice();
        let mut t = prior;
        let mut converged = false;
        let mut lin = self.linearize(&refs, cur, t);
        while result.iterations < s.max_iterations {
            if let Some(status) = self.too_few(&lin, cur.len()) {
                result.status = status;
                return result;
            }
            let Some(chol) = lin.info.cholesky() else {
                break;
            };
            let step = -chol.solve(&lin.grad);
            if !step.iter().all(|v| v.is_finite()) {
                break;
            }
            // (x, y, θ) is a global parameterisation of p' = R(θ)p + t, so the step adds.
            t = Se2::new(t.x + step[0], t.y + step[1], t.theta + step[2]);
            result.iterations += 1;
            lin = self.linearize(&refs, cur, t);
            if step[0].hypot(step[1]) < s.convergence_translation
                && step[2].abs() < s.convergence_rotation
            {
                converged = true;
                break;
            }
        }
        result.transform = t;
        self.fill_statistics(&lin, cur.len(), &mut result);

        let correction = prior.inverse().compose(&t);
        let (dt, dr) = (correction.x.hypot(correction.y), correction.theta.abs());
        result.status = if let Some(status) = self.too_few(&lin, cur.len()) {
            status
        } else if result.eigen_ratio.is_nan() || result.eigen_ratio < s.degeneracy_ratio {
            IcpStatus::Degenerate {
                ratio: result.eigen_ratio,
            }
        } else if dt > s.max_translation_correction || dr > s.max_rotation_correction {
            IcpStatus::CorrectionTooLarge {
                translation: dt,
                rotation: dr,
            }
        } else if converged {
            IcpStatus::Converged
        } else {
            IcpStatus::NotConverged
        };
        result
    }

    /// Fits the reference lines and indexes the points that have one.
    fn prepare(&self, reference: &ScanPoints) -> Reference {
        let s = &self.settings;
        let pts = reference.as_slice();
        let mut refs = Reference {
            points: [[0.0; 2]; MAX_POINTS],
            anchors: [[0.0; 2]; MAX_POINTS],
            normals: [[0.0; 2]; MAX_POINTS],
            len: 0,
            tree: KdTree::build(&[]),
        };
        for i in 0..pts.len() {
            if let Some((anchor, normal)) = fit_line(pts, i, s.normal_radius, s.max_line_spread) {
                refs.points[refs.len] = pts[i];
                refs.anchors[refs.len] = anchor;
                refs.normals[refs.len] = normal;
                refs.len += 1;
            }
        }
        refs.tree = KdTree::build(&refs.points[..refs.len]);
        refs
    }

    /// Pairs each current point (moved by `t`) with the nearest reference line point, drops the
    /// worst residuals, and sums the normal equations of the rest.
    fn linearize(&self, refs: &Reference, cur: &[[f64; 2]], t: Se2) -> Linearization {
        let s = &self.settings;
        let max_d2 = s.max_correspondence_distance.powi(2);
        let (sin, cos) = t.theta.sin_cos();
        // Per pair: the rotated current point and its residual and reference index.
        let mut rotated = [[0.0; 2]; MAX_POINTS];
        let mut line = [0u16; MAX_POINTS];
        let mut resid = [0.0; MAX_POINTS];
        let mut abs_sorted = [0.0; MAX_POINTS];
        let mut matched = 0;
        let ref_pts = &refs.points[..refs.len];
        for p in cur {
            let rp = [cos * p[0] - sin * p[1], sin * p[0] + cos * p[1]];
            let q = [rp[0] + t.x, rp[1] + t.y];
            if let Some((j, _)) = refs.tree.nearest(ref_pts, q, max_d2) {
                let (a, n) = (refs.anchors[j], refs.normals[j]);
                let r = n[0] * (q[0] - a[0]) + n[1] * (q[1] - a[1]);
                rotated[matched] = rp;
                line[matched] = j as u16;
                resid[matched] = r;
                abs_sorted[matched] = r.abs();
                matched += 1;
            }
        }
        // Trimming: keep the pairs whose |r| is within the (1 − trim) quantile.
        let keep = ((matched as f64) * (1.0 - s.trim_fraction)).ceil() as usize;
        let threshold = if keep == 0 {
            f64::NEG_INFINITY
        } else {
            let (_, kth, _) =
                abs_sorted[..matched].select_nth_unstable_by(keep - 1, f64::total_cmp);
            *kth
        };
        let mut lin = Linearization {
            info: Matrix3::zeros(),
            grad: Vector3::zeros(),
            sum_r2: 0.0,
            sum_rho2: 0.0,
            matched,
            kept: 0,
        };
        for k in 0..matched {
            let r = resid[k];
            if r.abs() > threshold {
                continue;
            }
            let n = refs.normals[line[k] as usize];
            let rp = rotated[k];
            // ∂p'/∂θ = (−(Rp)_y, (Rp)_x).
            let jac = Vector3::new(n[0], n[1], -n[0] * rp[1] + n[1] * rp[0]);
            lin.info += jac * jac.transpose();
            lin.grad += jac * r;
            lin.sum_r2 += r * r;
            lin.sum_rho2 += rp[0] * rp[0] + rp[1] * rp[1];
            lin.kept += 1;
        }
        lin
    }

    /// `TooFewPoints` when the correspondences fall below the minimum count or ratio.
    fn too_few(&self, lin: &Linearization, n_cur: usize) -> Option<IcpStatus> {
        let s = &self.settings;
        let required = s
            .min_inliers
            .max((s.min_inlier_ratio * n_cur as f64).ceil() as usize);
        if lin.kept < s.min_inliers {
            Some(IcpStatus::TooFewPoints {
                found: lin.kept,
                required: s.min_inliers,
            })
        } else if lin.matched < required {
            Some(IcpStatus::TooFewPoints {
                found: lin.matched,
                required,
            })
        } else {
            None
        }
    }

    /// Covariance, eigenvalue ratio, residual and inlier statistics at the final transform.
    fn fill_statistics(&self, lin: &Linearization, n_cur: usize, out: &mut IcpResult) {
        out.inliers = lin.kept;
        out.inlier_ratio = if n_cur == 0 {
            0.0
        } else {
            lin.matched as f64 / n_cur as f64
        };
        if lin.kept == 0 {
            out.covariance = Matrix3::identity() * 1e12;
            return;
        }
        out.rms_residual = (lin.sum_r2 / lin.kept as f64).sqrt();
        // Degeneracy on a unit-free matrix: rotation in metres at the RMS radius of the points,
        // so that a wall at 10 m does not look better constrained in θ than in x just by lever.
        let rho = (lin.sum_rho2 / lin.kept as f64).sqrt().max(1e-3);
        let scale = Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, 1.0 / rho));
        let normalized = SymmetricEigen::new(scale * lin.info * scale).eigenvalues;
        let (lo, hi) = (normalized.min(), normalized.max());
        out.eigen_ratio = if hi > 0.0 { (lo / hi).max(0.0) } else { 0.0 };
        // σ²·(JᵀJ)⁻¹ from the eigen decomposition, with eigenvalues floored so that an unobserved
        // direction gives a huge but finite variance instead of a failed inverse.
        let sigma2 = if lin.kept > 3 {
            lin.sum_r2 / (lin.kept - 3) as f64
        } else {
            lin.sum_r2
        }
        .max(1e-12);
        let eig = SymmetricEigen::new(lin.info);
        let floor = eig.eigenvalues.max().max(1e-12) * 1e-12;
        let mut cov = Matrix3::zeros();
        for k in 0..3 {
            let v = eig.eigenvectors.column(k);
            cov += v * v.transpose() * (sigma2 / eig.eigenvalues[k].max(floor));
        }
        out.covariance = (cov + cov.transpose()) * 0.5;
    }
}
