//! `--out` of `explore` and `run` (issue 18 item 6): a directory that holds a run's files is
//! refused with one line and exit 2; `--force` clears the run's files first (a symlink planted
//! among them is removed, not written through) and leaves other files alone.

mod common;

use std::path::Path;
use std::process::{Command, Output};

use common::{run_dir, swivel};

fn explore(dir: &Path, extra: &[&str]) -> Output {
    Command::new(swivel())
        .args(["explore", "--duration", "1", "--no-record", "--out"])
        .arg(dir)
        .args(extra)
        .output()
        .expect("run swivel explore")
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn an_out_holding_a_run_is_refused_and_force_clears_it_without_following_links() {
    let dir = run_dir("out-force");
    let first = explore(&dir, &[]);
    assert!(first.status.success(), "{}", stderr(&first));
    let notes = dir.join("notes.txt");
    std::fs::write(&notes, "mine").unwrap();

    let again = explore(&dir, &[]);
    assert_eq!(again.status.code(), Some(2), "{}", stderr(&again));
    let err = stderr(&again);
    assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    assert!(
        err.contains("holds a run's files") && err.contains("--force"),
        "{err}"
    );
    // `run` refuses it the same way, before starting anything.
    let run = Command::new(swivel())
        .args(["run", "--duration", "1", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(2), "{}", stderr(&run));
    assert!(stderr(&run).contains("holds a run's files"));

    // A link planted where the run writes its config, pointing outside the run.
    let outside = dir.parent().unwrap().join("precious.toml");
    std::fs::write(&outside, "keep").unwrap();
    std::fs::remove_file(dir.join("config.toml")).unwrap();
    std::os::unix::fs::symlink(&outside, dir.join("config.toml")).unwrap();
    let forced = explore(&dir, &["--force"]);
    assert!(forced.status.success(), "{}", stderr(&forced));
    assert!(stderr(&forced).contains("--force: removed"));
    assert_eq!(std::fs::read_to_string(&outside).unwrap(), "keep");
    let config = std::fs::symlink_metadata(dir.join("config.toml")).unwrap();
    assert!(
        config.is_file(),
        "the new run's config is a file of its own"
    );
    assert_eq!(std::fs::read_to_string(&notes).unwrap(), "mine");
    std::fs::remove_dir_all(dir.parent().unwrap()).ok();
}

#[test]
fn force_needs_an_out() {
    let out = Command::new(swivel())
        .args(["explore", "--duration", "1", "--force"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
}
