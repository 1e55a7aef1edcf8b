//! The files a run leaves on the machine through iceoryx2 (in `/dev/shm` and under iceoryx2's
//! root path): listing them, making them owner-only, removing them after the run, and removing
//! those of runs whose processes are all gone.
//!
//! Every such file's name starts with the run's prefix `swivel_<run-id>_` ([`run_file_prefix`]).
//! iceoryx2 also makes one directory per node (under `nodes/`, named by the node's id, not
//! prefixed); a directory is the run's when it holds a file of the run.

use std::io;
use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};

use iceoryx2::prelude::*;

use crate::transport::RunId;
use crate::transport::ipc::run_file_prefix;

/// Where POSIX shared memory lives on Linux.
const SHM_DIR: &str = "/dev/shm";
/// What every run's files start with.
const SWIVEL_PREFIX: &str = "swivel_";

/// The directories iceoryx2 puts files in: `/dev/shm` and its root path (normally
/// `/tmp/iceoryx2/`), without duplicates.
fn roots() -> Vec<PathBuf> {
    let root = PathBuf::from(Config::default().global.root_path().to_string());
    let mut roots = vec![PathBuf::from(SHM_DIR)];
    if !roots.iter().any(|r| same_dir(r, &root)) {
        roots.push(root);
    }
    roots
}

fn same_dir(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => a == b,
    }
}

/// Every file under `dir` (recursively, not following symbolic links) whose name starts with
/// `prefix`, and every directory that holds one; directories after their contents.
fn walk(dir: &Path, prefix: &str, files: &mut Vec<PathBuf>, dirs: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return; // absent or unreadable: nothing of ours can be there
    };
    let mut holds_one = false;
    for entry in entries.flatten() {
        let path = entry.path();
        let Ok(kind) = entry.file_type() else {
            continue;
        };
        if kind.is_dir() {
            walk(&path, prefix, files, dirs);
        } else if entry.file_name().to_string_lossy().starts_with(prefix) {
            files.push(path);
            holds_one = true;
        }
    }
    // A node directory (below the root's `nodes/`) holding a run file is the run's own.
    if holds_one && dir.parent().and_then(Path::file_name) == Some("nodes".as_ref()) {
        dirs.push(dir.to_path_buf());
    }
}

fn files_with_prefix(prefix: &str) -> (Vec<PathBuf>, Vec<PathBuf>) {
    let (mut files, mut dirs) = (Vec::new(), Vec::new());
    for root in roots() {
        walk(&root, prefix, &mut files, &mut dirs);
    }
    files.sort();
    files.dedup();
    (files, dirs)
}

/// Every file of run `run` (shared memory, iceoryx2 node and service files) and its node
/// directories, files first.
pub fn run_files(run: &RunId) -> io::Result<Vec<PathBuf>> {
    let (mut files, dirs) = files_with_prefix(&run_file_prefix(run));
    files.extend(dirs);
    Ok(files)
}

/// Makes every file of `run` readable and writable by its owner only (0600, directories 0700).
/// iceoryx2 creates the `.global_mgmt` segment 0666 and node directories 0750; call this right
/// after a node is created. Files that vanish meanwhile are skipped.
pub fn restrict_run_files(run: &RunId) -> io::Result<()> {
    for path in run_files(run)? {
        let Ok(meta) = std::fs::symlink_metadata(&path) else {
            continue;
        };
        let mode = meta.permissions().mode() & 0o777;
        let owner_only = if meta.is_dir() {
            mode & 0o700
        } else {
            mode & 0o600
        };
        if owner_only != mode {
            match std::fs::set_permissions(&path, std::fs::Permissions::from_mode(owner_only)) {
                Err(e) if e.kind() != io::ErrorKind::NotFound => return Err(e),
                _ => {}
            }
        }
    }
    Ok(())
}

/// The parent this process had when it opened its run's transport, and that run: what
/// [`clean_up_if_orphaned`] needs.
static WATCHED: std::sync::OnceLock<(libc::pid_t, RunId)> = std::sync::OnceLock::new();

/// Notes that this process, a child of its current parent, uses `run`'s files (the first call
/// wins; [`crate::transport::ipc::IpcTransport::new`] makes it).
pub(crate) fn watch_for_orphaning(run: &RunId) {
    // SAFETY: getppid cannot fail.
    let parent = unsafe { libc::getppid() };
    let _ = WATCHED.set((parent, run.clone()));
}

/// Removes the files of this process's run if its parent died while it ran (it was re-parented)
/// and no process of the run is left: a `swivel run` killed with SIGKILL cannot clean up, and
/// its children, stopped by their parent-death signal, are the last ones there (issue 18 item 9).
/// Each child calls it on its way out, after its own node is gone, so whichever is last finds
/// nothing alive and removes the rest. Does nothing for a process whose parent is still there
/// (a run's supervisor cleans up itself; a standalone process leaves its files to the next run's
/// stale-run cleanup). Returns how many files were removed.
pub fn clean_up_if_orphaned() -> usize {
    let Some((parent, run)) = WATCHED.get() else {
        return 0;
    };
    // SAFETY: getppid cannot fail.
    if unsafe { libc::getppid() } == *parent || run_alive(run) {
        return 0;
    }
    remove_run_files(run).unwrap_or(0)
}

