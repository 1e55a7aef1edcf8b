//! A run's metrics as written to `metrics.json` (DESIGN §7): the four measured so far, each with
//! the numbers it was computed from, so a table can be re-derived without re-reading the run.

use serde::{Deserialize, Serialize};

use crate::ate::AteStats;
use crate::bac::Bac;
use crate::explored::Explored;

/// The metrics of one run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunMetrics {
    /// ATE of `slam.tum` against `ground_truth.tum`, m (the table reports `ate.rmse`).
    pub ate: AteStats,
    /// BAC of `map.pgm` against the world's ground-truth grid.
    pub bac: Bac,
    pub explored: Explored,
    /// Accepted loop closures over the run.
    pub loop_closures: u64,
    /// Planar ground-truth path length, m.
    pub path_length_m: f64,
    pub loops_per_metre: f64,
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
