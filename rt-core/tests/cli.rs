//! `rt-core`'s command line (clap, with swivel's conventions): `--help` and `--version` exit 0;
//! every bad argument is one line, `rt-core: …`, and exit 2, a negative duration included.

use std::process::Command;

fn rt_core(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_rt-core"))
        .args(args)
        .output()
        .expect("rt-core runs")
}

#[test]
fn help_lists_every_flag() {
    let out = rt_core(&["--help"]);
    assert_eq!(out.status.code(), Some(0));
    let help = String::from_utf8_lossy(&out.stdout);
    for flag in [
        "--run-id",
        "--scenario",
        "--config",
        "--start",
        "--duration",
        "--out",
        "--no-record",
        "--lockstep",
        "--incarnation",
    ] {
        assert!(help.contains(flag), "{flag} missing from --help: {help}");
    }
    assert_eq!(rt_core(&["--version"]).status.code(), Some(0));
}

#[test]
fn bad_arguments_are_one_line_and_exit_2() {
    for (args, says) in [
        (&[][..], "--run-id"),
        (
            &["--run-id", "x", "--duration", "-1"][..],
            "expects seconds in (0, 1e7]",
        ),
        (&["--run-id", "x", "--start", "1,2"][..], "X,Y,YAW"),
        (
            &["--run-id", "x", "--scenario", "a", "--scenario", "b"][..],
            "--scenario",
        ),
        (
            &["--run-id", "x", "--incarnation", "-3"][..],
            "--incarnation",
        ),
        (&["--run-id", "x", "--bogus"][..], "--bogus"),
    ] {
        let out = rt_core(args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
        assert!(
            err.starts_with("rt-core: ") && err.contains(says),
            "{args:?}: {err}"
        );
    }
}

#[test]
fn nmpc_timing_takes_its_flags_by_clap() {
    let run = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_nmpc-timing"))
            .args(args)
            .output()
            .unwrap()
    };
    let help = run(&["--help"]);
    assert_eq!(help.status.code(), Some(0));
    let text = String::from_utf8_lossy(&help.stdout);
    for flag in ["--json", "--duration", "--scenarios", "--max-sqp"] {
        assert!(text.contains(flag), "{flag}: {text}");
    }
    for (args, says) in [
        (&["--max-sqp", "99"][..], "--max-sqp"),
        (&["--scenarios", "zz"][..], "unknown scenario"),
        (&["--duration", "-1"][..], "--duration"),
    ] {
        let out = run(args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
        assert!(
            err.starts_with("nmpc-timing: ") && err.contains(says),
            "{err}"
        );
    }
}
