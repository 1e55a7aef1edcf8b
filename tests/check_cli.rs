//! `swivel check` on the shipped configs and on a corpus of broken ones, through the real binary.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const REPO: &str = env!("CARGO_MANIFEST_DIR");

fn swivel(args: &[&Path]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_swivel"))
        .current_dir(REPO)
        .args(args)
        .output()
        .expect("the swivel binary runs")
}

fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

/// The `.toml` files directly in `dir` (relative to the repository), sorted.
fn toml_files(dir: &str) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = fs::read_dir(Path::new(REPO).join(dir))
        .unwrap()
        .map(|entry| Path::new(dir).join(entry.unwrap().file_name()))
        .filter(|path| path.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    files
}

/// A fresh directory for one test's files.
fn scratch(test: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("check_cli")
        .join(test);
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

fn default_file(name: &str) -> String {
    fs::read_to_string(Path::new(REPO).join("configs").join(name)).unwrap()
}

/// `text` with the first line that sets `key` replaced by `replacement`, and that line's number.
fn replace_line(text: &str, key: &str, replacement: &str) -> (String, usize) {
    let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
    let index = lines
        .iter()
        .position(|line| line.starts_with(&format!("{key} =")))
        .unwrap_or_else(|| panic!("no line sets {key}"));
    lines[index] = replacement.to_owned();
    (lines.join("\n") + "\n", index + 1)
}

/// `text` with `new` inserted after the line `after`, and the new line's number.
fn insert_after(text: &str, after: &str, new: &str) -> (String, usize) {
    let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
    let index = lines
        .iter()
        .position(|line| line == after)
        .unwrap_or_else(|| panic!("no line {after}"))
        + 1;
    lines.insert(index, new.to_owned());
    (lines.join("\n") + "\n", index + 1)
}

#[test]
fn shipped_configs_and_scenarios_pass() {
    let mut files = toml_files("configs/scenarios");
    assert_eq!(files.len(), 8, "{files:?}");
    files.extend(toml_files("configs"));
    let args: Vec<&Path> = [Path::new("check")]
        .into_iter()
        .chain(files.iter().map(PathBuf::as_path))
        .collect();
    let output = swivel(&args);
    assert!(output.status.success(), "{}", stderr(&output));
    let expected: Vec<String> = files
        .iter()
        .map(|f| format!("ok {}", f.display()))
        .collect();
    assert_eq!(stderr(&output).lines().collect::<Vec<_>>(), expected);
}

/// One broken input: the file to write (None = `path` is used as is), what the error line must
/// contain, and the line it must point at (None for errors without a position).
struct Case {
    what: &'static str,
    file: &'static str,
    text: Option<String>,
    contains: String,
    line: Option<usize>,
}

fn case(
    what: &'static str,
    file: &'static str,
    (text, line): (String, usize),
    contains: &str,
) -> Case {
    Case {
        what,
        file,
        text: Some(text),
        contains: contains.to_owned(),
        line: Some(line),
    }
}

fn corpus() -> Vec<Case> {
    let nmpc = default_file("nmpc.toml");
    let planner = default_file("planner.toml");
    let estimation = default_file("estimation.toml");
    let rt = default_file("rt.toml");
    let overlay = |text: &str, line: usize| (text.to_owned(), line);
    vec![
        case(
            "wrong type",
            "nmpc.toml",
            replace_line(&nmpc, "q_x", "q_x = \"abc\""),
            "q_x has the wrong type",
        ),
        case(
            "unknown key",
            "nmpc.toml",
            (format!("q_zz = 1.0\n{nmpc}"), 1),
            "q_zz is an unknown field",
        ),
        case(
            "unknown key in a sub-table",
            "estimation.toml",
            insert_after(&estimation, "[robot_ekf]", "bogus = 1"),
            "robot_ekf.bogus is an unknown field",
        ),
        case(
            "negative weight",
            "nmpc.toml",
            replace_line(&nmpc, "q_obs", "q_obs = -3.0"),
            "q_obs must be >= 0, got -3",
        ),
        case(
            "NaN",
            "nmpc.toml",
            replace_line(&nmpc, "q_x", "q_x = nan"),
            "q_x must be finite, got NaN",
        ),
        case(
            "inf",
            "planner.toml",
            replace_line(&planner, "cell_size", "cell_size = inf"),
            "grid.cell_size must be finite",
        ),
        case(
            "probability out of range",
            "planner.toml",
            replace_line(&planner, "prob_hit", "prob_hit = 1.5"),
            "grid.prob_hit must be in (0, 1)",
        ),
        case(
            "cross-field: range_min >= range_max",
            "planner.toml",
            replace_line(&planner, "range_min", "range_min = 5.0"),
            "grid.range_min must be < range_max",
        ),
        case(
            "cross-field: miss-hold count above safe-stop count",
            "rt.toml",
            replace_line(&rt, "miss_hold_count", "miss_hold_count = 11"),
            "miss_hold_count must be <= miss_safe_stop_count",
        ),
        case(
            "fusing a field the input does not measure",
            "estimation.toml",
            replace_line(&estimation, "fuse", "fuse = [\"vx\", \"yaw\"]"),
            "robot_ekf.wheel_odom.fuse may only hold",
        ),
        case(
            "TOML syntax error",
            "rt.toml",
            replace_line(&rt, "loop_rate_hz", "loop_rate_hz = = 100.0"),
            "loop_rate_hz",
        ),
        Case {
            what: "missing file",
            file: "/nonexistent/swivel/nmpc.toml",
            text: None,
            contains: "/nonexistent/swivel/nmpc.toml: cannot read: ".to_owned(),
            line: None,
        },
        case(
            "bad scenario name",
            "custom.toml",
            overlay("name = \"zz\"\n", 1),
            "name must be one of",
        ),
        case(
            "scenario name not matching its file",
            "a.toml",
            overlay("name = \"hh\"\n", 1),
            "name must be \"a\"",
        ),
        case(
            "overlay setting an unknown section",
            "custom.toml",
            overlay("name = \"hh\"\n[bogus]\nx = 1\n", 2),
            "bogus is not a section",
        ),
        case(
            "overlay setting a section to a value",
            "custom.toml",
            overlay("name = \"hh\"\nnmpc = 3\n", 2),
            "nmpc must be a table",
        ),
        case(
            "overlay setting a bad value",
            "custom.toml",
            overlay("name = \"oc\"\n\n[nmpc]\nq_obs = -1.0\n", 4),
            "nmpc.q_obs must be >= 0",
        ),
        case(
            "overlay setting an unknown key in a sub-table",
            "custom.toml",
            overlay("name = \"a\"\n[estimation.robot_ekf]\nfoo = 1\n", 3),
            "estimation.robot_ekf.foo is an unknown field",
        ),
        Case {
            what: "unknown kind of file",
            file: "notes.toml",
            text: Some("x = 1\n".to_owned()),
            contains: "notes.toml: unknown kind of configuration file".to_owned(),
            line: None,
        },
    ]
}

#[test]
fn broken_configs_exit_2_with_one_line_naming_file_position_and_field() {
    let dir = scratch("corpus");
    let cases = corpus();
    assert!(cases.len() >= 12);
    for (i, case) in cases.iter().enumerate() {
        let path = match &case.text {
            Some(text) => {
                // One directory per case, so that file names like nmpc.toml can repeat.
                let case_dir = dir.join(i.to_string());
                fs::create_dir_all(&case_dir).unwrap();
                let path = case_dir.join(case.file);
                fs::write(&path, text).unwrap();
                path
            }
            None => PathBuf::from(case.file),
        };
        let output = swivel(&[Path::new("check"), &path]);
        let err = stderr(&output);
        let what = case.what;
        assert_eq!(output.status.code(), Some(2), "{what}: {err}");
        assert!(!err.contains("panicked"), "{what}: {err}");
        assert_eq!(
            err.trim_end().lines().count(),
            1,
            "{what}: not one line: {err}"
        );
        assert!(err.contains(&case.contains), "{what}: {err}");
        if let Some(line) = case.line {
            let position = format!("{}:{line}:", path.display());
            let column = err
                .strip_prefix(&position)
                .and_then(|rest| rest.split_once(':'))
                .map(|(column, _)| column);
            assert!(
                column.is_some_and(|c| c.parse::<usize>().is_ok()),
                "{what}: expected {position}<column>: in {err}"
            );
        }
    }
}

#[test]
fn a_directory_is_not_accepted() {
    let output = swivel(&[Path::new("check"), Path::new("configs")]);
    let err = stderr(&output);
    assert_eq!(output.status.code(), Some(2), "{err}");
    assert_eq!(
        err,
        "configs: is a directory, expected a configuration file\n"
    );
}

#[test]
fn checking_stops_at_the_first_failure() {
    let dir = scratch("stops");
    let bad = dir.join("custom.toml");
    fs::write(&bad, "name = \"zz\"\n").unwrap();
    let good = Path::new("configs/nmpc.toml");
    let output = swivel(&[Path::new("check"), good, &bad, good]);
    let err = stderr(&output);
    assert_eq!(output.status.code(), Some(2), "{err}");
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 2, "{err}");
    assert_eq!(lines[0], "ok configs/nmpc.toml");
    assert!(
        lines[1].starts_with(&format!("{}:1:1: name", bad.display())),
        "{err}"
    );
}

#[test]
fn help_lists_check_as_the_only_subcommand() {
    let output = swivel(&[Path::new("--help")]);
    assert!(output.status.success());
    let help = String::from_utf8_lossy(&output.stdout);
    let commands: Vec<&str> = help
        .lines()
        .skip_while(|line| !line.starts_with("Commands:"))
        .skip(1)
        .take_while(|line| !line.is_empty())
        .filter_map(|line| line.split_whitespace().next())
        .collect();
    assert_eq!(commands, ["check", "help"], "{help}");
}

#[test]
fn check_without_paths_is_a_usage_error() {
    let output = swivel(&[Path::new("check")]);
    assert_eq!(output.status.code(), Some(2));
}
