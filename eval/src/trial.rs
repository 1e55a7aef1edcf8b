//! One trial of a sweep as `trial.json` describes it: which world, start, scenario and seed a
//! trial directory holds, written by `swivel sweep` before the run and read by `swivel report`.
//!
//! A sweep lays its trials out as `OUT/<world>/<scenario>/trial-<NN>/`; a trial is complete
//! once its run has written `summary.json`, the last file `swivel explore` writes.

use std::path::Path;

use serde::{Deserialize, Serialize};

/// The file that marks a trial directory.
pub const TRIAL_FILE: &str = "trial.json";
/// The file whose presence says the trial's run finished.
pub const COMPLETE_FILE: &str = "summary.json";

/// What a trial is.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrialSpec {
    /// The world's label in tables: its name, or the YAML file's stem (`small_house`).
    pub world: String,
    /// How the world was given: a name or a path, as `swivel explore --world` takes it.
    pub world_source: String,
    /// Start pose x, y (m), yaw (rad); `None`: the world's default start.
    pub start: Option<[f64; 3]>,
    /// Scenario name (`a`, `a_nc`, `hh`, …).
    pub scenario: String,
    /// Trial index; the run's seed.
    pub trial: u32,
    pub seed: u64,
    pub duration_s: f64,
}

impl TrialSpec {
    /// The trial's directory under a sweep's output directory.
    pub fn dir_in(&self, out: &Path) -> std::path::PathBuf {
        out.join(&self.world)
            .join(&self.scenario)
            .join(format!("trial-{:02}", self.trial))
    }

    pub fn to_json(&self) -> Result<String, serde_json::Error> {
        serde_json::to_string_pretty(self)
    }

    pub fn from_json(text: &str) -> Result<Self, serde_json::Error> {
        serde_json::from_str(text)
    }
}
