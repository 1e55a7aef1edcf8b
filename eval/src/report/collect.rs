//! Finding a sweep's trials on disk: every directory holding `trial.json` under the given
//! directories, loaded with its `metrics.json` and `series.csv` once the trial is complete.
//!
//! The walk is deterministic: directories are visited depth first in the byte order of their
//! names, symbolic links to directories are followed, and a directory reached twice (through a
//! link) is read once. A trial directory is not searched further. Sharded sweeps can be given as
//! several directories: a trial (world, scenario, index) found twice is kept once if both copies
//! have the same metrics, and is an error naming both directories otherwise.

use std::cmp::Ordering;
use std::collections::{BTreeMap, BTreeSet};
use std::fs::File;
use std::io::BufReader;
use std::path::{Path, PathBuf};

use super::ReportError;
use crate::bucket::{Bucket, read_series_csv};
use crate::metrics::RunMetrics;
use crate::trial::{COMPLETE_FILE, TRIAL_FILE, TrialSpec};

/// A complete trial's metrics file.
pub const METRICS_FILE: &str = "metrics.json";
/// A complete trial's 2 s buckets.
pub const SERIES_FILE: &str = "series.csv";

/// The paper's scenarios in the order of its tables; others sort after them by name.
pub const SCENARIO_ORDER: [&str; 8] = ["a", "a_nc", "hh", "hh_nc", "oc", "oc_nc", "y0", "y0_nc"];

/// One complete trial.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialRecord {
    pub spec: TrialSpec,
    pub metrics: RunMetrics,
    /// The rows of `series.csv`.
    pub series: Vec<Bucket>,
    /// The directory it was read from (the first one, for a trial found twice).
    pub dir: PathBuf,
}

/// Every trial found.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Collected {
    /// Complete trials, sorted by world, scenario ([`scenario_cmp`]) and trial index.
    pub records: Vec<TrialRecord>,
    /// Trials (distinct world, scenario, index) with `trial.json` but no `summary.json` in any
    /// of the directories: not finished, left out of every table.
    pub incomplete: usize,
}

impl Collected {
    /// The worlds of the complete trials, in byte order of their labels.
    pub fn worlds(&self) -> Vec<&str> {
        let mut worlds: Vec<&str> = self.records.iter().map(|r| r.spec.world.as_str()).collect();
        worlds.dedup();
        worlds
    }

    /// The scenarios of `world`'s complete trials, in [`scenario_cmp`] order.
    pub fn scenarios(&self, world: &str) -> Vec<&str> {
        let mut scenarios: Vec<&str> = self
            .records
            .iter()
            .filter(|r| r.spec.world == world)
            .map(|r| r.spec.scenario.as_str())
            .collect();
        scenarios.dedup();
        scenarios
    }

    /// `world`'s complete trials, in order.
    pub fn of_world<'a>(&'a self, world: &'a str) -> impl Iterator<Item = &'a TrialRecord> + 'a {
        self.records.iter().filter(move |r| r.spec.world == world)
    }

    /// The complete trials of one scenario of one world, in trial order.
    pub fn of<'a>(
        &'a self,
        world: &'a str,
        scenario: &'a str,
    ) -> impl Iterator<Item = &'a TrialRecord> + 'a {
        self.of_world(world)
            .filter(move |r| r.spec.scenario == scenario)
    }
}

/// Orders scenario names as the paper's tables do ([`SCENARIO_ORDER`]), unknown ones after them
/// in byte order.
pub fn scenario_cmp(a: &str, b: &str) -> Ordering {
    let rank = |s: &str| {
        SCENARIO_ORDER
            .iter()
            .position(|k| *k == s)
            .unwrap_or(SCENARIO_ORDER.len())
    };
    rank(a).cmp(&rank(b)).then_with(|| a.cmp(b))
}

fn record_cmp(a: &TrialRecord, b: &TrialRecord) -> Ordering {
    a.spec
        .world
        .cmp(&b.spec.world)
        .then_with(|| scenario_cmp(&a.spec.scenario, &b.spec.scenario))
        .then_with(|| a.spec.trial.cmp(&b.spec.trial))
}

