//! Helpers for tests that start `swivel run` with the real binaries: finding (or building) them,
//! reading `processes.json`, signalling children, and listing a run's shared-memory files.
#![allow(dead_code)] // each test file uses a part

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// Generous bound for waits on processes (not a timing assertion: only a hang fails it).
pub const PATIENCE: Duration = Duration::from_secs(120);

/// `target/<profile>/`, where cargo puts every workspace binary.
pub fn bin_dir() -> PathBuf {
    let exe = std::env::current_exe().expect("test executable path");
    let deps = exe.parent().expect("deps dir");
    deps.parent().expect("profile dir").to_path_buf()
}

/// The path of binary `name` of package `package`, built if missing.
pub fn binary(package: &str, name: &str) -> PathBuf {
    let path = bin_dir().join(name);
    if !path.is_file() {
        let status = Command::new(env!("CARGO"))
            .args(["build", "-p", package, "--bin", name])
            .status()
            .expect("run cargo build");
        assert!(
            status.success() && path.is_file(),
            "{name} is missing in {} and could not be built; run `cargo build --workspace --bins`",
            bin_dir().display()
        );
    }
    path
}

/// Makes sure every binary a run starts exists; returns swivel's path.
pub fn swivel() -> PathBuf {
    binary("sim-bridge", "sim-bridge");
    binary("sim-bridge", "sensor-player");
    binary("rt-core", "rt-core");
    binary("planner", "planner");
    PathBuf::from(env!("CARGO_BIN_EXE_swivel"))
}

/// A fresh run directory path under the system's temporary directory (not created).
pub fn run_dir(label: &str) -> PathBuf {
    let base = std::env::temp_dir().join(format!("swivel-test-{label}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&base);
    std::fs::create_dir_all(&base).unwrap();
    base.join("run")
}

/// Starts `swivel run ARGS --out DIR` with stdout piped.
pub fn start_run(dir: &Path, args: &[&str]) -> Child {
    Command::new(swivel())
        .arg("run")
        .args(args)
        .arg("--out")
        .arg(dir)
        .stdout(Stdio::piped())
        .spawn()
        .expect("start swivel run")
}

/// `processes.json` of the run in `dir`, once it exists.
pub fn processes(dir: &Path) -> Option<serde_json::Value> {
    let text = std::fs::read_to_string(dir.join("processes.json")).ok()?;
    serde_json::from_str(&text).ok()
}

/// The child `name` of `processes.json`.
pub fn child<'a>(p: &'a serde_json::Value, name: &str) -> &'a serde_json::Value {
    p["children"]
        .as_array()
        .and_then(|c| c.iter().find(|c| c["name"] == name))
        .unwrap_or_else(|| panic!("no {name} in processes.json: {p}"))
}

/// Waits until `ready(processes.json)` holds.
pub fn wait_for(
    dir: &Path,
    what: &str,
    ready: impl Fn(&serde_json::Value) -> bool,
) -> serde_json::Value {
    let start = Instant::now();
    loop {
        if let Some(p) = processes(dir)
            && ready(&p)
        {
            return p;
        }
        assert!(
            start.elapsed() < PATIENCE,
            "never saw {what} in {}",
            dir.display()
        );
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// Waits until all three children are running.
pub fn wait_all_running(dir: &Path) -> serde_json::Value {
    wait_for(dir, "three running children", |p| {
        p["children"].as_array().is_some_and(|c| {
            c.len() == 3 && c.iter().all(|c| c["running"] == true && c["pid"].is_u64())
        })
    })
}

/// Waits for `child` to exit, at most [`PATIENCE`]; its exit code (None: killed by a signal).
pub fn wait_exit(child: &mut Child) -> Option<i32> {
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            return status.code();
        }
        if start.elapsed() > PATIENCE {
            let _ = child.kill();
            panic!("swivel run did not exit");
        }
        std::thread::sleep(Duration::from_millis(50));
    }
}

pub fn signal(pid: u64, signal: libc::c_int) {
    // SAFETY: kill with a plain pid and signal number.
    unsafe { libc::kill(pid as libc::pid_t, signal) };
}

/// Every shared-memory and iceoryx2 file of run `run_id` still on the machine.
pub fn shm_files(run_id: &str) -> Vec<PathBuf> {
    let run = publishers::transport::RunId::new(run_id).unwrap();
    publishers::transport::run_files::run_files(&run).unwrap()
}

/// Whether process `pid` still runs (a zombie counts as gone).
pub fn alive(pid: u64) -> bool {
    publishers::lockstep::process_alive(pid as u32)
}

/// Asserts that `root` and everything under it (not following symlinks) is owner-only: no
/// permission bit for group or others (issue 18 item 7).
pub fn assert_owner_only_tree(root: &Path) {
    use std::os::unix::fs::PermissionsExt;
    let mut stack = vec![root.to_path_buf()];
    let mut seen = 0;
    while let Some(path) = stack.pop() {
        let meta =
            std::fs::symlink_metadata(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let mode = meta.permissions().mode() & 0o777;
        assert_eq!(mode & 0o077, 0, "{} has mode {mode:o}", path.display());
        seen += 1;
        if meta.is_dir() {
            for entry in std::fs::read_dir(&path).unwrap() {
                stack.push(entry.unwrap().path());
            }
        }
    }
    assert!(seen > 1, "{} is empty", root.display());
}

/// Asserts that every entry a run left in `dir` is one `--force` would clear
/// (`eval::out_dir::is_run_file`), so that a run written over it leaves nothing of the old one.
pub fn assert_only_run_files(dir: &Path) {
    let names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    assert!(names.len() > 3, "{}: only {names:?}", dir.display());
    for name in &names {
        assert!(
            eval::out_dir::is_run_file(name),
            "{}: {name} is not in eval::out_dir's names of a run's files",
            dir.display()
        );
    }
}

/// Runs `cmd` to its end, as [`Command::output`] does, and also returns the child's peak resident
/// set (`wait4`'s `ru_maxrss`), MB: issue 18's bound on what bad input may cost.
#[allow(clippy::zombie_processes)] // reaped by wait4, which Child does not know of
pub fn output_with_peak_rss(cmd: &mut Command) -> (std::process::Output, f64) {
    use std::io::Read;
    use std::os::unix::process::ExitStatusExt;
    let mut child = cmd
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn");
    // The outputs are a line or two: reading one pipe to its end cannot block the other.
    let (mut stdout, mut stderr) = (Vec::new(), Vec::new());
    child
        .stdout
        .take()
        .unwrap()
        .read_to_end(&mut stdout)
        .unwrap();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_end(&mut stderr)
        .unwrap();
    let mut status = 0;
    // SAFETY: wait4 on our own unreaped child, with a zeroed rusage to fill.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    let pid = unsafe { libc::wait4(child.id() as libc::pid_t, &mut status, 0, &mut usage) };
    assert_eq!(pid, child.id() as libc::pid_t, "wait4 failed");
    let output = std::process::Output {
        status: std::process::ExitStatus::from_raw(status),
        stdout,
        stderr,
    };
    (output, usage.ru_maxrss as f64 / 1024.0)
}

/// Bad input may cost at most this much memory (issue 18's acceptance), MB.
pub const BAD_INPUT_RSS_MB: f64 = 100.0;
