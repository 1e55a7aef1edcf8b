//! The supervisor of `swivel run`: starts the run's processes, restarts one that fails with a
//! bounded exponential backoff (it resumes from the run directory as incarnation K), ends the run
//! when the time master (sim-bridge) exits 0, stops everything on SIGINT/SIGTERM, and removes the
//! run's shared memory afterwards.

mod state;

use std::os::unix::process::{CommandExt, ExitStatusExt};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

use publishers::transport::RunId;
use publishers::transport::run_files::{remove_run_files, remove_stale_runs, restrict_run_files};

pub use state::ChildState;
use state::{ProcessesFile, RunLog};

/// Restarts allowed per child before the run is given up.
pub const MAX_RESTARTS: u32 = 5;
const BACKOFF_MAX: Duration = Duration::from_secs(2);
/// How long children get between SIGTERM and SIGKILL.
const STOP_GRACE: Duration = Duration::from_secs(5);
/// How often children are looked at.
const POLL: Duration = Duration::from_millis(20);

/// One process of the run: its binary and its arguments for an incarnation.
pub struct ChildSpec {
    pub name: &'static str,
    pub program: PathBuf,
    /// The arguments of incarnation K (the K-th restart).
    pub args: Box<dyn Fn(u32) -> Vec<String>>,
    /// The run completes when this one exits 0.
    pub time_master: bool,
}

/// How a run ended.
#[derive(Debug)]
pub struct Outcome {
    /// The time master exited 0.
    pub completed: bool,
    /// 0 completed, 1 a child failed beyond its restarts, 2 a child refused its input, 130
    /// interrupted.
    pub exit_code: u8,
    pub children: Vec<ChildState>,
    pub wall_s: f64,
}

struct Running {
    spec: ChildSpec,
    state: ChildState,
    child: Option<Child>,
    restart_at: Option<Instant>,
}

fn describe(status: ExitStatus) -> String {
    match (status.code(), status.signal()) {
        (Some(code), _) => format!("code {code}"),
        (None, Some(signal)) => format!("signal {signal}"),
        _ => "unknown status".to_owned(),
    }
}

fn backoff(first: Duration, restart: u32) -> Duration {
    first.saturating_mul(1 << restart.min(10)).min(BACKOFF_MAX)
}

/// `program args…` as a shell would take it (arguments with spaces or quotes single-quoted), for
/// `events.log`: what was started, to be run by hand (as on the robot).
fn command_line(program: &Path, args: &[String]) -> String {
    let name = program.file_name().unwrap_or(program.as_os_str());
    let mut line = name.to_string_lossy().into_owned();
    for a in args {
        line.push(' ');
        if !a.is_empty()
            && a.chars()
                .all(|c| c.is_ascii_alphanumeric() || "-_./,:=+@%".contains(c))
        {
            line.push_str(a);
        } else {
            line.push('\'');
            line.push_str(&a.replace('\'', "'\\''"));
            line.push('\'');
        }
    }
    line
}

fn spawn(spec: &ChildSpec, args: &[String]) -> std::io::Result<Child> {
    let mut command = Command::new(&spec.program);
    command
        .args(args)
        .stdin(Stdio::null())
        // stdout is the supervisor's --json; children's one-liners go to stderr, which the
        // supervisor copies into events.log.
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    // SAFETY: umask and prctl are async-signal-safe and touch only the child's own state.
    // Everything a child creates (recordings, reports, shared memory) is then the owner's only.
    unsafe {
        command.pre_exec(|| {
            libc::umask(0o077);
            // If the supervisor itself dies (kill -9), its children stop too instead of running
            // on unsupervised (a real-time rt-core has no end of its own).
            libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGTERM);
            Ok(())
        });
    }
    command.spawn()
}

