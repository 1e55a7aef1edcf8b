//! The tuning of the scan matcher, checked before use.

use thiserror::Error;

/// Why an [`IcpSettings`] was rejected.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum IcpSettingsError {
    /// A field is outside the range it must lie in.
    #[error("icp setting `{field}` = {value} must be {expected}")]
    OutOfRange {
        field: &'static str,
        value: f64,
        expected: &'static str,
    },
}

/// Tuning of [`Icp`](super::Icp). Defaults follow reference §2.6 (RTAB-Map's caps and
/// correspondence ratio, libpointmatcher's 85 % trimming), scaled to a 360-beam planar lidar.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IcpSettings {
    /// Gauss-Newton iterations before giving up (`NotConverged`), ≥ 1.
    pub max_iterations: u32,
    /// A current point farther than this from every reference point has no correspondence, m.
    /// It must cover the error of the prior at the far end of the scan (rotation error × range).
    pub max_correspondence_distance: f64,
    /// Fraction of the correspondences with the largest point-to-line residual dropped in each
    /// iteration, in [0, 1): robustness to moving objects, occlusion edges and wrong pairs.
    pub trim_fraction: f64,
    /// Converged when one step moves the translation less than this, m, …
    pub convergence_translation: f64,
    /// … and the rotation less than this, rad.
    pub convergence_rotation: f64,
    /// Largest accepted distance between the result and the prior, m.
    pub max_translation_correction: f64,
    /// Largest accepted rotation between the result and the prior, rad.
    pub max_rotation_correction: f64,
    /// Fewest correspondences (after trimming) for a result, ≥ 4 (3 unknowns plus one for the
    /// residual variance).
    pub min_inliers: usize,
    /// Fewest correspondences as a fraction of the current points, in [0, 1].
    pub min_inlier_ratio: f64,
    /// Degenerate when the smallest eigenvalue of the (unit-normalised) information matrix is
    /// below this fraction of the largest, in (0, 1): a corridor leaves one direction unobserved.
    pub degeneracy_ratio: f64,
    /// Neighbours farther than this from a reference point do not take part in its line fit, m;
    /// keeps the fit off the far side of an occlusion edge.
    pub normal_radius: f64,
    /// A reference point whose neighbourhood spreads more than this (smaller over larger
    /// eigenvalue of its scatter, in (0, 1]) is a corner or clutter and gets no line.
    pub max_line_spread: f64,
}

impl Default for IcpSettings {
    fn default() -> Self {
        Self {
            max_iterations: 30,
            max_correspondence_distance: 0.5,
            trim_fraction: 0.15,
            convergence_translation: 1e-5,
            convergence_rotation: 1e-5,
            max_translation_correction: 0.2,
            max_rotation_correction: 0.3,
            min_inliers: 20,
            min_inlier_ratio: 0.2,
            degeneracy_ratio: 0.01,
            normal_radius: 0.3,
            max_line_spread: 0.05,
        }
    }
}

impl IcpSettings {
    /// Checks every field (NaN fails every check).
    pub fn validate(&self) -> Result<(), IcpSettingsError> {
        let err = |field, value: f64, expected| {
            Err(IcpSettingsError::OutOfRange {
                field,
                value,
                expected,
            })
        };
        let positive = [
            (
                "max_correspondence_distance",
                self.max_correspondence_distance,
            ),
            ("convergence_translation", self.convergence_translation),
            ("convergence_rotation", self.convergence_rotation),
            (
                "max_translation_correction",
                self.max_translation_correction,
            ),
            ("max_rotation_correction", self.max_rotation_correction),
            ("normal_radius", self.normal_radius),
        ];
        for (field, v) in positive {
            if !(v > 0.0 && v.is_finite()) {
                return err(field, v, "finite and > 0");
            }
        }
        if self.max_iterations == 0 {
            return err("max_iterations", 0.0, ">= 1");
        }
        if !(0.0..1.0).contains(&self.trim_fraction) {
            return err("trim_fraction", self.trim_fraction, "in [0, 1)");
        }
        if self.min_inliers < 4 {
            return err("min_inliers", self.min_inliers as f64, ">= 4");
        }
        if !(0.0..=1.0).contains(&self.min_inlier_ratio) {
            return err("min_inlier_ratio", self.min_inlier_ratio, "in [0, 1]");
        }
        if !(self.degeneracy_ratio > 0.0 && self.degeneracy_ratio < 1.0) {
            return err("degeneracy_ratio", self.degeneracy_ratio, "in (0, 1)");
        }
        if !(self.max_line_spread > 0.0 && self.max_line_spread <= 1.0) {
            return err("max_line_spread", self.max_line_spread, "in (0, 1]");
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn icp_settings_default_is_valid_and_bad_fields_are_named() {
        assert_eq!(IcpSettings::default().validate(), Ok(()));
        let bad = IcpSettings {
            trim_fraction: 1.0,
            ..IcpSettings::default()
        };
        assert!(matches!(
            bad.validate(),
            Err(IcpSettingsError::OutOfRange {
                field: "trim_fraction",
                ..
            })
        ));
        let nan = IcpSettings {
            max_correspondence_distance: f64::NAN,
            ..IcpSettings::default()
        };
        assert!(nan.validate().is_err());
        let few = IcpSettings {
            min_inliers: 3,
            ..IcpSettings::default()
        };
        assert!(few.validate().is_err());
    }
}
