//! The sim-bridge process: bad input is one line and exit 2; a short run publishes over iceoryx2
//! and exits 0.

use std::process::Command;

use publishers::topic;
use publishers::transport::ipc::IpcTransport;
use publishers::transport::{RunId, Subscriber, Transport};

fn sim_bridge(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_sim-bridge"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn one_line_exit_2(args: &[&str], contains: &str) {
    let out = sim_bridge(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    assert_eq!(err.lines().count(), 1, "{args:?}: {err:?}");
    assert!(err.starts_with("sim-bridge: "), "{err}");
    assert!(err.contains(contains), "{args:?}: {err}");
}

#[test]
fn bad_input_is_one_line_and_exit_2() {
    one_line_exit_2(
        &["--run-id", "t", "--world", "/nonexistent/w.yaml"],
        "/nonexistent/w.yaml: cannot read",
    );
    one_line_exit_2(
        &["--run-id", "t", "--world", "castle"],
        "unknown world \"castle\"",
    );
    one_line_exit_2(
        &["--world", "apartment"],
        "required arguments were not provided: --run-id",
    );
    one_line_exit_2(&["--run-id", "a/b"], "invalid run id");
    one_line_exit_2(
        &["--run-id", "t", "--bogus"],
        "unexpected argument '--bogus'",
    );
    one_line_exit_2(
        &["--run-id", "t", "--duration", "-1"],
        "'--duration <S>': expects seconds",
    );
    one_line_exit_2(
        &["--run-id", "t", "--seed"],
        "a value is required for '--seed <N>'",
    );
    one_line_exit_2(
        &["--run-id", "t", "--start", "1,2"],
        "--start expects X,Y,YAW",
    );
    one_line_exit_2(
        &["--run-id", "t", "--start", "0.1,0.1,0"],
        "is in an occupied cell",
    );
    one_line_exit_2(&["--run-id", "t", "--scenario", "zz"], "unknown scenario");
    one_line_exit_2(
        &["--run-id", "t", "--config", "/nonexistent/sensors.toml"],
        "/nonexistent/sensors.toml",
    );
    // A free cell, but too close to a wall for the robot's disc.
    one_line_exit_2(
        &["--run-id", "t", "--start", "0.3,1.0,0"],
        "overlaps the blocked cell",
    );
    // A malformed map.
    let dir = std::env::temp_dir().join(format!("sim-bridge-bad-map-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let yaml = dir.join("m.yaml");
    std::fs::write(&yaml, "image: m.pgm\nresolution: -1\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.2\n").unwrap();
    one_line_exit_2(
        &["--run-id", "t", "--world", yaml.to_str().unwrap()],
        "resolution must be finite and > 0",
    );
    // A configuration the simulator cannot honour.
    let sensors = dir.join("sensors.toml");
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../configs/sensors.toml"
    ))
    .unwrap();
    std::fs::write(
        &sensors,
        text.replace("rate_hz = 150.0", "rate_hz = 1500.0"),
    )
    .unwrap();
    one_line_exit_2(
        &["--run-id", "t", "--config", sensors.to_str().unwrap()],
        "rate_hz",
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_short_run_publishes_and_exits_0() {
    let run = RunId::unique("simbin").unwrap();
    // Subscribe first, so the run's messages queue up for us; read while it runs (the samples
    // of a publisher that has exited are gone).
    let transport = IpcTransport::new(&run, "sim-bridge-test").unwrap();
    let mut gt = transport.subscriber(topic::GROUND_TRUTH).unwrap();
    let mut scan = transport.subscriber(topic::SCAN).unwrap();
    let tum = std::env::temp_dir().join(format!("{run}.tum"));
    let before_ns = monotonic_ns();
    let mut child = Command::new(env!("CARGO_BIN_EXE_sim-bridge"))
        .args([
            "--run-id",
            run.as_str(),
            "--world",
            "bistro_people",
            "--duration",
            "0.3",
            "--realtime",
            "--seed",
            "3",
            "--tum",
            tum.to_str().unwrap(),
        ])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let (mut stamps, mut scans) = (Vec::new(), 0);
    let status = loop {
        while let Some(m) = gt.try_recv().unwrap() {
            assert_eq!(m.pose[..2], [2.0, 8.0]);
            stamps.push(m.header.stamp_ns);
        }
        while scan.try_recv().unwrap().is_some() {
            scans += 1;
        }
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        std::thread::sleep(std::time::Duration::from_millis(1));
    };
    let after_ns = monotonic_ns();
    let output = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&output.stderr);
    assert_eq!(status.code(), Some(0), "{err}");
    assert!(err.starts_with("sim-bridge: 0.300 s simulated"), "{err}");
    // Ground truth at 100 Hz, in order, stamped on CLOCK_MONOTONIC within the child's lifetime
    // (the clock every process of a real-time run shares); a few may be read after the exit.
    assert!(stamps.len() >= 20, "{stamps:?}");
    assert!(
        stamps.windows(2).all(|w| w[1] == w[0] + 10_000_000),
        "{stamps:?}"
    );
    assert!(
        stamps[0] >= before_ns && *stamps.last().unwrap() <= after_ns,
        "{before_ns} {stamps:?} {after_ns}"
    );
    assert!(scans >= 1);
    let lines = std::fs::read_to_string(&tum).unwrap();
    assert_eq!(lines.lines().count(), 30);
    let first: Vec<&str> = lines.lines().next().unwrap().split(' ').collect();
    assert_eq!(first[1..4], ["2.000000000", "8.000000000", "0"], "{lines}");
    std::fs::remove_file(&tum).ok();
}

/// CLOCK_MONOTONIC, ns.
fn monotonic_ns() -> u64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `ts` is a valid timespec to write.
    unsafe { libc::clock_gettime(libc::CLOCK_MONOTONIC, &mut ts) };
    ts.tv_sec as u64 * 1_000_000_000 + ts.tv_nsec as u64
}

/// The two other simulator binaries read their command lines by clap, with the same conventions.
#[test]
fn sensor_player_and_sim_throughput_help_and_bad_flags() {
    for (exe, flags) in [
        (
            env!("CARGO_BIN_EXE_sensor-player"),
            &[
                "--run-id",
                "--from",
                "--out",
                "--incarnation",
                "--duration",
                "--wait-for-control",
                "--no-record-topics",
            ][..],
        ),
        (
            env!("CARGO_BIN_EXE_sim-throughput"),
            &["--world", "--duration", "--seed", "--json"][..],
        ),
    ] {
        let help = std::process::Command::new(exe)
            .arg("--help")
            .output()
            .unwrap();
        assert_eq!(help.status.code(), Some(0), "{exe}");
        let text = String::from_utf8_lossy(&help.stdout);
        for flag in flags {
            assert!(text.contains(flag), "{exe}: {flag} missing: {text}");
        }
        let bad = std::process::Command::new(exe)
            .args(["--duration", "-1"])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&bad.stderr);
        assert_eq!(bad.status.code(), Some(2), "{exe}: {err}");
        assert_eq!(err.lines().count(), 1, "{exe}: {err}");
    }
}
