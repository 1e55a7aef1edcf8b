//! `swivel run` with the real binaries in real time: bad input, a completed run and its files,
//! Ctrl-C, a killed planner restarted and resuming, two runs side by side, and owner-only files.

mod common;

use std::os::unix::fs::PermissionsExt;
use std::process::Command;

use common::*;
use publishers::Message;
use publishers::msg::plan::Plan;

#[test]
fn bad_input_is_one_line_and_exit_2() {
    for args in [
        &["run", "--route", "/nonexistent"][..],
        &["run", "--world", "no_such_world"][..],
    ] {
        let out = Command::new(swivel()).args(args).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(stderr.lines().count(), 1, "{args:?}: {stderr}");
        assert!(stderr.starts_with("swivel run: "), "{stderr}");
    }
}

#[test]
fn a_realtime_run_completes_and_leaves_no_shared_memory() {
    let dir = run_dir("complete");
    let mut run = start_run(&dir, &["--realtime", "--duration", "3", "--json"]);
    assert_eq!(wait_exit(&mut run), Some(0));
    let p = processes(&dir).expect("processes.json");
    assert_eq!(p["completed"], true);
    for name in ["sim-bridge", "rt-core", "planner"] {
        let c = child(&p, name);
        assert!(c["pid"].is_u64(), "{name}: {c}");
        assert_eq!(c["restarts"], 0);
        let started = format!("{name}: started pid {}", c["pid"]);
        let events = std::fs::read_to_string(dir.join("events.log")).unwrap();
        assert!(events.contains(&started), "{events}");
    }
    // Exploring (no --route): the planner leaves its map and trajectory when it is stopped.
    for f in [
        "planner.mcap",
        "control.mcap",
        "config.toml",
        "map.pgm",
        "map.yaml",
        "slam.tum",
        "loops.csv",
        "map_samples.csv",
    ] {
        assert!(dir.join(f).is_file(), "{f} missing");
    }
    assert!(!dir.join("route.toml").exists());
    let json: serde_json::Value = {
        let mut s = String::new();
        std::io::Read::read_to_string(run.stdout.as_mut().unwrap(), &mut s).unwrap();
        serde_json::from_str(s.trim()).expect("one JSON object on stdout")
    };
    assert_eq!(json["completed"], true);
    let id = p["run_id"].as_str().unwrap();
    assert_eq!(shm_files(id), Vec::<std::path::PathBuf>::new());
}

#[test]
fn sigint_stops_everything_with_exit_130() {
    let dir = run_dir("sigint");
    let mut run = start_run(&dir, &["--realtime", "--duration", "60"]);
    let p = wait_all_running(&dir);
    signal(u64::from(run.id()), libc::SIGINT);
    assert_eq!(wait_exit(&mut run), Some(130));
    for name in ["sim-bridge", "rt-core", "planner"] {
        let pid = child(&p, name)["pid"].as_u64().unwrap();
        assert!(!alive(pid), "{name} ({pid}) still runs");
    }
    assert_eq!(
        shm_files(p["run_id"].as_str().unwrap()),
        Vec::<std::path::PathBuf>::new()
    );
}

