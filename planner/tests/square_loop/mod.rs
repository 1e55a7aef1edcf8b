//! The drifting square loop the pose-graph tests share: its ground truth and a diagonal covariance.
#![allow(dead_code)] // each test file uses a part

use nalgebra::{Matrix3, Vector3};
use planner::graph::Pose2;
use std::f64::consts::FRAC_PI_2;

/// Node spacing along the loop, m.
pub const STEP: f64 = 0.25;

/// Ground truth around a 4 m × 5 m rectangle, one node every [`STEP`], ending back at the start
/// (73 nodes, 72 odometry edges); each node faces along the side it starts.
pub fn ground_truth() -> Vec<Pose2> {
    let corners: [(f64, f64); 5] = [(0.0, 0.0), (4.0, 0.0), (4.0, 5.0), (0.0, 5.0), (0.0, 0.0)];
    let mut out = Vec::new();
    for side in 0..4 {
        let (x0, y0) = corners[side];
        let (x1, y1) = corners[side + 1];
        let heading = (y1 - y0).atan2(x1 - x0);
        let steps = ((x1 - x0).hypot(y1 - y0) / STEP).round() as usize;
        for k in 0..steps {
            let f = k as f64 / steps as f64;
            out.push(Pose2::new(x0 + f * (x1 - x0), y0 + f * (y1 - y0), heading));
        }
    }
    out.push(Pose2::new(0.0, 0.0, -FRAC_PI_2));
    out
}

/// A diagonal covariance: `sxy` m on x and y, `sth` rad on the heading.
pub fn cov(sxy: f64, sth: f64) -> Matrix3<f64> {
    Matrix3::from_diagonal(&Vector3::new(sxy * sxy, sxy * sxy, sth * sth))
}