/// Runs `children` for run `run` in `dir` until the time master completes, a child fails beyond
/// [`MAX_RESTARTS`], or a signal. The run directory must exist.
/// `first_backoff` is the delay before a child's first restart (doubling per restart, at most
/// [`BACKOFF_MAX`]).
pub fn supervise(
    run: &RunId,
    dir: &Path,
    children: Vec<ChildSpec>,
    first_backoff: Duration,
) -> Result<Outcome, String> {
    let started = Instant::now();
    let mut log = RunLog::create(dir, started)
        .map_err(|e| format!("cannot create {}: {e}", dir.join("events.log").display()))?;
    publishers::process::install_stop_handlers()?;
    match remove_stale_runs() {
        Ok(n) => log.event(
            "supervisor",
            &format!("cleaned {n} shm files of stale runs"),
        ),
        Err(e) => log.event("supervisor", &format!("stale-run cleanup failed: {e}")),
    }
    let mut running: Vec<Running> = children
        .into_iter()
        .map(|spec| Running {
            state: ChildState {
                name: spec.name,
                pid: None,
                started_s: None,
                running: false,
                restarts: 0,
                last_exit: None,
                restart_reasons: Vec::new(),
            },
            spec,
            child: None,
            restart_at: Some(started),
        })
        .collect();

    let mut completed = None;
    let exit_code = loop {
        let mut changed = false;
        if publishers::process::stop_requested() {
            log.event("supervisor", "interrupted: stopping");
            break 130;
        }
        let mut verdict = None;
        for r in &mut running {
            if r.restart_at.is_some_and(|at| Instant::now() >= at) {
                r.restart_at = None;
                let args = (r.spec.args)(r.state.restarts);
                match spawn(&r.spec, &args) {
                    Ok(mut child) => {
                        if let Some(stderr) = child.stderr.take() {
                            log.pump(r.spec.name, stderr);
                        }
                        r.state.pid = Some(child.id());
                        r.state.started_s = Some(log.elapsed_s());
                        r.state.running = true;
                        log.event(
                            r.spec.name,
                            &format!(
                                "started pid {} (incarnation {}): {}",
                                child.id(),
                                r.state.restarts,
                                command_line(&r.spec.program, &args)
                            ),
                        );
                        r.child = Some(child);
                    }
                    Err(e) => {
                        log.event(r.spec.name, &format!("cannot start: {e}"));
                        verdict = Some(1);
                    }
                }
                changed = true;
            }
            let Some(child) = r.child.as_mut() else {
                continue;
            };
            let Ok(Some(status)) = child.try_wait() else {
                continue;
            };
            r.child = None;
            r.state.running = false;
            r.state.last_exit = Some(describe(status));
            changed = true;
            log.event(r.spec.name, &format!("exited {}", describe(status)));
            if status.success() {
                if r.spec.time_master {
                    completed = Some(true);
                    verdict = Some(0);
                }
                // A member exits 0 by itself at the master's end of run.
            } else if status.code() == Some(2) {
                // Bad input does not get better by retrying.
                log.event(r.spec.name, "refused its input: stopping");
                verdict = Some(2);
            } else if r.state.restarts >= MAX_RESTARTS {
                log.event(
                    r.spec.name,
                    &format!("gave up after {MAX_RESTARTS} restarts"),
                );
                verdict = Some(1);
            } else {
                let delay = backoff(first_backoff, r.state.restarts);
                r.state.restarts += 1;
                r.state
                    .restart_reasons
                    .push(format!("exited {}", describe(status)));
                log.event(
                    r.spec.name,
                    &format!(
                        "restarting after {} ms (restart {})",
                        delay.as_millis(),
                        r.state.restarts
                    ),
                );
                r.restart_at = Some(Instant::now() + delay);
            }
        }
        if changed {
            // Children create their shared memory while starting: tighten what they made.
            let _ = restrict_run_files(run);
            write(&log, run, None, &running);
        }
        if let Some(code) = verdict {
            break code;
        }
        std::thread::sleep(POLL);
    };

    stop_all(&mut log, &mut running);
    match remove_run_files(run) {
        Ok(n) => log.event("supervisor", &format!("cleaned {n} shm files")),
        Err(e) => log.event("supervisor", &format!("shm cleanup failed: {e}")),
    }
    let completed = completed.unwrap_or(false);
    write(&log, run, Some(completed), &running);
    Ok(Outcome {
        completed,
        exit_code,
        children: running.into_iter().map(|r| r.state).collect(),
        wall_s: log.elapsed_s(),
    })
}

fn write(log: &RunLog, run: &RunId, completed: Option<bool>, running: &[Running]) {
    let children: Vec<ChildState> = running.iter().map(|r| r.state.clone()).collect();
    let file = ProcessesFile {
        run_id: run.as_str(),
        supervisor_pid: std::process::id(),
        completed,
        children: &children,
    };
    if let Err(e) = log.write_processes(&file) {
        crate::cli::say(&format!("swivel run: cannot write processes.json: {e}"));
    }
}

