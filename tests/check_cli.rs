//! `swivel check` on the shipped configs and on a corpus of broken ones, through the real binary.

mod common;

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

/// [`swivel`], and the child's peak RSS, MB, which must stay within [`common::BAD_INPUT_RSS_MB`].
fn swivel_within_memory(args: &[&Path]) -> Output {
    let (output, rss) = common::output_with_peak_rss(
        Command::new(env!("CARGO_BIN_EXE_swivel"))
            .current_dir(REPO)
            .args(args),
    );
    assert!(
        rss < common::BAD_INPUT_RSS_MB,
        "{args:?}: peak RSS {rss:.1} MB"
    );
    // Seen with --nocapture: docs/reliability.md's figures.
    eprintln!("peak RSS {rss:.1} MB: {args:?}");
    output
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
        let output = swivel_within_memory(&[Path::new("check"), &path]);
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
fn help_lists_the_subcommands_in_design_order() {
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
    assert_eq!(
        commands,
        [
            "explore", "run", "replay", "export", "sweep", "report", "bench", "check", "fuzz",
            "drill", "view", "help"
        ],
        "{help}"
    );
}

#[test]
fn check_without_paths_is_a_usage_error() {
    let output = swivel(&[Path::new("check")]);
    assert_eq!(output.status.code(), Some(2));
}

// ---- worlds -------------------------------------------------------------------------------------

/// A 20 × 16 map at 0.1 m from (−1, −1): an occupied border, a 2 × 3 block at cells (3..5, 3..6),
/// an unknown 4 × 3 patch at cells (12..16, 2..5), free elsewhere. Returns the PGM (P5).
fn good_pgm() -> Vec<u8> {
    let (w, h) = (20usize, 16usize);
    let mut out = format!("P5\n# test map\n{w} {h}\n255\n").into_bytes();
    for row in 0..h {
        let y = h - 1 - row; // image row 0 is the top of the map
        for x in 0..w {
            let border = x == 0 || y == 0 || x == w - 1 || y == h - 1;
            let block = (3..5).contains(&x) && (3..6).contains(&y);
            let unknown = (12..16).contains(&x) && (2..5).contains(&y);
            out.push(if border || block {
                0
            } else if unknown {
                205
            } else {
                254
            });
        }
    }
    out
}

const GOOD_YAML: &str = "image: good.pgm\nresolution: 0.1\norigin: [-1.0, -1.0, 0.0]\nnegate: 0\n\
                         occupied_thresh: 0.65\nfree_thresh: 0.196\nstart: [0.05, 0.05, 1.5]\n";

/// Writes a map into `dir` as `map.yaml` with the image `good.pgm`; returns the YAML's path.
fn write_world(dir: &Path, yaml: &str, pgm: &[u8]) -> PathBuf {
    fs::create_dir_all(dir).unwrap();
    fs::write(dir.join("good.pgm"), pgm).unwrap();
    let path = dir.join("map.yaml");
    fs::write(&path, yaml).unwrap();
    path
}

#[test]
fn shipped_worlds_report_size_areas_and_a_free_start() {
    let output = swivel(&[
        Path::new("check"),
        Path::new("apartment"),
        Path::new("configs/worlds/bistro.yaml"),
    ]);
    let err = stderr(&output);
    assert!(output.status.success(), "{err}");
    assert_eq!(
        err.lines().collect::<Vec<_>>(),
        [
            "ok apartment: 350×280 cells at 0.05 m (17.50×14.00 m); free 161.3 m² (64512 cells), \
             occupied 53.2 m² (21288 cells), unknown 30.5 m² (12200 cells); start (2.50, 3.60, \
             0.00) free for the robot's 0.22 m disc",
            "ok configs/worlds/bistro.yaml: 340×290 cells at 0.05 m (17.00×14.50 m); free 179.2 \
             m² (71680 cells), occupied 36.8 m² (14720 cells), unknown 30.5 m² (12200 cells); \
             start (2.00, 8.00, 0.00) free for the robot's 0.22 m disc",
        ]
    );
}

#[test]
fn a_good_map_reports_its_areas_and_configs_still_check_beside_it() {
    let dir = scratch("good_world");
    let yaml = write_world(&dir, GOOD_YAML, &good_pgm());
    let output = swivel(&[Path::new("check"), &yaml, Path::new("configs/nmpc.toml")]);
    let err = stderr(&output);
    assert!(output.status.success(), "{err}");
    let want = format!(
        "ok {}: 20×16 cells at 0.1 m (2.00×1.60 m); free 2.3 m² (234 cells), occupied 0.7 m² \
         (74 cells), unknown 0.1 m² (12 cells); start (0.05, 0.05, 1.50) free for the robot's 0.22 m disc\nok \
         configs/nmpc.toml\n",
        yaml.display()
    );
    assert_eq!(err, want);
    // Without a start the world is still valid, and the line says how to give one.
    let no_start = GOOD_YAML.replace("start: [0.05, 0.05, 1.5]\n", "");
    let yaml = write_world(&dir.join("no_start"), &no_start, &good_pgm());
    let output = swivel(&[Path::new("check"), &yaml]);
    let err = stderr(&output);
    assert!(output.status.success(), "{err}");
    assert!(
        err.trim_end()
            .ends_with("; no start pose (pass --start X,Y,YAW)"),
        "{err}"
    );
}

#[test]
fn the_papers_maps_check_with_the_references_counts() {
    for (name, counts) in [
        (
            "small_house",
            "(60791 cells), occupied 36.8 m² (14712 cells), unknown 775.3 m² (310138 cells)",
        ),
        (
            "cafe",
            "(66328 cells), occupied 42.4 m² (16943 cells), unknown 755.9 m² (302370 cells)",
        ),
    ] {
        let Some(path) = test_support::paper_maps::yaml(name) else {
            continue;
        };
        let output = swivel(&[Path::new("check"), &path]);
        let err = stderr(&output);
        assert!(output.status.success(), "{err}");
        assert!(
            err.contains("621×621 cells at 0.05 m (31.05×31.05 m)"),
            "{err}"
        );
        assert!(err.contains(counts), "{name}: {err}");
    }
}

/// One malformed world: what to change, the problem the line must name, and the file it starts with.
struct WorldCase {
    what: &'static str,
    yaml: String,
    pgm: Vec<u8>,
    contains: &'static str,
    /// The error line starts with the YAML's path (true) or the image's (false).
    names_yaml: bool,
}

fn world_corpus() -> Vec<WorldCase> {
    let good = good_pgm();
    let set = |from: &str, to: &str| {
        assert!(GOOD_YAML.contains(from), "{from}");
        GOOD_YAML.replace(from, to)
    };
    let yaml_case = |what, yaml: String, contains| WorldCase {
        what,
        yaml,
        pgm: good.clone(),
        contains,
        names_yaml: true,
    };
    let image_case = |what, pgm: Vec<u8>, contains| WorldCase {
        what,
        yaml: GOOD_YAML.to_owned(),
        pgm,
        contains,
        names_yaml: false,
    };
    let header_len = b"P5\n# test map\n20 16\n255\n".len();
    let mut too_long = good.clone();
    too_long.extend([254; 7]);
    let mut bad_magic = good.clone();
    bad_magic[1] = b'6';
    vec![
        yaml_case(
            "missing image file",
            set("image: good.pgm", "image: nothing.pgm"),
            "nothing.pgm cannot be read",
        ),
        yaml_case(
            "missing image key",
            set("image: good.pgm\n", ""),
            "missing field `image`",
        ),
        image_case("bad magic", bad_magic, "bad magic \"P6\": not a PGM image"),
        image_case(
            "a PNG",
            b"\x89PNG\r\n\x1a\n\0\0\0\rIHDR".to_vec(),
            "not a PGM image",
        ),
        image_case(
            "truncated data",
            good[..good.len() - 30].to_vec(),
            "truncated PGM data: 290 of the 320 pixels a 20×16 image needs",
        ),
        image_case(
            "more pixels than width × height",
            too_long,
            "PGM size mismatch",
        ),
        image_case(
            "header that ends early",
            good[..header_len - 5].to_vec(),
            "bad PGM header",
        ),
        image_case(
            "maxval 0",
            b"P5\n20 16\n0\n".to_vec(),
            "bad PGM header: maxval must be in 1..=65535, got 0",
        ),
        image_case(
            "ASCII map with too few pixels",
            b"P2\n2 2\n255\n254 254 0\n".to_vec(),
            "truncated PGM data: 3 of the 4 pixels",
        ),
        image_case(
            "sample above maxval",
            b"P2\n2 1\n100\n0 101\n".to_vec(),
            "bad PGM pixel 1: 101 is above maxval 100",
        ),
        yaml_case(
            "unknown key",
            format!("{GOOD_YAML}colour: red\n"),
            ":8:1: unknown field `colour`",
        ),
        yaml_case(
            "threshold out of range",
            set("occupied_thresh: 0.65", "occupied_thresh: 1.5"),
            ":5:1: occupied_thresh must be in [0, 1], got 1.5",
        ),
        yaml_case(
            "free threshold above occupied",
            set("free_thresh: 0.196", "free_thresh: 0.7"),
            ":6:1: free_thresh must be < occupied_thresh, got 0.7 >= 0.65",
        ),
        yaml_case(
            "zero resolution",
            set("resolution: 0.1", "resolution: 0"),
            ":2:1: resolution must be finite and > 0",
        ),
        yaml_case(
            "negative resolution",
            set("resolution: 0.1", "resolution: -0.05"),
            "resolution must be finite and > 0 (m per cell), got -0.05",
        ),
        yaml_case(
            "origin yaw",
            set("[-1.0, -1.0, 0.0]", "[-1.0, -1.0, 0.3]"),
            ":3:1: origin yaw must be 0 (swivel does not rotate maps), got 0.3",
        ),
        yaml_case(
            "non-finite origin",
            set("[-1.0, -1.0, 0.0]", "[.nan, -1.0, 0.0]"),
            ":3:1: origin must be finite",
        ),
        yaml_case(
            "start in an obstacle",
            set("[0.05, 0.05, 1.5]", "[-0.65, -0.55, 0.0]"),
            ":7:1: start (-0.65, -0.55) is in an occupied cell",
        ),
        yaml_case(
            "start in unknown space",
            set("[0.05, 0.05, 1.5]", "[0.35, -0.65, 0.0]"),
            "start (0.35, -0.65) is in an unknown cell",
        ),
        yaml_case(
            "start outside the map",
            set("[0.05, 0.05, 1.5]", "[5.0, 0.0, 0.0]"),
            "start (5.00, 0.00) is outside the map, which spans x [-1, 1) and y [-1, 0.6) m",
        ),
        yaml_case(
            "start with two numbers",
            set("[0.05, 0.05, 1.5]", "[0.05, 0.05]"),
            ":7:1: start must be [x, y, yaw], got 2 values",
        ),
        yaml_case(
            "negate not 0 or 1",
            set("negate: 0", "negate: 3"),
            ":4:9: negate: invalid value: integer `3`, expected 0, 1, false or true",
        ),
        yaml_case(
            "unknown mode",
            format!("{GOOD_YAML}mode: fuzzy\n"),
            "mode: unknown variant `fuzzy`, expected one of `trinary`, `scale`, `raw`",
        ),
        yaml_case(
            "YAML syntax error",
            set("image: good.pgm", "image: 'good.pgm"),
            "while scanning a quoted scalar",
        ),
    ]
}

#[test]
fn malformed_worlds_exit_2_with_one_line_naming_the_problem() {
    let dir = scratch("world_corpus");
    let cases = world_corpus();
    assert!(cases.len() >= 8);
    for (i, case) in cases.iter().enumerate() {
        let case_dir = dir.join(i.to_string());
        let yaml = write_world(&case_dir, &case.yaml, &case.pgm);
        let output = swivel_within_memory(&[Path::new("check"), &yaml]);
        let err = stderr(&output);
        let what = case.what;
        assert_eq!(output.status.code(), Some(2), "{what}: {err}");
        assert!(!err.contains("panicked"), "{what}: {err}");
        assert_eq!(
            err.trim_end().lines().count(),
            1,
            "{what}: not one line: {err}"
        );
        assert!(err.contains(case.contains), "{what}: {err}");
        let file = if case.names_yaml {
            yaml
        } else {
            case_dir.join("good.pgm")
        };
        assert!(
            err.starts_with(&format!("{}:", file.display())),
            "{what}: does not start with {}: {err}",
            file.display()
        );
    }
}

#[test]
fn missing_worlds_and_unknown_names_exit_2() {
    let output = swivel(&[Path::new("check"), Path::new("/nonexistent/swivel/w.yaml")]);
    assert_eq!(output.status.code(), Some(2));
    let err = stderr(&output);
    assert!(
        err.starts_with("/nonexistent/swivel/w.yaml: cannot read: "),
        "{err}"
    );
    assert_eq!(err.lines().count(), 1, "{err}");
    let output = swivel(&[Path::new("check"), Path::new("castle")]);
    assert_eq!(output.status.code(), Some(2));
    assert_eq!(
        stderr(&output),
        "unknown world \"castle\": the shipped worlds are apartment, bistro, bistro_people; a map \
         file must end in .yaml\n"
    );
}

#[test]
fn check_help_says_how_worlds_and_configs_are_told_apart() {
    let output = swivel(&[Path::new("check"), Path::new("--help")]);
    assert!(output.status.success());
    let help = String::from_utf8_lossy(&output.stdout);
    assert!(
        help.contains("A path ending in .yaml or .yml is a world"),
        "{help}"
    );
    assert!(help.contains("apartment, bistro"), "{help}");
    assert!(
        help.contains("Anything else is a configuration file"),
        "{help}"
    );
}

#[test]
fn a_negative_or_zero_duration_is_refused_by_its_range_not_taken_as_a_flag() {
    for (command, value) in [
        ("explore", "-1"),
        ("run", "-1"),
        ("explore", "0"),
        ("sweep", "-5"),
    ] {
        let mut args = vec![
            Path::new(command),
            Path::new("--duration"),
            Path::new(value),
        ];
        if command == "sweep" {
            args.extend([
                Path::new("--worlds"),
                Path::new("apartment"),
                Path::new("--out"),
                Path::new("/nonexistent/swivel/sweep"),
            ]);
        }
        let output = swivel(&args);
        let err = stderr(&output);
        assert_eq!(output.status.code(), Some(2), "{command} {value}: {err}");
        assert!(
            err.contains(&format!(
                "--duration expects seconds in (0, 1e7], got {value}"
            )),
            "{command} {value}: {err}"
        );
        assert_eq!(err.lines().count(), 1, "{command} {value}: {err}");
    }
}

#[test]
fn a_start_whose_disc_overlaps_a_wall_is_refused_alike_by_check_explore_and_run() {
    // The start's cell is free, but the block's edge (x = −0.5) is 0.2 m away, inside the
    // robot's 0.22 m disc (issue 18: check said "free", explore exited 1, run exited 2).
    let dir = scratch("crowded_start");
    let crowded = GOOD_YAML.replace("start: [0.05, 0.05, 1.5]", "start: [-0.3, -0.5, 0.0]");
    let yaml = write_world(&dir, &crowded, &good_pgm());
    let want = "start (-0.30, -0.50, 0.00) in";
    let run_dir = dir.join("run");
    let out = run_dir.to_str().unwrap();
    let with_yaml = |args: &[&str]| -> Vec<PathBuf> {
        let mut v: Vec<PathBuf> = args.iter().map(PathBuf::from).collect();
        v.insert(1, yaml.clone());
        v
    };
    for args in [
        with_yaml(&["check"]),
        with_yaml(&["explore", "--duration", "1", "--out", out]),
        with_yaml(&["run", "--duration", "1", "--out", out]),
    ] {
        let mut args = args;
        if args[0] != Path::new("check") {
            // `explore` and `run` take the world by flag.
            args.insert(1, PathBuf::from("--world"));
        }
        let refs: Vec<&Path> = args.iter().map(PathBuf::as_path).collect();
        let output = swivel(&refs);
        let err = stderr(&output);
        assert_eq!(output.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
        assert!(
            err.contains(want) && err.contains("the robot's 0.22 m disc overlaps the blocked cell"),
            "{args:?}: {err}"
        );
    }
    assert!(!run_dir.exists(), "a refused run wrote its directory");
}

// ---- ranges a robot can use (issue 18 item 4) ---------------------------------------------------

/// A horizon of 10⁹ stages passed `check` and then aborted `explore` allocating 32 GB; one of 5000
/// hung it. Both are refused by `check` in one line naming the key and the range, and `explore`
/// refuses the huge one the same way before it starts anything.
#[test]
fn an_absurd_horizon_is_refused_by_check_and_by_explore_without_an_abort() {
    let dir = scratch("absurd_horizon");
    let nmpc = default_file("nmpc.toml");
    for value in ["1000000000", "5000"] {
        let (text, line) = replace_line(&nmpc, "horizon", &format!("horizon = {value}"));
        let case_dir = dir.join(value);
        fs::create_dir_all(&case_dir).unwrap();
        let path = case_dir.join("nmpc.toml");
        fs::write(&path, text).unwrap();
        let output = swivel(&[Path::new("check"), &path]);
        let err = stderr(&output);
        assert_eq!(output.status.code(), Some(2), "horizon = {value}: {err}");
        assert_eq!(
            err,
            format!(
                "{}:{line}:1: horizon must be <= 200, got {value}\n",
                path.display()
            )
        );

        if value == "1000000000" {
            let out = case_dir.join("run");
            let output = swivel(&[
                Path::new("explore"),
                Path::new("--config"),
                &path,
                Path::new("--duration"),
                Path::new("1"),
                Path::new("--no-record"),
                Path::new("--out"),
                &out,
            ]);
            let err = stderr(&output);
            assert_eq!(output.status.code(), Some(2), "explore: {err}");
            assert_eq!(err.trim_end().lines().count(), 1, "explore: {err}");
            assert!(
                err.contains("horizon must be <= 200, got 1000000000"),
                "explore: {err}"
            );
            assert!(!err.contains("memory allocation"), "explore: {err}");
        }
    }
}
