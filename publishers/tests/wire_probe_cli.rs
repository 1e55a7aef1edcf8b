//! `wire-probe`'s command line (clap subcommands): help exits 0, a bad one is one line, exit 2.

use std::process::Command;

#[test]
fn subcommands_and_bad_arguments() {
    let probe = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_wire-probe"))
            .args(args)
            .output()
            .unwrap()
    };
    let help = probe(&["--help"]);
    assert_eq!(help.status.code(), Some(0));
    let text = String::from_utf8_lossy(&help.stdout);
    for sub in ["topics", "shm", "echo"] {
        assert!(text.contains(sub), "{sub}: {text}");
    }
    for args in [
        &[][..],
        &["echo", "--from", "a"][..],
        &["echo", "--from", "a", "--to", "b", "--timeout-s", "-1"][..],
    ] {
        let out = probe(args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
        assert!(err.starts_with("wire-probe: "), "{err}");
    }
}
