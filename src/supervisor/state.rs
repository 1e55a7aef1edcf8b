//! What the supervisor tells the outside while a run goes: `processes.json` (rewritten atomically on
//! every change, so a reader never sees half a file) and `events.log` (one line per event).

use std::fs::File;
use std::io::{BufRead, BufReader, Read, Write};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::Instant;

use serde::Serialize;

/// Appends one line to `events.log`. A full disk (or a poisoned lock) must not stop the
/// supervision of a run: the line is lost, not the run.
fn append(events: &Mutex<File>, line: &str) {
    if let Ok(mut f) = events.lock() {
        let _ = writeln!(f, "{line}");
        let _ = f.flush();
    }
}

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
    /// Shared with the threads that copy the children's stderr into it.
    events: Arc<Mutex<File>>,
    started: Instant,
}

impl RunLog {
    pub fn create(dir: &Path, started: Instant) -> std::io::Result<Self> {
        Ok(Self {
            dir: dir.to_path_buf(),
            events: Arc::new(Mutex::new(model::regular_file::create_regular(
                dir.join("events.log"),
            )?)),
            started,
        })
    }

    /// Copies each line a child writes on `stderr` to the supervisor's stderr and into
    /// `events.log` under `process`, on a thread of its own that ends when the child closes it: the
    /// children say what they recover (a member rejoining the lockstep barrier, a fresh estimate
    /// after a restart), and that belongs in the run's log.
    pub fn pump(&self, process: &'static str, stderr: impl Read + Send + 'static) {
        let (events, started) = (Arc::clone(&self.events), self.started);
        let spawned = std::thread::Builder::new()
            .name(format!("log-{process}"))
            .spawn(move || {
                for line in BufReader::new(stderr).lines() {
                    let Ok(line) = line else { break };
                    let _ = writeln!(std::io::stderr().lock(), "{line}");
                    let stamped =
                        format!("{:9.3} {process}| {line}", started.elapsed().as_secs_f64());
                    append(&events, &stamped);
                }
            });
        if spawned.is_err() {
            append(
                &self.events,
                &format!("{:9.3} {process}: cannot copy its stderr", self.elapsed_s()),
            );
        }
    }

    /// Seconds since the supervisor started.
    pub fn elapsed_s(&self) -> f64 {
        self.started.elapsed().as_secs_f64()
    }

    /// Appends `time process: what` to `events.log` (and says it on stderr).
    pub fn event(&mut self, process: &str, what: &str) {
        let line = format!("{:9.3} {process}: {what}", self.elapsed_s());
        append(&self.events, &line);
    }

    /// Rewrites `processes.json` through a temporary file and a rename.
    pub fn write_processes(&self, file: &ProcessesFile<'_>) -> std::io::Result<()> {
        let tmp = self.dir.join(".processes.json.tmp");
        let text = serde_json::to_string_pretty(file).map_err(std::io::Error::other)?;
        model::regular_file::write_regular(&tmp, text + "\n")?;
        std::fs::rename(&tmp, self.dir.join("processes.json"))
    }
}
