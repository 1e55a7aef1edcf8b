//! Level 3: the camera headings that would see the most mapped visual features from the next
//! waypoint, as iRotate's `camera_best_heading` computes them at 10 Hz (reference §3.4).
//!
//! Features within `max_range` (10 m) of the target waypoint with a clear line of sight on the
//! map are binned by bearing (whole degrees); a `fov` (69°) window slides around the circle and
//! each window scores its feature count. As the reference, **every** window with the top score
//! is returned (its /opt_head carries all ties), in increasing direction order; none when no
//! feature is visible, so the caller keeps the waypoint heading.

use std::f64::consts::TAU;

use publishers::msg::plan::{Headings, MAX_HEADINGS};

use super::error::{UtilityError, check, check_point};
use super::sight::line_of_sight;
use crate::mapping::LogOddsGrid;

/// A visual word of the map, projected to the floor plane (world frame, m).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MappedFeature {
    pub position: [f64; 2],
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FeatureParams {
    /// Features farther than this from the target do not count, m (`max_feat_dist` = 10).
    pub max_range: f64,
    /// Window width, rad (69°).
    pub fov: f64,
    /// Direction bins (360: whole degrees).
    pub bins: usize,
}

impl Default for FeatureParams {
    fn default() -> Self {
        Self {
            max_range: 10.0,
            fov: 69f64.to_radians(),
            bins: 360,
        }
    }
}

/// The best headings at `target`; the header is left zeroed for the caller to stamp. When more
/// than [`MAX_HEADINGS`] windows tie, evenly spaced ones of the tied run are kept (first and
/// last included), so the kept set spans the same directions as the full one.
pub fn feature_headings(
    target: [f64; 2],
    features: &[MappedFeature],
    map: &LogOddsGrid,
    params: FeatureParams,
) -> Result<Headings, UtilityError> {
    check_point("target", 0, target)?;
    check(
        "max_range",
        "finite and > 0",
        params.max_range,
        params.max_range.is_finite() && params.max_range > 0.0,
    )?;
    check(
        "fov",
        "in (0, 2π]",
        params.fov,
        params.fov > 0.0 && params.fov <= TAU,
    )?;
    check(
        "bins",
        "in [1, 3600]",
        params.bins as f64,
        (1..=3600).contains(&params.bins),
    )?;
    for (i, f) in features.iter().enumerate() {
        check_point("feature", i, f.position)?;
    }
    let n = params.bins;
    let bin_width = TAU / n as f64;
    let mut counts = vec![0u32; n];
    for f in features {
        let (dx, dy) = (f.position[0] - target[0], f.position[1] - target[1]);
        if dx.hypot(dy) > params.max_range {
            continue;
        }
        // A feature lies on a surface, i.e. in (or on the face of) an occupied cell: its own
        // cell must not hide it.
        let own = map.geometry().cell_of(f.position);
        if !line_of_sight(map, target, f.position, own) {
            continue;
        }
        let bin = ((dy.atan2(dx) / bin_width).round() as i64).rem_euclid(n as i64);
        counts[bin as usize] += 1;
    }
    let width = ((params.fov / bin_width).round() as usize).clamp(1, n);
    // Integer sums: ties are exact.
    let sums: Vec<u32> = (0..n)
        .map(|start| (0..width).map(|k| counts[(start + k) % n]).sum())
        .collect();
    let mut out: Headings = bytemuck::Zeroable::zeroed();
    let top = sums.iter().copied().max().unwrap_or(0);
    if top == 0 {
        return Ok(out);
    }
    let tied: Vec<usize> = (0..n).filter(|&s| sums[s] == top).collect();
    let keep = tied.len().min(MAX_HEADINGS);
    for k in 0..keep {
        let pick = if keep == 1 {
            0
        } else {
            k * (tied.len() - 1) / (keep - 1)
        };
        let centre = tied[pick] as f64 + 0.5 * (width - 1) as f64;
        out.headings[k] = model::angle::wrap(centre * bin_width);
        out.scores[k] = f64::from(top);
    }
    out.count = keep as u32;
    Ok(out)
}
