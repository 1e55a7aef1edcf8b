//! Waypoints along a planned path, as iRotate's `refinePlan` makes them (reference §3.1 "FSM
//! filtering and path generation", step 3): one every 0.5 m of path, the start included, a
//! point closer than 0.25 m to the path's end dropped, and an **odd** count so that the utility
//! can be evaluated every 1 m, at the even indices, ending on the goal.
//!
//! The end of the path is always the last waypoint (the robot must reach the frontier); the
//! "last point closer than 0.25 m" that the reference drops is the regular sample just before
//! it, so the final leg is up to spacing + 0.25 m. When the count comes out even, the midpoint of
//! the last leg is inserted: no leg gets longer than 0.75 m, where dropping a point to make the
//! count odd would leave a final leg of up to 1.25 m.

use super::error::{ExploreError, check};

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WaypointParams {
    /// Path length between waypoints, m.
    pub spacing: f64,
    /// A sample closer than this to the path's end is dropped, m.
    pub min_last: f64,
}

impl Default for WaypointParams {
    fn default() -> Self {
        Self {
            spacing: 0.5,
            min_last: 0.25,
        }
    }
}

/// The waypoints along the polyline `points` (m).
pub fn waypoints(
    points: &[[f64; 2]],
    params: WaypointParams,
) -> Result<Vec<[f64; 2]>, ExploreError> {
    check(
        "spacing",
        "finite and > 0",
        params.spacing,
        params.spacing.is_finite() && params.spacing > 0.0,
    )?;
    check(
        "min_last",
        "finite, ≥ 0 and < spacing",
        params.min_last,
        params.min_last.is_finite() && params.min_last >= 0.0 && params.min_last < params.spacing,
    )?;
    let (&first, &last) = match (points.first(), points.last()) {
        (Some(f), Some(l)) => (f, l),
        _ => return Err(ExploreError::EmptyPath),
    };
    if let Some(i) = points
        .iter()
        .position(|p| !(p[0].is_finite() && p[1].is_finite()))
    {
        return Err(ExploreError::PathPoint(i));
    }
    let lengths: Vec<f64> = points
        .windows(2)
        .map(|p| (p[1][0] - p[0][0]).hypot(p[1][1] - p[0][1]))
        .collect();
    let total: f64 = lengths.iter().sum();
    if total == 0.0 {
        return Ok(vec![first]);
    }
    // Samples at s = 0, spacing, 2·spacing, … short of the end (each from its own multiple, so
    // the error does not accumulate).
    let mut out = Vec::new();
    let mut seg = 0;
    let mut seg_start = 0.0;
    for k in 0.. {
        let s = k as f64 * params.spacing;
        if s >= total {
            break;
        }
        while seg + 1 < lengths.len() && seg_start + lengths[seg] < s {
            seg_start += lengths[seg];
            seg += 1;
        }
        out.push(along(
            points[seg],
            points[seg + 1],
            lengths[seg],
            s - seg_start,
        ));
    }
    let last_s = (out.len() - 1) as f64 * params.spacing;
    if out.len() > 1 && total - last_s < params.min_last {
        out.pop();
    }
    out.push(last);
    if out.len() % 2 == 0 {
        let n = out.len();
        let (a, b) = (out[n - 2], out[n - 1]);
        out.insert(n - 1, [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])]);
    }
    Ok(out)
}

/// The point `t` m from `a` towards `b`, `len` m apart.
fn along(a: [f64; 2], b: [f64; 2], len: f64, t: f64) -> [f64; 2] {
    if len == 0.0 {
        return a;
    }
    let f = (t / len).clamp(0.0, 1.0);
    [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])]
}
