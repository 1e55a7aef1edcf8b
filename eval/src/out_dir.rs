//! What a run directory holds: the names of the files a run writes, and making a directory ready
//! for a new run, refusing one that already holds a run's files unless told to clear them.
//!
//! A run written over an old one would leave the old run's files that the new one does not write
//! (a restarted process's `control.1.mcap`, a route's `route.toml`) beside the new ones, and a
//! replay or an evaluation would mix the two (issue 18 item 6). Files that are not a run's (a
//! sweep's `trial.json` and `explore.log`, a user's notes) are left alone: nothing reads them as
//! part of the run.

use std::io;
use std::path::{Path, PathBuf};

use thiserror::Error;

/// Files every kind of run may write, by exact name.
const NAMES: &[&str] = &[
    "config.toml",
    "route.toml",
    "events.log",
    "processes.json",
    "summary.json",
    "metrics.json",
    "control.json",
    "control_counters.json",
    "latency.json",
    "ground_truth.tum",
    "slam.tum",
    "truth.csv",
    "series.csv",
    "loops.csv",
    "edges.csv",
    "estimator_consistency.json",
    "plans.csv",
    "map_samples.csv",
    "map.pgm",
    "map.png",
    "map.yaml",
    "entropy_vs_path.svg",
    "entropy_vs_time.svg",
    "explored_vs_time.svg",
    "foxglove.mcap",
];

/// Files each incarnation of a process writes: `STEM.EXT` for the first, `STEM.K.EXT` after
/// the K-th restart (`publishers::recorder::incarnation_file`).
const PER_INCARNATION: &[(&str, &str)] = &[
    ("control", "mcap"),
    ("sim", "mcap"),
    ("planner", "mcap"),
    ("command_latency", "csv"),
];

/// Whether `name` is the name of a file a run writes into its directory.
pub fn is_run_file(name: &str) -> bool {
    if NAMES.contains(&name) {
        return true;
    }
    // rt-core's latency histograms: control-<what>.hgrm.
    if name.starts_with("control-") && name.ends_with(".hgrm") {
        return true;
    }
    PER_INCARNATION.iter().any(|(stem, ext)| {
        let Some(rest) = name
            .strip_prefix(stem)
            .and_then(|r| r.strip_suffix(ext))
            .and_then(|r| r.strip_suffix('.'))
        else {
            return false;
        };
        rest.is_empty()
            || rest
                .strip_prefix('.')
                .is_some_and(|k| !k.is_empty() && k.bytes().all(|b| b.is_ascii_digit()))
    })
}

/// Why a directory cannot take a new run.
#[derive(Debug, Error)]
pub enum OutDirError {
    #[error(
        "{}: holds a run's files ({first}{}): give another --out, or --force to clear them",
        dir.display(),
        more_text(*more)
    )]
    HoldsRun {
        dir: PathBuf,
        first: String,
        more: usize,
    },
    #[error("{}: not a directory", .0.display())]
    NotADirectory(PathBuf),
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: io::Error,
    },
}

fn more_text(more: usize) -> String {
    match more {
        0 => String::new(),
        n => format!(" and {n} more"),
    }
}

/// Makes the existing directory `dir` ready for a new run: refuses it if it holds any file a run
/// writes ([`is_run_file`]), or with `force` removes those entries first (a symlink among them is
/// removed itself, never followed). Returns how many it removed.
pub fn prepare_out_dir(dir: &Path, force: bool) -> Result<usize, OutDirError> {
    let io_at = |path: &Path| {
        let path = path.to_path_buf();
        move |source| OutDirError::Io { path, source }
    };
    // `dir` itself may be a link to a directory: that is the user's choice of place.
    if !std::fs::metadata(dir).map_err(io_at(dir))?.is_dir() {
        return Err(OutDirError::NotADirectory(dir.to_path_buf()));
    }
    let mut found: Vec<String> = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(io_at(dir))? {
        let entry = entry.map_err(io_at(dir))?;
        if let Some(name) = entry.file_name().to_str()
            && is_run_file(name)
        {
            found.push(name.to_owned());
        }
    }
    // Sorted so the message names the same file on every machine.
    found.sort();
    if found.is_empty() {
        return Ok(0);
    }
    if !force {
        return Err(OutDirError::HoldsRun {
            dir: dir.to_path_buf(),
            first: found[0].clone(),
            more: found.len() - 1,
        });
    }
    for name in &found {
        let path = dir.join(name);
        let metadata = std::fs::symlink_metadata(&path).map_err(io_at(&path))?;
        if metadata.is_dir() {
            std::fs::remove_dir_all(&path).map_err(io_at(&path))?;
        } else {
            std::fs::remove_file(&path).map_err(io_at(&path))?;
        }
    }
    Ok(found.len())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_runs_names_are_run_files_and_others_are_not() {
        for name in [
            "control.mcap",
            "control.1.mcap",
            "control.12.mcap",
            "sim.3.mcap",
            "planner.mcap",
            "command_latency.2.csv",
            "control-tick.hgrm",
            "processes.json",
            "route.toml",
        ] {
            assert!(is_run_file(name), "{name}");
        }
        for name in [
            "trial.json",
            "explore.log",
            "notes.txt",
            "control.x.mcap",
            "control..mcap",
            "control.1.csv",
            "controlmcap",
            "simulator.mcap",
            "tick.hgrm",
        ] {
            assert!(!is_run_file(name), "{name}");
        }
    }

    fn temp_dir(label: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("swivel-out-dir-{label}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn a_directory_with_a_run_is_refused_and_cleared_only_of_the_run_under_force() {
        let dir = temp_dir("force");
        assert_eq!(prepare_out_dir(&dir, false).unwrap(), 0, "empty is fine");
        std::fs::write(dir.join("trial.json"), "{}").unwrap();
        assert_eq!(prepare_out_dir(&dir, false).unwrap(), 0, "not a run's file");
        std::fs::write(dir.join("control.mcap"), "old").unwrap();
        std::fs::write(dir.join("control.1.mcap"), "old").unwrap();
        // A link planted where a run writes, pointing outside: removed, its target untouched.
        let outside = temp_dir("force-outside").join("precious");
        std::fs::write(&outside, "keep").unwrap();
        std::os::unix::fs::symlink(&outside, dir.join("events.log")).unwrap();
        let e = prepare_out_dir(&dir, false).unwrap_err().to_string();
        assert!(
            e.contains("holds a run's files (control.1.mcap and 2 more)"),
            "{e}"
        );
        assert_eq!(prepare_out_dir(&dir, true).unwrap(), 3);
        let mut left: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        left.sort();
        assert_eq!(left, ["trial.json"]);
        assert_eq!(std::fs::read_to_string(&outside).unwrap(), "keep");
        std::fs::remove_dir_all(&dir).ok();
        std::fs::remove_dir_all(outside.parent().unwrap()).ok();
    }

    #[test]
    fn a_file_is_not_a_run_directory() {
        let dir = temp_dir("file");
        let file = dir.join("f");
        std::fs::write(&file, "").unwrap();
        assert!(matches!(
            prepare_out_dir(&file, false),
            Err(OutDirError::NotADirectory(_))
        ));
        std::fs::remove_dir_all(&dir).ok();
    }
}
