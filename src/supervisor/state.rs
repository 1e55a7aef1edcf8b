//! What the supervisor tells the outside while a run goes: `processes.json` (rewritten atomically on
//! every change, so a reader never sees half a file) and `events.log` (one line per event).

use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::Serialize;

/// One child as `processes.json` lists it.
#[derive(Debug, Clone, Serialize)]
pub struct ChildState {
    pub name: &'static str,
    /// Pid of the running incarnation (or the last one).
    pub pid: Option<u32>,
    /// When the current incarnation started, s since the supervisor started.
    pub started_s: Option<f64>,
    pub running: bool,
    pub restarts: u32,
    /// How the last incarnation ended: `code N` or `signal N`.
    pub last_exit: Option<String>,
    /// Why each restart happened, oldest first.
    pub restart_reasons: Vec<String>,
}

/// `processes.json`.
#[derive(Debug, Serialize)]
pub struct ProcessesFile<'a> {
    pub run_id: &'a str,
    pub supervisor_pid: u32,
    /// `None` while running.
    pub completed: Option<bool>,
    pub children: &'a [ChildState],
}

/// The run directory's `processes.json` and `events.log`.
pub struct RunLog {
    dir: PathBuf,
    events: File,
    started: Instant,
}

impl RunLog {
    pub fn create(dir: &Path, started: Instant) -> std::io::Result<Self> {
        Ok(Self {
            dir: dir.to_path_buf(),
            events: File::create(dir.join("events.log"))?,
            started,
        })
    }

    /// Seconds since the supervisor started.
    pub fn elapsed_s(&self) -> f64 {
        self.started.elapsed().as_secs_f64()
    }

    /// Appends `time process: what` to `events.log` (and says it on stderr).
    pub fn event(&mut self, process: &str, what: &str) {
        let line = format!("{:9.3} {process}: {what}", self.elapsed_s());
        // A full disk must not stop the supervision of a run: the line is lost, not the run.
        let _ = writeln!(self.events, "{line}");
        let _ = self.events.flush();
    }

    /// Rewrites `processes.json` through a temporary file and a rename.
    pub fn write_processes(&self, file: &ProcessesFile<'_>) -> std::io::Result<()> {
        let tmp = self.dir.join(".processes.json.tmp");
        let text = serde_json::to_string_pretty(file).map_err(std::io::Error::other)?;
        std::fs::write(&tmp, text + "\n")?;
        std::fs::rename(&tmp, self.dir.join("processes.json"))
    }
}