/// Collects the trials under `dirs` (each searched recursively, in the order given).
pub fn collect(dirs: &[PathBuf]) -> Result<Collected, ReportError> {
    let mut trial_dirs = Vec::new();
    let mut visited = BTreeSet::new();
    for dir in dirs {
        find_trial_dirs(dir, &mut visited, &mut trial_dirs)?;
    }

    type Key = (String, String, u32);
    let mut complete: BTreeMap<Key, TrialRecord> = BTreeMap::new();
    let mut unfinished: BTreeSet<Key> = BTreeSet::new();
    for dir in trial_dirs {
        let spec_path = dir.join(TRIAL_FILE);
        let spec = TrialSpec::from_json(&read_text(&spec_path)?)
            .map_err(|e| ReportError::file(&spec_path, e))?;
        let key = (spec.world.clone(), spec.scenario.clone(), spec.trial);
        if !dir.join(COMPLETE_FILE).exists() {
            unfinished.insert(key);
            continue;
        }
        let record = load_complete(spec, dir)?;
        match complete.get(&key) {
            Some(first) if first.metrics == record.metrics => {}
            Some(first) => {
                return Err(ReportError::Conflict {
                    world: key.0,
                    scenario: key.1,
                    trial: key.2,
                    first: first.dir.clone(),
                    second: record.dir,
                });
            }
            None => {
                complete.insert(key, record);
            }
        }
    }
    let incomplete = unfinished
        .iter()
        .filter(|k| !complete.contains_key(*k))
        .count();
    let mut records: Vec<TrialRecord> = complete.into_values().collect();
    records.sort_by(record_cmp);
    Ok(Collected {
        records,
        incomplete,
    })
}

/// A complete trial's metrics and series.
fn load_complete(spec: TrialSpec, dir: PathBuf) -> Result<TrialRecord, ReportError> {
    let metrics_path = dir.join(METRICS_FILE);
    let metrics = RunMetrics::from_json(&read_text(&metrics_path)?)
        .map_err(|e| ReportError::file(&metrics_path, e))?;
    let series_path = dir.join(SERIES_FILE);
    let file = File::open(&series_path).map_err(|e| ReportError::file(&series_path, e))?;
    let series =
        read_series_csv(BufReader::new(file)).map_err(|e| ReportError::file(&series_path, e))?;
    Ok(TrialRecord {
        spec,
        metrics,
        series,
        dir,
    })
}

fn read_text(path: &Path) -> Result<String, ReportError> {
    std::fs::read_to_string(path).map_err(|e| ReportError::file(path, e))
}

/// Appends the trial directories under `root` (itself included) to `out`, depth first in name
/// order, with an explicit stack so that no depth of tree can overflow the call stack.
fn find_trial_dirs(
    root: &Path,
    visited: &mut BTreeSet<PathBuf>,
    out: &mut Vec<PathBuf>,
) -> Result<(), ReportError> {
    let mut stack = vec![root.to_path_buf()];
    while let Some(dir) = stack.pop() {
        let canonical = dir.canonicalize().map_err(|e| ReportError::file(&dir, e))?;
        if !visited.insert(canonical) {
            continue;
        }
        if dir.join(TRIAL_FILE).is_file() {
            out.push(dir);
            continue;
        }
        let entries = std::fs::read_dir(&dir).map_err(|e| ReportError::file(&dir, e))?;
        let mut children = Vec::new();
        for entry in entries {
            let entry = entry.map_err(|e| ReportError::file(&dir, e))?;
            let path = entry.path();
            // `is_dir` follows links; a dangling link is not a directory.
            if path.is_dir() {
                children.push((entry.file_name(), path));
            }
        }
        children.sort();
        // Reversed onto the stack, so the first name is visited first.
        stack.extend(children.into_iter().rev().map(|(_, p)| p));
    }
    Ok(())
}
