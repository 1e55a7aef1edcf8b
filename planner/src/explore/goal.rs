//! Camera headings for a plan: the candidate path with the most utility and its waypoints' headings
//! (level 1, reference §3.2 "Path utility"), and one 1 m waypoint's heading re-optimised on the
//! latest map (level 2, §3.3 `mid_optimizer`).

use publishers::msg::plan::Waypoint;

use super::candidates::{Candidate, polyline_length};
use super::error::ExploreError;
use super::heading_window::best_window;
use crate::mapping::LogOddsGrid;
use crate::utility::{DirectionUtility, PathPosition, PathScore, score_path};

/// The best of `candidates` (the caller passes them shortest first) and its score, `None` without
/// candidates. Every candidate is scored with `score_path`; ties go to the earlier, i.e. shorter,
/// one, and a NaN utility never wins, as `utility::best_of_paths` decides (which stops at 4 paths;
/// `max_paths` may allow more).
pub fn best_candidate(
    candidates: &[Candidate],
    utility: &mut DirectionUtility,
    grid: &LogOddsGrid,
) -> Result<Option<(usize, PathScore)>, ExploreError> {
    let mut best: Option<(usize, PathScore)> = None;
    for (i, c) in candidates.iter().enumerate() {
        let score = score_path(utility, &c.waypoints, grid)?;
        let better = match &best {
            None => true,
            Some((_, b)) => score.utility > b.utility || b.utility.is_nan(),
        };
        if better {
            best = Some((i, score));
        }
    }
    Ok(best)
}

/// Plan waypoints from positions and headings (`headings[i]` for `points[i]`; missing ones 0),
/// with the reference's flags (original-implementation.md §3.3): the waypoints every 1 m (even
/// indices, the start included) must be reached with their heading (flag −1: within
/// `dist_tolerance` **and** |ψ_c − heading| < `angle_tolerance`), the 0.5 m intermediates (odd
/// indices) are passed through (flag 0), the camera steering meanwhile to the next waypoint's
/// heading (rt-core `PlanFollower::current_target`). The last waypoint is always reached with its
/// heading, even when a truncated path leaves it at an odd index. This is what makes the robot stop
/// and look at each 1 m waypoint: the level 1/2 headings are targets, not hints.
pub fn plan_waypoints(points: &[[f64; 2]], headings: &[f64]) -> Vec<Waypoint> {
    let last = points.len().saturating_sub(1);
    points
        .iter()
        .enumerate()
        .map(|(i, &position)| Waypoint {
            position,
            heading: model::angle::wrap(headings.get(i).copied().unwrap_or(0.0)),
            must_reach_heading: u32::from(i.is_multiple_of(2) || i == last),
            reserved: 0,
        })
        .collect()
}

/// The best heading at waypoint `target` of `waypoints` on `grid`, seen afresh (no cells discounted
/// as seen from earlier waypoints): the reference's `/get_best_head` call with dist 0 and the path
/// left from that waypoint to the end as the length (the reference passes the remaining waypoints
/// / 2, which is about the same).
pub fn level2_heading(
    utility: &mut DirectionUtility,
    grid: &LogOddsGrid,
    waypoints: &[Waypoint],
    target: usize,
) -> Result<f64, ExploreError> {
    let Some(wp) = waypoints.get(target) else {
        return Err(ExploreError::EmptyPath);
    };
    let rest: Vec<[f64; 2]> = waypoints[target..].iter().map(|w| w.position).collect();
    let at = PathPosition {
        dist: 0.0,
        length: polyline_length(&rest),
    };
    let fov = utility.params().fov;
    let scores = utility.scores(grid, wp.position, at)?;
    Ok(best_window(scores, fov)?.heading)
}

/// The circular mid-angle of `a` and `b`, the shorter way round (as `score_path` gives the odd
/// waypoints).
pub fn mid_angle(a: f64, b: f64) -> f64 {
    model::angle::wrap(a + 0.5 * model::angle::wrap(b - a))
}

/// Sets waypoint `target`'s heading to `heading` and gives the pass-through waypoints on either
/// side the mid-angle of their new neighbours, as the path scoring would have.
pub fn set_heading(waypoints: &mut [Waypoint], target: usize, heading: f64) {
    let n = waypoints.len();
    if target >= n {
        return;
    }
    waypoints[target].heading = model::angle::wrap(heading);
    if target >= 2 && waypoints[target - 1].must_reach_heading == 0 {
        waypoints[target - 1].heading =
            mid_angle(waypoints[target - 2].heading, waypoints[target].heading);
    }
    if target + 2 < n && waypoints[target + 1].must_reach_heading == 0 {
        waypoints[target + 1].heading =
            mid_angle(waypoints[target].heading, waypoints[target + 2].heading);
    }
}
