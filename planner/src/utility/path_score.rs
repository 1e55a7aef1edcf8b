//! The utility of a candidate path and the choice among paths, as iRotate's `get_best_path`
//! computes them (reference §3.2 "Path utility", §3.1 step 4).
//!
//! The waypoints are `explore::waypoints`' 0.5 m samples with an odd count; the utility is
//! evaluated at the even indices (every 1 m, ending on the goal) with the distance travelled so
//! far in the weight. Each evaluated waypoint contributes its best `fov` window
//! (`explore::best_window`); the path's utility is Σ_k maxUtility_k, divided by Σ_k e^(−λ·dist_k)
//! when `weighted_avg` is set. Cells counted at an earlier waypoint are not counted again.

use crate::explore::{HeadingWindow, best_window};
use crate::mapping::LogOddsGrid;

use super::error::{UtilityError, check_point};
use super::viewpoint::{DirectionUtility, PathPosition};

/// The reference keeps at most the 4 shortest paths (§3.1 step 4).
pub const MAX_CANDIDATE_PATHS: usize = 4;

/// One waypoint where the utility was evaluated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EvaluatedWaypoint {
    /// Index into the path's waypoints.
    pub index: usize,
    /// Path distance travelled to it, m.
    pub dist: f64,
    /// Its best heading window (score = maxUtility_k).
    pub window: HeadingWindow,
}

/// A scored path.
#[derive(Debug, Clone, PartialEq)]
pub struct PathScore {
    /// The path utility (a weighted average if `weighted_avg`).
    pub utility: f64,
    /// Σ_k maxUtility_k, before any averaging.
    pub total: f64,
    pub evaluated: Vec<EvaluatedWaypoint>,
    /// A camera heading for every waypoint, rad: the window centre at evaluated ones, the
    /// mid-angle between its neighbours at the ones in between (the reference's odd waypoints).
    pub headings: Vec<f64>,
}

/// Scores the path through `waypoints` on `map` with the workspace's parameters. Evaluated are
/// the even indices and, if the count is even, the last waypoint too, so the goal always counts.
pub fn score_path(
    utility: &mut DirectionUtility,
    waypoints: &[[f64; 2]],
    map: &LogOddsGrid,
) -> Result<PathScore, UtilityError> {
    if waypoints.is_empty() {
        return Err(UtilityError::EmptyPath);
    }
    for (i, &w) in waypoints.iter().enumerate() {
        check_point("waypoint", i, w)?;
    }
    let mut dists = Vec::with_capacity(waypoints.len());
    let mut s = 0.0;
    for (i, w) in waypoints.iter().enumerate() {
        if i > 0 {
            let p = waypoints[i - 1];
            s += (w[0] - p[0]).hypot(w[1] - p[1]);
        }
        dists.push(s);
    }
    let length = s;
    let params = *utility.params();
    let last = waypoints.len() - 1;
    utility.start_path(map);
    let mut evaluated = Vec::new();
    let (mut total, mut norm) = (0.0, 0.0);
    for (index, &w) in waypoints.iter().enumerate() {
        if index % 2 != 0 && index != last {
            continue;
        }
        let at = PathPosition {
            dist: dists[index],
            length,
        };
        let scores = utility.scores_along_path(map, w, at)?;
        let window = best_window(scores, params.fov)?;
        total += window.score;
        norm += (-params.lambda * at.dist).exp();
        evaluated.push(EvaluatedWaypoint {
            index,
            dist: at.dist,
            window,
        });
    }
    let utility_value = if params.weighted_avg && norm > 0.0 {
        total / norm
    } else {
        total
    };
    Ok(PathScore {
        utility: utility_value,
        total,
        headings: fill_headings(waypoints.len(), &evaluated),
        evaluated,
    })
}

/// Headings for all waypoints: evaluated ones from their window; one in between gets the
/// circular mid-angle of its evaluated neighbours (the shorter way round).
fn fill_headings(n: usize, evaluated: &[EvaluatedWaypoint]) -> Vec<f64> {
    let mut headings = vec![0.0; n];
    for pair in evaluated.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        let (ha, hb) = (a.window.heading, b.window.heading);
        let mid = model::angle::wrap(ha + 0.5 * model::angle::wrap(hb - ha));
        for h in &mut headings[a.index + 1..b.index] {
            *h = mid;
        }
    }
    for e in evaluated {
        headings[e.index] = e.window.heading;
    }
    headings
}

/// The index of the best of the first [`MAX_CANDIDATE_PATHS`] scored paths (the caller passes
/// them sorted by length, as the reference does). Ties go to the lower index, i.e. the shorter
/// path; the reference does not say. A NaN utility never wins.
pub fn best_of_paths(paths: &[PathScore]) -> Result<usize, UtilityError> {
    let mut best: Option<(usize, f64)> = None;
    for (i, p) in paths.iter().take(MAX_CANDIDATE_PATHS).enumerate() {
        if best.is_none_or(|(_, b)| p.utility > b || b.is_nan()) {
            best = Some((i, p.utility));
        }
    }
    best.map(|(i, _)| i).ok_or(UtilityError::NoPaths)
}
