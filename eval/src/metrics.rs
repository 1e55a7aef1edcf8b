//! A run's metrics as written to `metrics.json` (DESIGN §7): every number of the paper's tables
//! and the quantities they were computed from, so a table can be re-derived without re-reading
//! the run.

use serde::{Deserialize, Serialize};

use crate::ate::AteStats;
use crate::bac::Bac;
use crate::consistency::EstimatorConsistency;
use crate::control::ControlMetrics;
use crate::edges::EdgeConsistency;
use crate::explored::Explored;
use crate::heading::HeadingStats;

/// The metrics of one run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunMetrics {
    /// Simulated time the ground truth covers, s.
    pub simulated_s: f64,
    /// ATE of `slam.tum` against `ground_truth.tum`, m (the table reports `ate.rmse`).
    pub ate: AteStats,
    /// The keyframes' camera-heading error after the ATE's rigid fit, degrees (`null` in
    /// metrics written before issue 17).
    #[serde(default)]
    pub heading: Option<HeadingStats>,
    /// BAC of `map.pgm` against the world's ground-truth grid.
    pub bac: Bac,
    pub explored: Explored,
    /// Accepted loop closures over the run: global (visual) + local (proximity).
    pub loop_closures: u64,
    pub loop_closures_visual: u64,
    pub loop_closures_proximity: u64,
    /// Planar ground-truth path length, m.
    pub path_length_m: f64,
    /// Loop closures per metre (`None`: the robot did not move).
    pub loops_per_metre: Option<f64>,
    /// Σ over the 3 wheels of their |rotation|, rad.
    pub wheel_rotation_rad: f64,
    /// The paper's energy measure, rad/m.
    pub wheel_rotation_per_metre: Option<f64>,
    /// Σ|Δθ| of the base per metre, rad/m.
    pub robot_rotation_per_metre: Option<f64>,
    /// The camera joint's |rotation| per metre, rad/m (ECMR's camera yaw per metre).
    pub camera_rotation_per_metre: Option<f64>,
    /// Σ|Δψ| of the camera's world heading per metre, rad/m.
    pub camera_heading_rotation_per_metre: Option<f64>,
    /// Normalised entropy of the map (mean bits per known cell) in the last 2 s bucket.
    pub normalized_entropy: f64,
    /// Known area in the last bucket, m².
    pub final_known_area_m2: f64,
    /// Contacts of the base with an obstacle.
    pub collisions: u64,
    /// The control node's safety interventions and command smoothness, from
    /// `control_counters.json` (`null` when the run wrote none).
    #[serde(default)]
    pub control: Option<ControlMetrics>,
    /// The robot and camera EKFs against the truth: errors and NEES, from
    /// `estimator_consistency.json` (`null` when the run wrote none).
    #[serde(default)]
    pub estimators: Option<EstimatorConsistency>,
    /// The pose graph's odometry edges and accepted closures against the truth, from
    /// `edges.csv` (`null` for a run without it).
    #[serde(default)]
    pub edges: Option<EdgeConsistency>,
}

impl RunMetrics {
    /// Pretty JSON for `metrics.json`.
    pub fn to_json(&self) -> Result<String, serde_json::Error> {
        serde_json::to_string_pretty(self)
    }

    pub fn from_json(text: &str) -> Result<Self, serde_json::Error> {
        serde_json::from_str(text)
    }
}
