//! Geometric-verification settings, with iRotate's RTAB-Map values where one exists, and validation.

use super::error::LoopError;

/// Settings of [`super::verify()`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VerifySettings {
    /// Accept a closure with at least this many inliers (RTAB-Map `Vis/MinInliers`: 20 by
    /// default, 15 as iRotate sets it). Also the least number of features either side may have.
    pub min_inliers: usize,
    /// RANSAC hypotheses drawn (RTAB-Map `Vis/Iterations` = 300).
    pub iterations: u32,
    /// A pair is an inlier when the hypothesis carries the query point within this distance of
    /// the candidate point, m. RTAB-Map thresholds reprojection error in pixels; in our 2-D
    /// metric setting the analogue is iRotate's `Icp/MaxCorrespondenceDistance` = 0.05 m.
    pub inlier_distance: f64,
    /// A word seen `a` times in the query and `b` in the candidate yields all `a·b` pairs when
    /// `a·b` is at most this, else none: the vocabulary is finite, so a word repeats within a
    /// view, and all pairs keep true matches at a bounded cost; a very common word mostly adds
    /// wrong pairs and is skipped.
    pub max_pairs_per_word: usize,
    /// Pairs considered at most (taken in word order), bounding each RANSAC iteration.
    pub max_correspondences: usize,
    /// The two points of a hypothesis must be at least this far apart, m: closer points give a
    /// rotation dominated by their noise.
    pub min_sample_separation: f64,
    /// Floor of the per-axis residual standard deviation in the covariance, m, so a handful of
    /// lucky residuals never claim an over-confident closure.
    pub min_residual_sigma: f64,
}

impl Default for VerifySettings {
    fn default() -> Self {
        VerifySettings {
            min_inliers: 15,
            iterations: 300,
            inlier_distance: 0.05,
            max_pairs_per_word: 4,
            max_correspondences: 2048,
            min_sample_separation: 0.2,
            min_residual_sigma: 0.005,
        }
    }
}

impl VerifySettings {
    /// Checks every field's range.
    pub fn validate(&self) -> Result<(), LoopError> {
        let bad = |field, message| Err(LoopError::BadSettings { field, message });
        // Three parameters (x, y, θ) need more than 1.5 points for a residual variance.
        if self.min_inliers < 3 {
            return bad("min_inliers", "must be at least 3");
        }
        if self.iterations == 0 || self.iterations > 1_000_000 {
            return bad("iterations", "must be in 1..=1000000");
        }
        if !(self.inlier_distance.is_finite() && self.inlier_distance > 0.0) {
            return bad("inlier_distance", "must be finite and positive");
        }
        if self.max_pairs_per_word == 0 {
            return bad("max_pairs_per_word", "must be at least 1");
        }
        if self.max_correspondences < 2 || self.max_correspondences > 1_000_000 {
            return bad("max_correspondences", "must be in 2..=1000000");
        }
        if !(self.min_sample_separation.is_finite() && self.min_sample_separation >= 0.0) {
            return bad("min_sample_separation", "must be finite and not negative");
        }
        if !(self.min_residual_sigma.is_finite() && self.min_residual_sigma > 0.0) {
            return bad("min_residual_sigma", "must be finite and positive");
        }
        Ok(())
    }
}
