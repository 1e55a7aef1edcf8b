//! The pose graph's edges against the truth (issue 17): each odometry edge's and each accepted
//! closure's error, normalised by its own information matrix, from the planner's `edges.csv` and
//! `ground_truth.tum`; and the closures' precision.
//!
//! An edge claims node `to` at `z` in the frame of node `from`, with information Ω. At the true
//! camera poses of the two keyframes the graph's residual e = z⁻¹ ⊕ (x_from⁻¹ ⊕ x_to) (the
//! planner's `graph::residual`, reproduced here because `eval` reads files, not the planner) is
//! the edge's true error, and eᵀΩe its NEES: χ²(3) for an edge whose covariance is right. The
//! reference (`slam-and-metrics.md` §2.4) only says the information comes from the link
//! variances; measuring it is ours. A closure is *correct* when its translation is within
//! [`CORRECT_CLOSURE_M`] of the true one (issue 17's closure precision).

use std::io::BufRead;

use serde::{Deserialize, Serialize};

use crate::consistency::{NeesStats, NeesTrack};
use crate::csv_table::{CsvError, Table};
use crate::tum::TumPose;

/// Largest true translational error of a closure that still counts as correct, m.
pub const CORRECT_CLOSURE_M: f64 = 0.2;

/// One row of `edges.csv`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EdgeRow {
    pub closure: bool,
    pub from_stamp_s: f64,
    pub to_stamp_s: f64,
    /// Node `to` in node `from`'s frame: x, y, θ.
    pub z: [f64; 3],
    /// Upper triangle of Ω: xx, xy, xθ, yy, yθ, θθ.
    pub info: [f64; 6],
}

/// Reads `edges.csv`.
pub fn read_edges_csv(input: impl BufRead) -> Result<Vec<EdgeRow>, CsvError> {
    let t = Table::read(input)?;
    let cols = t.columns([
        "kind",
        "from_stamp_s",
        "to_stamp_s",
        "dx",
        "dy",
        "dtheta",
        "info_xx",
        "info_xy",
        "info_xt",
        "info_yy",
        "info_yt",
        "info_tt",
    ])?;
    t.rows
        .iter()
        .map(|row| {
            let n = |i: usize| row.number(cols[i]);
            Ok(EdgeRow {
                closure: row.text(cols[0])? == "closure",
                from_stamp_s: n(1)?,
                to_stamp_s: n(2)?,
                z: [n(3)?, n(4)?, n(5)?],
                info: [n(6)?, n(7)?, n(8)?, n(9)?, n(10)?, n(11)?],
            })
        })
        .collect()
}

fn wrap(a: f64) -> f64 {
    model::angle::wrap(a)
}

fn yaw(q: &[f64; 4]) -> f64 {
    let [x, y, z, w] = *q;
    (2.0 * (w * z + x * y)).atan2(1.0 - 2.0 * (y * y + z * z))
}

/// The true planar camera pose (x, y, yaw) at `t`, linearly between the two samples around it
/// (yaw along the shorter arc); `None` outside the trajectory or across a gap over 20 ms.
pub fn truth_at(truth: &[TumPose], t: f64) -> Option<[f64; 3]> {
    let k = truth.partition_point(|p| p.t < t);
    let b = truth.get(k)?;
    if b.t == t {
        return Some([b.p[0], b.p[1], yaw(&b.q)]);
    }
    let a = truth.get(k.checked_sub(1)?)?;
    if b.t - a.t > 0.02 {
        return None;
    }
    let f = (t - a.t) / (b.t - a.t);
    let (ya, yb) = (yaw(&a.q), yaw(&b.q));
    Some([
        a.p[0] + f * (b.p[0] - a.p[0]),
        a.p[1] + f * (b.p[1] - a.p[1]),
        wrap(ya + f * wrap(yb - ya)),
    ])
}

/// The graph's residual of measurement `z` between poses `xi` and `xj` (planner
/// `graph::residual::residual`).
pub fn residual(xi: [f64; 3], xj: [f64; 3], z: [f64; 3]) -> [f64; 3] {
    let (si, ci) = xi[2].sin_cos();
    let (dx, dy) = (xj[0] - xi[0], xj[1] - xi[1]);
    let rel = [ci * dx + si * dy, -si * dx + ci * dy];
    let (sz, cz) = z[2].sin_cos();
    let (ex, ey) = (rel[0] - z[0], rel[1] - z[1]);
    [
        cz * ex + sz * ey,
        -sz * ex + cz * ey,
        wrap(xj[2] - xi[2] - z[2]),
    ]
}

/// The edges' errors against the truth, in `metrics.json`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EdgeConsistency {
    /// Odometry edges: NEES (3 dof) and their true translational error, m.
    pub odometry: NeesStats,
    /// Accepted closures, the same.
    pub closures: NeesStats,
    /// Accepted closures whose true translational error is below 0.2 m, over all accepted
    /// (`None` without closures).
    pub closure_precision: Option<f64>,
    /// Edges whose keyframes fall outside the truth (0 in a sound run).
    pub unmatched: u64,
}

/// Measures `edges` against `truth`.
pub fn edge_consistency(edges: &[EdgeRow], truth: &[TumPose]) -> EdgeConsistency {
    let track = || NeesTrack::new(3, (0, 2, 1.0)).expect("3 dof");
    let (mut odometry, mut closures) = (track(), track());
    let (mut correct, mut unmatched) = (0u64, 0u64);
    for e in edges {
        let (Some(xi), Some(xj)) = (
            truth_at(truth, e.from_stamp_s),
            truth_at(truth, e.to_stamp_s),
        ) else {
            unmatched += 1;
            continue;
        };
        let r = residual(xi, xj, e.z);
        // Ω⁻¹ is the covariance the NEES track takes.
        let [xx, xy, xt, yy, yt, tt] = e.info;
        let omega = nalgebra::Matrix3::new(xx, xy, xt, xy, yy, yt, xt, yt, tt);
        let cov = omega
            .try_inverse()
            .unwrap_or_else(|| nalgebra::Matrix3::from_element(f64::NAN));
        let cov: Vec<f64> = (0..9).map(|i| cov[(i / 3, i % 3)]).collect();
        if e.closure {
            closures.push(&r, &cov);
            if r[0].hypot(r[1]) < CORRECT_CLOSURE_M {
                correct += 1;
            }
        } else {
            odometry.push(&r, &cov);
        }
    }
    let closures = closures.stats();
    EdgeConsistency {
        odometry: odometry.stats(),
        closure_precision: (closures.samples > 0).then(|| correct as f64 / closures.samples as f64),
        closures,
        unmatched,
    }
}
