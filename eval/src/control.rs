//! The control node's command counters in a run's `metrics.json`: the safety layer's interventions
//! and the command smoothness (rt-core's `safety` module defines them; DESIGN §4, a layer the
//! reference, `original-implementation.md` §2.2, never had), read from the run directory's
//! `control_counters.json`, which the in-process and the multi-process executives write at the end
//! of a run.

use std::path::Path;

use serde::{Deserialize, Serialize};

/// The file the executives write.
pub const CONTROL_COUNTERS_JSON: &str = "control_counters.json";

/// The control node's counters at the end of a run, as `control_counters.json` holds them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControlCounters {
    /// Ticks on which the safety layer scaled the translation down, not to zero.
    pub safety_scaled: u64,
    /// Ticks on which it stopped the translation.
    pub safety_stopped: u64,
    /// Commands counted (control ticks).
    pub command_ticks: u64,
    /// Ticks on which some control's Δu reversed the previous tick's, both > 10 % of its range.
    pub command_reversals: u64,
    /// Σ over ticks and the four body controls of |Δu| / range (range = 2 × limit).
    pub command_variation: f64,
    /// Encoder steps the control node dropped as outliers (0 in a sound run; absent in runs
    /// from before it was counted).
    #[serde(default)]
    pub encoder_outliers: u64,
}

/// The counters in `metrics.json`, with the shares and per-metre values derived from them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControlMetrics {
    pub counters: ControlCounters,
    /// Interventions (scaled + stopped) over command ticks.
    pub safety_share: Option<f64>,
    /// Reversal ticks over command ticks.
    pub reversal_share: Option<f64>,
    /// `command_variation` per metre of ground-truth path, 1/m.
    pub command_variation_per_metre: Option<f64>,
}

impl ControlMetrics {
    /// The metrics of `counters` over a path of `path_length_m`.
    pub fn new(counters: ControlCounters, path_length_m: f64) -> Self {
        let share =
            |n: u64| (counters.command_ticks > 0).then(|| n as f64 / counters.command_ticks as f64);
        Self {
            counters,
            safety_share: share(counters.safety_scaled + counters.safety_stopped),
            reversal_share: share(counters.command_reversals),
            command_variation_per_metre: (path_length_m > 0.0)
                .then(|| counters.command_variation / path_length_m),
        }
    }
}

/// Reads `control_counters.json` from `dir`: `Ok(None)` when there is none (a run from before the
/// counters, or whose control node wrote none).
pub fn read_control_counters(dir: &Path) -> Result<Option<ControlCounters>, String> {
    crate::optional_json::read_optional_json(&dir.join(CONTROL_COUNTERS_JSON))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shares_and_per_metre_values_follow_the_counters() {
        let c = ControlCounters {
            safety_scaled: 30,
            safety_stopped: 10,
            command_ticks: 1000,
            command_reversals: 5,
            command_variation: 12.5,
            encoder_outliers: 0,
        };
        let m = ControlMetrics::new(c, 25.0);
        assert_eq!(m.safety_share, Some(0.04));
        assert_eq!(m.reversal_share, Some(0.005));
        assert_eq!(m.command_variation_per_metre, Some(0.5));
        let still = ControlMetrics::new(
            ControlCounters {
                command_ticks: 0,
                ..c
            },
            0.0,
        );
        assert_eq!(
            (still.safety_share, still.command_variation_per_metre),
            (None, None)
        );
    }

    #[test]
    fn the_file_is_read_when_present_and_none_when_absent() {
        let dir = std::env::temp_dir().join(format!("swivel-control-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let _ = std::fs::remove_file(dir.join(CONTROL_COUNTERS_JSON));
        assert_eq!(read_control_counters(&dir), Ok(None));
        std::fs::write(
            dir.join(CONTROL_COUNTERS_JSON),
            r#"{"safety_scaled": 3, "safety_stopped": 1, "command_ticks": 50,
                "command_reversals": 2, "command_variation": 0.75}"#,
        )
        .unwrap();
        let c = read_control_counters(&dir).unwrap().unwrap();
        assert_eq!(
            (c.safety_scaled, c.safety_stopped, c.command_ticks),
            (3, 1, 50)
        );
        assert_eq!((c.command_reversals, c.command_variation), (2, 0.75));
        std::fs::write(dir.join(CONTROL_COUNTERS_JSON), "{}").unwrap();
        assert!(read_control_counters(&dir).is_err());
        std::fs::remove_dir_all(&dir).ok();
    }
}
