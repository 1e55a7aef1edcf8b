//! Reads a recorded run's simulator recordings (`sim.mcap`, then each restarted incarnation's
//! `sim.K.mcap`, in order) into one [`Schedule`], keeping the readable prefix of a damaged file
//! and saying where it stopped.

use std::fmt;
use std::path::{Path, PathBuf};

use publishers::recorder::{Recording, RecordingEnd, RecordingError, incarnation_file};
use thiserror::Error;

use super::schedule::{Schedule, ScheduleError};

/// The recordings' file stem in a run directory.
pub const STEM: &str = "sim";
/// Incarnations looked for: far more restarts than a supervisor allows.
const MAX_INCARNATIONS: u32 = 100;

/// Why a run directory cannot be played.
#[derive(Debug, Error)]
pub enum SourceError {
    #[error("{}: no simulator recording (sim.mcap) in this run directory", path.display())]
    NoRecording { path: PathBuf },
    #[error(transparent)]
    Read(#[from] RecordingError),
    #[error("{}: {source}", dir.display())]
    Schedule {
        dir: PathBuf,
        #[source]
        source: ScheduleError,
    },
}

/// A recording file that does not end as the writer ends one.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Damage {
    pub path: PathBuf,
    pub end: RecordingEnd,
    /// Messages read before the damage.
    pub messages: usize,
}

impl fmt::Display for Damage {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let what = match &self.end {
            RecordingEnd::Complete => "is complete".to_owned(),
            RecordingEnd::Truncated { at_byte } => {
                format!("is cut short at byte {at_byte} (a killed process leaves that)")
            }
            RecordingEnd::Corrupt { at_byte, reason } => {
                format!("is damaged at byte {at_byte} ({reason})")
            }
        };
        write!(
            f,
            "{} {what}: playing the {} messages before it",
            self.path.display(),
            self.messages
        )
    }
}

/// A recorded run, ready to play.
#[derive(Debug)]
pub struct RecordedRun {
    pub schedule: Schedule,
    /// The recordings read, in order.
    pub files: Vec<PathBuf>,
    /// The files that did not end cleanly.
    pub damage: Vec<Damage>,
}

/// Reads the simulator recordings of the run directory `dir`.
pub fn load_recorded_run(dir: &Path) -> Result<RecordedRun, SourceError> {
    let first = incarnation_file(dir, STEM, 0);
    if !first.is_file() {
        return Err(SourceError::NoRecording { path: first });
    }
    let files: Vec<PathBuf> = (0..MAX_INCARNATIONS)
        .map(|k| incarnation_file(dir, STEM, k))
        .filter(|p| p.is_file())
        .collect();
    let mut messages = Vec::new();
    let mut damage = Vec::new();
    for path in &files {
        let recording = Recording::open(path)?;
        if recording.end != RecordingEnd::Complete {
            damage.push(Damage {
                path: path.clone(),
                end: recording.end,
                messages: recording.messages.len(),
            });
        }
        messages.extend(recording.messages);
    }
    let schedule = Schedule::new(messages).map_err(|source| SourceError::Schedule {
        dir: dir.to_path_buf(),
        source,
    })?;
    Ok(RecordedRun {
        schedule,
        files,
        damage,
    })
}