/// SIGTERM to every live child, up to [`STOP_GRACE`] for them to exit, SIGKILL to the rest.
fn stop_all(log: &mut RunLog, running: &mut [Running]) {
    for r in running.iter_mut() {
        r.restart_at = None;
        if let Some(child) = &r.child {
            log.event(r.spec.name, &format!("stopping pid {}", child.id()));
            // SAFETY: kill with a pid of our own child that has not been reaped yet.
            unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGTERM) };
        }
    }
    let deadline = Instant::now() + STOP_GRACE;
    loop {
        let mut left = 0;
        for r in running.iter_mut() {
            let Some(child) = r.child.as_mut() else {
                continue;
            };
            match child.try_wait() {
                Ok(Some(status)) => {
                    log.event(r.spec.name, &format!("exited {}", describe(status)));
                    r.state.last_exit = Some(describe(status));
                    r.state.running = false;
                    r.child = None;
                }
                _ => left += 1,
            }
        }
        if left == 0 {
            return;
        }
        if Instant::now() >= deadline {
            break;
        }
        std::thread::sleep(POLL);
    }
    for r in running.iter_mut() {
        if let Some(mut child) = r.child.take() {
            log.event(
                r.spec.name,
                &format!("killing pid {} (SIGKILL)", child.id()),
            );
            let _ = child.kill();
            if let Ok(status) = child.wait() {
                r.state.last_exit = Some(describe(status));
            }
            r.state.running = false;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A child that runs `script` in `sh`, on every incarnation.
    fn shell(name: &'static str, script: &'static str, time_master: bool) -> ChildSpec {
        ChildSpec {
            name,
            program: PathBuf::from("/bin/sh"),
            args: Box::new(move |_| vec!["-c".to_owned(), script.to_owned()]),
            time_master,
        }
    }

    /// Supervises `children` in a fresh directory with a 10 ms first backoff; returns the outcome
    /// and `events.log`.
    fn supervise_in(label: &str, children: Vec<ChildSpec>) -> (Outcome, String) {
        let dir =
            std::env::temp_dir().join(format!("swivel-supervisor-{label}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let run = RunId::unique(label).unwrap();
        let outcome = supervise(&run, &dir, children, Duration::from_millis(10)).unwrap();
        let log = std::fs::read_to_string(dir.join("events.log")).unwrap();
        let _ = std::fs::remove_dir_all(&dir);
        (outcome, log)
    }

    #[test]
    fn the_backoff_doubles_per_restart_up_to_its_cap() {
        let first = Duration::from_millis(100);
        let delays: Vec<u128> = (0..7).map(|k| backoff(first, k).as_millis()).collect();
        assert_eq!(delays, [100, 200, 400, 800, 1600, 2000, 2000]);
        // No overflow for absurd restart counts.
        assert_eq!(backoff(first, u32::MAX), BACKOFF_MAX);
    }

    #[test]
    fn a_child_that_keeps_failing_is_restarted_five_times_then_the_run_exits_1() {
        let (outcome, log) = supervise_in(
            "gives-up",
            vec![
                shell("flaky", "exit 1", false),
                shell("master", "sleep 30", true),
            ],
        );
        assert_eq!(outcome.exit_code, 1);
        assert!(!outcome.completed);
        let flaky = &outcome.children[0];
        assert_eq!(flaky.restarts, MAX_RESTARTS);
        assert_eq!(flaky.restart_reasons.len(), MAX_RESTARTS as usize);
        assert!(log.contains("gave up after 5 restarts"), "{log}");
        for (k, ms) in [(1, 10), (2, 20), (3, 40), (4, 80), (5, 160)] {
            let line = format!("restarting after {ms} ms (restart {k})");
            assert!(log.contains(&line), "no '{line}' in:\n{log}");
        }
        // The master was stopped, not left running: the run took far less than its 30 s sleep.
        assert!(!outcome.children[1].running);
        assert!(outcome.wall_s < 25.0, "{}", outcome.wall_s);
    }

    #[test]
    fn a_child_refusing_its_input_stops_the_run_with_exit_2_and_no_restart() {
        let (outcome, log) = supervise_in(
            "refuses",
            vec![
                shell("strict", "exit 2", false),
                shell("master", "sleep 30", true),
            ],
        );
        assert_eq!(outcome.exit_code, 2);
        assert_eq!(outcome.children[0].restarts, 0);
        assert!(log.contains("refused its input: stopping"), "{log}");
        assert!(!outcome.children[1].running);
    }

    #[test]
    fn the_time_master_exiting_0_completes_the_run_and_stops_the_others() {
        let (outcome, log) = supervise_in(
            "completes",
            vec![
                shell("member", "sleep 30", false),
                shell("master", "sleep 0.2", true),
            ],
        );
        assert_eq!(outcome.exit_code, 0);
        assert!(outcome.completed);
        assert!(log.contains("stopping pid"), "{log}");
        assert!(!outcome.children[0].running);
    }

    #[test]
    fn a_command_line_quotes_what_a_shell_would_split() {
        let args = ["--out", "runs/a b", "--start", "-1.5,2,0", "it's", ""].map(String::from);
        assert_eq!(
            command_line(Path::new("/x/target/release/rt-core"), &args),
            "rt-core --out 'runs/a b' --start -1.5,2,0 'it'\\''s' ''"
        );
    }
}
