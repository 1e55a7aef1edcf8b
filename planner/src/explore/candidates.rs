//! Candidate paths to the frontiers for one level-1 decision, filtered as iRotate's FSM filters
//! them before scoring (reference §3.1 "FSM filtering and path generation").
//!
//! 1. Frontiers nearer than `min_distance` to the robot are dropped, and so are those within
//!    `last_end_radius` of the previous plan's end (0.5 m, 1 m after a failed goal).
//! 2. Each remaining frontier gets the cheapest path to the reachable cell nearest its goal within
//!    `goal_tolerance` (move_base's `make_plan` tolerance), never through an unknown, occupied or
//!    inscribed cell; frontiers without one are counted as unreachable.
//! 3. Each path becomes waypoints every `spacing` with an odd count (`explore::waypoints`).
//! 4. Paths sorted by path length (ties by frontier order); paths ending nearer than 0.3 m to the robot
//!    are dropped, as are paths ending within 1 m of a shorter kept one; the `max_paths` shortest
//!    remain.
//!
//! A plan holds at most `PLAN_MAX_WAYPOINTS` waypoints (a 64 m path at 0.5 m): a longer path is cut
//! to the largest odd count that fits, and its end is then where the cut falls. The next decision
//! continues from there.

use publishers::msg::plan::PLAN_MAX_WAYPOINTS;

use super::error::ExploreError;
use super::frontiers::Frontier;
use super::path::Path;
use super::reach::Reach;
use super::settings::{END_SEPARATION, MIN_END_DISTANCE};
use super::waypoints::{WaypointParams, waypoints};
use crate::mapping::costmap::Costmap;

/// The filters of one decision.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CandidateFilter {
    /// m.
    pub min_distance: f64,
    /// The previous plan's end and the radius around it to skip, m.
    pub last_end: Option<[f64; 2]>,
    pub last_end_radius: f64,
    /// m.
    pub goal_tolerance: f64,
    /// m.
    pub spacing: f64,
    pub max_paths: usize,
}

/// One candidate.
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    /// Index into the frontier list.
    pub frontier: usize,
    /// The frontier's goal point, m.
    pub goal: [f64; 2],
    pub path: Path,
    /// Odd count, first at the robot, last at the path's end.
    pub waypoints: Vec<[f64; 2]>,
}

impl Candidate {
    /// Where the waypoints end, m.
    pub fn end(&self) -> [f64; 2] {
        self.waypoints.last().copied().unwrap_or(self.goal)
    }
}

/// The candidates, shortest first, and how many frontiers passed the distance filters but had no
/// path.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Candidates {
    pub paths: Vec<Candidate>,
    pub unreachable: usize,
}

/// The candidate paths from the robot at `robot` (m) to `frontiers`, on `costmap` searched by
/// `reach` (from the same robot position).
pub fn candidate_paths(
    frontiers: &[Frontier],
    reach: &Reach,
    costmap: &Costmap,
    robot: [f64; 2],
    filter: &CandidateFilter,
) -> Result<Candidates, ExploreError> {
    let params = WaypointParams {
        spacing: filter.spacing,
        // The reference drops a last sample closer than 0.25 m at 0.5 m spacing: half a spacing.
        min_last: 0.5 * filter.spacing,
    };
    let mut out = Candidates::default();
    let mut all = Vec::new();
    for (i, f) in frontiers.iter().enumerate() {
        if dist(f.goal, robot) < filter.min_distance {
            continue;
        }
        if filter
            .last_end
            .is_some_and(|e| dist(f.goal, e) < filter.last_end_radius)
        {
            continue;
        }
        let Some(path) = reach.path_near(costmap, f.goal, filter.goal_tolerance) else {
            out.unreachable += 1;
            continue;
        };
        let mut wps = waypoints(&path.points, params)?;
        if wps.len() > PLAN_MAX_WAYPOINTS {
            // PLAN_MAX_WAYPOINTS is even: one fewer keeps the count odd.
            wps.truncate(PLAN_MAX_WAYPOINTS - 1);
        }
        all.push(Candidate {
            frontier: i,
            goal: f.goal,
            path,
            waypoints: wps,
        });
    }
    // A stable sort keeps frontier order among equal lengths.
    all.sort_by(|a, b| a.path.length.total_cmp(&b.path.length));
    for c in all {
        if out.paths.len() >= filter.max_paths {
            break;
        }
        let end = c.end();
        if dist(end, robot) < MIN_END_DISTANCE {
            continue;
        }
        if out
            .paths
            .iter()
            .any(|k| dist(k.end(), end) < END_SEPARATION)
        {
            continue;
        }
        out.paths.push(c);
    }
    Ok(out)
}

pub(crate) fn dist(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

pub(crate) fn polyline_length(points: &[[f64; 2]]) -> f64 {
    points.windows(2).map(|p| dist(p[0], p[1])).sum()
}