/// Removes every file of `run` and the node directories left empty; returns how many files were
/// removed. Call it only when no process of the run is left.
pub fn remove_run_files(run: &RunId) -> io::Result<usize> {
    let (files, dirs) = files_with_prefix(&run_file_prefix(run));
    Ok(remove(files, dirs))
}

fn remove(files: Vec<PathBuf>, dirs: Vec<PathBuf>) -> usize {
    let mut removed = 0;
    for f in files {
        // Gone already (another cleaner, iceoryx2's own) is as good as removed by us.
        if std::fs::remove_file(&f).is_ok() {
            removed += 1;
        }
    }
    for d in dirs {
        let _ = std::fs::remove_dir(&d); // only if empty: a live node's files stay
    }
    removed
}

/// The run id in a run file's name, if the name is one: `swivel_<id>_` followed by a 40-digit
/// hex hash (service and shared-memory files) or a decimal node id and a dot (node files).
fn run_id_of(name: &str) -> Option<RunId> {
    let rest = name.strip_prefix(SWIVEL_PREFIX)?;
    for (i, _) in rest.match_indices('_') {
        let tail = &rest[i + 1..];
        let hex = tail.len() > 40
            && tail.as_bytes()[..40].iter().all(u8::is_ascii_hexdigit)
            && matches!(tail.as_bytes()[40], b'_' | b'.');
        let digits = tail.bytes().take_while(u8::is_ascii_digit).count();
        let node = digits > 0 && tail.as_bytes().get(digits) == Some(&b'.');
        if (hex || node)
            && let Ok(id) = RunId::new(&rest[..i])
        {
            return Some(id);
        }
    }
    None
}

/// Whether any iceoryx2 node of `run` is alive. A node whose state cannot be read counts as
/// alive: never remove what might be in use.
fn run_alive(run: &RunId) -> bool {
    let mut config = Config::default();
    let Ok(prefix) = FileName::new(run_file_prefix(run).as_bytes()) else {
        return true;
    };
    config.global.prefix = prefix;
    let mut alive = false;
    let listed = Node::<ipc::Service>::list(&config, |state| {
        if !matches!(state, NodeState::Dead(_)) {
            alive = true;
            return CallbackProgression::Stop;
        }
        CallbackProgression::Continue
    });
    alive || listed.is_err()
}

/// Removes the files of every stale run: a run with files on this machine but no live iceoryx2
/// node (its processes all died, or exited leaving the `.global_mgmt` segment behind). Returns
/// how many files were removed.
pub fn remove_stale_runs() -> io::Result<usize> {
    let (files, _) = files_with_prefix(SWIVEL_PREFIX);
    let mut runs: Vec<RunId> = files
        .iter()
        .filter_map(|f| run_id_of(&f.file_name()?.to_string_lossy()))
        .collect();
    runs.sort();
    runs.dedup();
    let mut removed = 0;
    for run in runs.iter().filter(|r| !run_alive(r)) {
        removed += remove_run_files(run)?;
    }
    Ok(removed)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn run_ids_are_read_from_file_names() {
        let hash = "9204dd183d1c4d8e1ff592a30766ffa6765aa8b5";
        let id = |n: &str| run_id_of(n).map(|r| r.as_str().to_owned());
        assert_eq!(
            id(&format!("swivel_run-1-ab_{hash}_node.0_10_0.global_mgmt")).as_deref(),
            Some("run-1-ab")
        );
        assert_eq!(
            id(&format!("swivel_my_run_{hash}_17.data")).as_deref(),
            Some("my_run")
        );
        assert_eq!(
            id("swivel_r2_146319747910080550418378.node_monitor").as_deref(),
            Some("r2")
        );
        assert_eq!(id("iox2_something"), None);
        assert_eq!(id("swivel_nohash_here"), None);
    }

    #[test]
    fn a_run_with_a_live_node_is_kept_and_its_files_are_owner_only() {
        let run = RunId::unique("run-files").unwrap();
        let transport = crate::transport::ipc::IpcTransport::new(&run, "run-files-test").unwrap();
        let files = run_files(&run).unwrap();
        assert!(!files.is_empty(), "a node makes files");
        for f in &files {
            let mode = std::fs::symlink_metadata(f).unwrap().permissions().mode() & 0o777;
            assert_eq!(mode & 0o077, 0, "{} is {mode:o}", f.display());
        }
        remove_stale_runs().unwrap();
        assert!(
            !run_files(&run).unwrap().is_empty(),
            "a live run is not stale"
        );
        drop(transport);
        // What iceoryx2 leaves after a clean exit is stale now.
        remove_stale_runs().unwrap();
        assert_eq!(run_files(&run).unwrap(), Vec::<PathBuf>::new());
    }
}
