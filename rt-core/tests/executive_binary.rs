//! The deployed `rt-core` process: a short run over iceoryx2 with no other process exits 0 and
//! writes its reports and recording (the node sees no sensors, so every command is zero); bad
//! arguments and configurations exit 2 with one line on stderr.

use std::process::{Command, Output};

mod executive_support;

use executive_support::temp_dir;
use publishers::Message;
use publishers::msg::control::MotorCommand;
use publishers::recorder::{RecordingEnd, read_recording};
use serde_json::Value;

fn rt_core(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rt-core"))
        .args(args)
        .output()
        .expect("rt-core runs")
}

fn stderr_lines(out: &Output) -> Vec<String> {
    String::from_utf8_lossy(&out.stderr)
        .lines()
        .map(str::to_owned)
        .collect()
}

#[test]
fn a_short_run_over_ipc_exits_0_with_reports_and_a_recording() {
    let dir = temp_dir("rt-core-bin");
    let run_id = format!("bin-{}", std::process::id());
    let out = rt_core(&[
        "--run-id",
        &run_id,
        "--duration",
        "0.5",
        "--out",
        dir.to_str().unwrap(),
    ]);
    let lines = stderr_lines(&out);
    assert!(out.status.success(), "{:?}: {lines:?}", out.status);
    // The summary, after any one-line privilege warnings.
    let (summary, warnings) = lines.split_last().expect("a summary line");
    assert!(
        summary.starts_with(&format!("rt-core {run_id}: ")),
        "{summary}"
    );
    assert!(
        warnings.iter().all(|w| w.starts_with("rt-core: warning: ")),
        "{warnings:?}"
    );

    let json: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("latency.json")).unwrap()).unwrap();
    let ticks = json["ticks"].as_u64().unwrap();
    // 0.5 s at 100 Hz is 50 releases, each executed or skipped.
    assert_eq!(
        ticks + json["skipped_releases"].as_u64().unwrap(),
        50,
        "{json}"
    );
    assert_eq!(json["best_effort"], !warnings.is_empty());
    assert_eq!(json["histograms"]["tick"]["count"].as_u64().unwrap(), ticks);
    // The binary's global allocator served the loop thread from its pool (null otherwise); a run
    // this short ends within warm-up, so nothing is counted after it.
    let allocations = &json["allocations_after_warm_up"];
    for key in ["pool_allocations", "system_allocations", "system_frees"] {
        assert_eq!(allocations[key].as_u64(), Some(0), "{key}: {json}");
    }
    assert!(dir.join("control-wake.hgrm").exists());

    let rec = read_recording(&std::fs::read(dir.join("control.mcap")).unwrap());
    assert_eq!(rec.end, RecordingEnd::Complete);
    let commands: Vec<MotorCommand> = rec
        .messages
        .iter()
        .filter(|m| m.topic == "cmd/motors")
        .map(|m| {
            assert_eq!(m.type_name, MotorCommand::TYPE_NAME);
            *bytemuck::from_bytes::<MotorCommand>(&m.payload)
        })
        .collect();
    assert_eq!(commands.len() as u64, ticks);
    assert!(
        commands
            .iter()
            .all(|c| c.wheel_rates == [0.0; 3] && c.joint_rate == 0.0),
        "stale sensors must give a zero command"
    );
    let tick_records = rec.messages.iter().filter(|m| m.topic == "rt/tick").count();
    assert_eq!(tick_records as u64, ticks);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn sigterm_ends_a_run_without_a_duration_cleanly() {
    let dir = temp_dir("rt-core-term");
    let run_id = format!("term-{}", std::process::id());
    let mut child = Command::new(env!("CARGO_BIN_EXE_rt-core"))
        .args([
            "--run-id",
            &run_id,
            "--no-record",
            "--out",
            dir.to_str().unwrap(),
        ])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Signalled once it catches SIGTERM (its handler is in /proc's SigCgt mask): before that the
    // default action kills it, which is not what is under test.
    let caught = |pid: u32| {
        let status = std::fs::read_to_string(format!("/proc/{pid}/status")).unwrap_or_default();
        status
            .lines()
            .find_map(|l| l.strip_prefix("SigCgt:"))
            .and_then(|hex| u64::from_str_radix(hex.trim(), 16).ok())
            .is_some_and(|mask| mask & (1 << (libc::SIGTERM - 1)) != 0)
    };
    // And once its services exist, so that its loop is about to tick.
    let run = publishers::transport::RunId::new(&run_id).unwrap();
    let has_services =
        || publishers::transport::run_files::run_files(&run).is_ok_and(|f| !f.is_empty());
    let start = std::time::Instant::now();
    while !(caught(child.id()) && has_services()) {
        assert!(
            start.elapsed() < std::time::Duration::from_secs(20),
            "rt-core never started: no SIGTERM handler or no services"
        );
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    std::thread::sleep(std::time::Duration::from_millis(300));
    // SAFETY: signals a child this test started and still owns.
    assert_eq!(
        unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGTERM) },
        0
    );
    let mut status = None;
    for _ in 0..200 {
        if let Some(s) = child.try_wait().unwrap() {
            status = Some(s);
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    let Some(status) = status else {
        child.kill().ok();
        panic!("rt-core did not stop within 10 s of SIGTERM");
    };
    let out = child.wait_with_output().unwrap();
    assert!(status.success(), "{status:?}: {:?}", stderr_lines(&out));
    let json: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("latency.json")).unwrap()).unwrap();
    assert!(json["ticks"].as_u64().unwrap() > 0);
    assert!(
        !dir.join("control.mcap").exists(),
        "--no-record wrote a recording"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_arguments_exit_2_with_one_line() {
    let dir = temp_dir("rt-core-bad");
    let missing = dir.join("nmpc.toml");
    let bad_rt = dir.join("rt.toml");
    std::fs::write(&bad_rt, "loop_rate_hz = -5.0\n").unwrap();
    let cases: [&[&str]; 8] = [
        &[],
        &["--run-id"],
        &["--run-id", "bad/id"],
        &["--run-id", "x", "--duration", "-1"],
        &["--run-id", "x", "--start", "1,2"],
        &["--run-id", "x", "--scenario", "nope"],
        &["--run-id", "x", "--config", missing.to_str().unwrap()],
        &["--run-id", "x", "--config", bad_rt.to_str().unwrap()],
    ];
    for args in cases {
        let out = rt_core(args);
        let lines = stderr_lines(&out);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {lines:?}");
        assert_eq!(lines.len(), 1, "{args:?}: {lines:?}");
        assert!(lines[0].starts_with("rt-core: "), "{args:?}: {lines:?}");
    }
    let out = rt_core(&["--run-id", "x", "--bogus"]);
    assert_eq!(out.status.code(), Some(2));
    std::fs::remove_dir_all(&dir).ok();
}
