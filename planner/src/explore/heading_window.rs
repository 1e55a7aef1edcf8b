//! The camera heading at a waypoint: the 69° window of directions with the most utility, as
//! iRotate's `getMaxUtility` picks it (reference §3.2 "Heading at a waypoint").
//!
//! Scores come per direction bin around the full circle; the window wraps around. Each window's
//! sum is computed afresh rather than by a running add-and-subtract, so that equal windows have
//! bit-equal sums and ties are real ties. Of tied windows the last (highest start bin) wins, as in
//! the reference, whose caller keeps the last of the tied headings.

use std::f64::consts::TAU;

use super::error::{ExploreError, check};

/// The chosen window.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeadingWindow {
    /// First bin of the window.
    pub start_bin: usize,
    /// Bins in the window.
    pub width_bins: usize,
    /// Sum of the window's scores.
    pub score: f64,
    /// Direction of the window's centre, rad in (−π, π].
    pub heading: f64,
}

/// The best window of width `fov` (rad) over `scores`, where bin `i` is the direction
/// `i · 2π / n` rad (world frame). The window holds `round(fov / bin width)` bins, at least one.
pub fn best_window(scores: &[f64], fov: f64) -> Result<HeadingWindow, ExploreError> {
    let n = scores.len();
    if n == 0 {
        return Err(ExploreError::NoBins);
    }
    check("fov", "in (0, 2π]", fov, fov > 0.0 && fov <= TAU)?;
    if let Some(i) = scores.iter().position(|s| !s.is_finite()) {
        return Err(ExploreError::Score(i));
    }
    let bin = TAU / n as f64;
    let width = ((fov / bin).round() as usize).clamp(1, n);
    let mut best: Option<(usize, f64)> = None;
    for start in 0..n {
        let sum: f64 = (0..width).map(|k| scores[(start + k) % n]).sum();
        if best.is_none_or(|(_, b)| sum >= b) {
            best = Some((start, sum));
        }
    }
    let (start_bin, score) = best.unwrap_or((0, 0.0));
    let centre = start_bin as f64 + 0.5 * (width - 1) as f64;
    Ok(HeadingWindow {
        start_bin,
        width_bins: width,
        score,
        heading: model::angle::wrap(centre * bin),
    })
}