#[test]
fn a_killed_planner_is_restarted_and_resumes_the_tour() {
    let dir = run_dir("restart");
    let mut run = start_run(
        &dir,
        &[
            "--realtime",
            "--duration",
            "8",
            "--route",
            "configs/routes/apartment_tour.toml",
        ],
    );
    let p = wait_all_running(&dir);
    // Plan 1 is durable once its chunk is closed; wait for it before the kill.
    let first = dir.join("planner.mcap");
    let start = std::time::Instant::now();
    while plans(&first).is_empty() {
        assert!(start.elapsed() < PATIENCE, "planner recorded no plan");
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    let pid = child(&p, "planner")["pid"].as_u64().unwrap();
    signal(pid, libc::SIGKILL);
    let p = wait_for(&dir, "the planner restarted", |p| {
        child(p, "planner")["restarts"] == 1 && child(p, "planner")["running"] == true
    });
    assert_eq!(wait_exit(&mut run), Some(0));
    assert_eq!(
        child(&p, "planner")["restart_reasons"][0],
        "exited signal 9"
    );
    let events = std::fs::read_to_string(dir.join("events.log")).unwrap();
    assert!(events.contains("planner: exited signal 9"), "{events}");
    assert!(
        events.contains("planner: restarting after 100 ms"),
        "{events}"
    );
    let resumed = plans(&dir.join("planner.1.mcap"));
    assert!(
        resumed.first().is_some_and(|p| p.plan_id > 1),
        "the restarted planner began with plan ids {:?}",
        resumed.iter().map(|p| p.plan_id).collect::<Vec<_>>()
    );
}

#[test]
fn a_killed_rt_core_resumes_where_it_recorded_and_its_recordings_replay_as_one_run() {
    use publishers::msg::state::State;
    use publishers::recorder::last_recorded;
    let dir = run_dir("restart-rt-core");
    let mut run = start_run(&dir, &["--realtime", "--duration", "8"]);
    let p = wait_all_running(&dir);
    // A state is durable once its chunk is closed; the restart resumes from the last one.
    let first = vec![dir.join("control.mcap")];
    let start = std::time::Instant::now();
    while last_recorded::<State>(&first, publishers::topic::STATE.name).is_none() {
        assert!(start.elapsed() < PATIENCE, "rt-core recorded no state");
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    signal(child(&p, "rt-core")["pid"].as_u64().unwrap(), libc::SIGKILL);
    wait_for(&dir, "rt-core restarted", |p| {
        child(p, "rt-core")["restarts"] == 1 && child(p, "rt-core")["running"] == true
    });
    assert_eq!(wait_exit(&mut run), Some(0));
    // The two incarnations replay as one run: the second starts where the first's recording
    // ended (`swivel replay` checks that, to the bit, before it replays the second).
    let out = std::process::Command::new(common::swivel())
        .args(["replay", "--json"])
        .arg(&dir)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{err}");
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(j["files"].as_array().map(Vec::len), Some(2), "{j}");
    assert_eq!(j["identical"], true, "{j}");
}

/// Issue 18 item 9: `swivel run` killed with SIGKILL cannot clean up; its children, stopped by
/// their parent-death signal, remove the run's shared memory on their way out.
#[test]
fn a_sigkilled_swivel_leaves_no_shared_memory() {
    let dir = run_dir("sigkill-swivel");
    let mut run = start_run(&dir, &["--realtime", "--duration", "60"]);
    let p = wait_all_running(&dir);
    let id = p["run_id"].as_str().unwrap().to_owned();
    let start = std::time::Instant::now();
    while !shm_files(&id)
        .iter()
        .any(|f| f.to_string_lossy().ends_with(".global_mgmt"))
    {
        assert!(start.elapsed() < PATIENCE, "the run made no shared memory");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    run.kill().unwrap();
    run.wait().unwrap();
    let pids: Vec<u64> = ["sim-bridge", "rt-core", "planner"]
        .iter()
        .map(|n| child(&p, n)["pid"].as_u64().unwrap())
        .collect();
    while pids.iter().any(|&pid| alive(pid)) {
        assert!(start.elapsed() < PATIENCE, "a child outlived swivel");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    assert_eq!(shm_files(&id), Vec::<std::path::PathBuf>::new());
}

/// Issue 18 item 9: a sim-bridge restarted in real time ends the run when it would have ended.
#[test]
fn a_killed_realtime_sim_ends_the_run_at_its_duration() {
    use publishers::msg::ground_truth::GroundTruth;
    use publishers::recorder::{Recording, incarnation_file};
    let stamps = |dir: &std::path::Path, k: u32| -> Vec<u64> {
        Recording::open(incarnation_file(dir, "sim", k)).map_or(Vec::new(), |r| {
            r.messages
                .iter()
                .filter(|m| m.topic == publishers::topic::GROUND_TRUTH.name)
                .map(|m| {
                    bytemuck::pod_read_unaligned::<GroundTruth>(&m.payload)
                        .header
                        .stamp_ns
                })
                .collect()
        })
    };
    let dir = run_dir("restart-sim-realtime");
    let mut run = start_run(&dir, &["--realtime", "--duration", "6"]);
    let p = wait_all_running(&dir);
    // Killed 2 s in (its chunks close every 0.25 s of stamps, so the first stamp is on disk).
    let start = std::time::Instant::now();
    while stamps(&dir, 0)
        .last()
        .is_none_or(|last| last - stamps(&dir, 0)[0] < 2_000_000_000)
    {
        assert!(start.elapsed() < PATIENCE, "the sim recorded no 2 s");
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    signal(
        child(&p, "sim-bridge")["pid"].as_u64().unwrap(),
        libc::SIGKILL,
    );
    assert_eq!(wait_exit(&mut run), Some(0));
    let p = processes(&dir).unwrap();
    assert_eq!(child(&p, "sim-bridge")["restarts"], 1);
    let (first, second) = (stamps(&dir, 0), stamps(&dir, 1));
    let span = second.last().unwrap() - first[0];
    // 6 s from the run's start (the first ground truth is within its 10 ms period of it).
    assert!(
        (5_980_000_000..=6_010_000_000).contains(&span),
        "the restarted sim ran to {span} ns after the run began"
    );
}

fn plans(path: &std::path::Path) -> Vec<Plan> {
    let Ok(bytes) = std::fs::read(path) else {
        return Vec::new();
    };
    publishers::recorder::read_recording(&bytes)
        .messages
        .iter()
        .filter(|m| m.type_name == Plan::TYPE_NAME)
        .filter_map(|m| bytemuck::try_pod_read_unaligned(&m.payload).ok())
        .collect()
}

#[test]
fn two_runs_at_once_complete_with_disjoint_shared_memory() {
    let dirs = [run_dir("twin-a"), run_dir("twin-b")];
    let mut runs: Vec<_> = dirs
        .iter()
        .map(|d| start_run(d, &["--realtime", "--duration", "6"]))
        .collect();
    // Each run's files are listed as soon as it is seen running and its children have made
    // them (a child is "running" once spawned, before its iceoryx2 node exists): on a loaded
    // machine the first run could end, and remove them, while the second is still starting.
    let (ps, files): (Vec<_>, Vec<Vec<_>>) = dirs
        .iter()
        .map(|d| {
            let p = wait_all_running(d);
            let id = p["run_id"].as_str().unwrap().to_owned();
            let start = std::time::Instant::now();
            let mut files = shm_files(&id);
            while files.is_empty() && start.elapsed() < std::time::Duration::from_secs(5) {
                std::thread::sleep(std::time::Duration::from_millis(20));
                files = shm_files(&id);
            }
            (p, files)
        })
        .unzip();
    assert_ne!(ps[0]["run_id"], ps[1]["run_id"]);
    assert!(!files[0].is_empty() && !files[1].is_empty());
    assert!(files[0].iter().all(|f| !files[1].contains(f)));
    for r in &mut runs {
        assert_eq!(wait_exit(r), Some(0));
    }
}

#[test]
fn every_file_of_a_run_is_owner_only() {
    let dir = run_dir("modes");
    let mut run = start_run(&dir, &["--realtime", "--duration", "4"]);
    let p = wait_all_running(&dir);
    // Let every process create its services before looking.
    std::thread::sleep(std::time::Duration::from_secs(1));
    let files = shm_files(p["run_id"].as_str().unwrap());
    assert!(
        files
            .iter()
            .any(|f| f.to_string_lossy().ends_with(".global_mgmt"))
    );
    let mut run_dir_files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    run_dir_files.push(dir.clone());
    for f in files.iter().chain(&run_dir_files) {
        let Ok(meta) = std::fs::symlink_metadata(f) else {
            continue; // removed meanwhile
        };
        let mode = meta.permissions().mode() & 0o777;
        assert_eq!(mode & 0o077, 0, "{} has mode {mode:o}", f.display());
    }
    assert_eq!(wait_exit(&mut run), Some(0));
    // And every file the run left, at every depth, once it ended.
    common::assert_owner_only_tree(&dir);
    common::assert_only_run_files(&dir);
}
