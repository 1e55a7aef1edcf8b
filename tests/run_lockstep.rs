//! `swivel run` in multi-process lockstep (the default), with the real binaries: its control outputs
//! are bit-identical to the in-process lockstep run (`swivel explore`) of the same seed and config,
//! the robot reaches the route's waypoints, and a kill -9 of each process is survived (the robot
//! stops, the process is restarted, the run completes).

mod common;

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Duration;

use common::{child, run_dir, start_run, swivel, wait_all_running, wait_exit};
use publishers::msg::control::{ControlStatus, MotorCommand};
use publishers::msg::ground_truth::GroundTruth;
use publishers::msg::plan::Obstacles;
use publishers::recorder::{Recording, incarnation_file};

const ROUTE: &str = "configs/routes/apartment_tour.toml";

/// Every message of `topic` in the recordings `<stem>.mcap`, `<stem>.1.mcap`, … of `dir`, in order.
fn recorded<T: publishers::Message>(dir: &Path, stem: &str, topic: &str) -> Vec<T> {
    publishers::recorder::run_messages(dir, stem, topic)
        .into_iter()
        .map(|(_, m)| m)
        .collect()
}

fn json_file(path: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap()
}

fn speed(g: &GroundTruth) -> f64 {
    g.twist[0].hypot(g.twist[1]) + g.twist[2].abs() * 0.17
}

#[test]
fn lockstep_run_is_bit_identical_to_in_process_and_reaches_waypoints() {
    let explore_dir = run_dir("identity-explore");
    let out = Command::new(swivel())
        .args([
            "explore",
            "--duration",
            "30",
            "--route",
            ROUTE,
            "--json",
            "--out",
        ])
        .arg(&explore_dir)
        .stderr(Stdio::null())
        .output()
        .expect("run swivel explore");
    assert!(out.status.success(), "swivel explore failed");
    let explore: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();

    let dir = run_dir("identity-run");
    let mut run = start_run(&dir, &["--duration", "30", "--route", ROUTE]);
    assert_eq!(wait_exit(&mut run), Some(0), "swivel run failed");
    let control = json_file(&dir.join("control.json"));
    assert_eq!(control["executive"], "multi-process lockstep");
    assert_eq!(control["ticks"], 3000);
    assert_eq!(explore["control_ticks"], 3000);
    assert_eq!(
        control["output_hash"], explore["control_hash"],
        "the three-process lockstep run's control outputs differ from the in-process run's"
    );
    // The simulator and the planner processes recorded what the in-process run recorded.
    for file in ["sim.mcap", "planner.mcap"] {
        let a = std::fs::read(explore_dir.join(file)).unwrap();
        let b = std::fs::read(dir.join(file)).unwrap();
        assert!(a == b, "{file} differs between the executives");
    }

    // The robot really drove the route: the true trajectory passes the first waypoints.
    let truth: Vec<GroundTruth> = recorded(&dir, "sim", "ground_truth");
    assert_eq!(truth.len(), 3000, "one ground truth per 10 ms");
    let route = planner::route::Route::load(Path::new(ROUTE)).unwrap();
    let visited = route
        .waypoints
        .iter()
        .take_while(|w| {
            truth
                .iter()
                .any(|g| (g.pose[0] - w.position[0]).hypot(g.pose[1] - w.position[1]) < 0.25)
        })
        .count();
    assert!(
        visited >= 3,
        "only the first {visited} route waypoints were reached in 30 s"
    );
    assert!(explore["waypoints_visited"].as_u64().unwrap() >= 3);
}

/// Waits until the run in `dir` has recorded `n` ground-truth samples (at most
/// [`common::PATIENCE`]).
fn wait_for_ground_truth(dir: &Path, n: usize) {
    let start = std::time::Instant::now();
    while recorded::<GroundTruth>(dir, "sim", "ground_truth").len() < n {
        assert!(
            start.elapsed() < common::PATIENCE,
            "the run does not advance"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// The plan id and waypoint index of the last status rt-core's first incarnation recorded.
fn last_status(dir: &Path) -> Option<(u64, u32)> {
    let first = vec![incarnation_file(dir, "control", 0)];
    publishers::recorder::last_recorded::<ControlStatus>(&first, "control/status")
        .map(|s| (s.plan_id, s.waypoint_index))
}

/// Starts a 40 s lockstep run, kills `name` with SIGKILL once the run is a few seconds in, and
/// waits for the run to complete; returns the run directory. While a member is gone the sim runs
/// at wall-clock pace, so the 1 s restart delay is about 1 s of simulated time.
fn run_and_kill(name: &str) -> std::path::PathBuf {
    run_and_kill_when(name, |_| true)
}

/// [`run_and_kill`], once `ready(dir)` also holds (polled, at most [`common::PATIENCE`]).
fn run_and_kill_when(name: &str, ready: impl Fn(&Path) -> bool) -> std::path::PathBuf {
    let dir = run_dir(&format!("kill-{name}"));
    // A 1 s restart delay: long enough for the stale-input and watchdog stops to show.
    let mut run = start_run(
        &dir,
        &[
            "--duration",
            "40",
            "--route",
            ROUTE,
            "--restart-delay-ms",
            "1000",
        ],
    );
    let p = wait_all_running(&dir);
    // Let the run get going: the sim has recorded a few seconds of ground truth.
    wait_for_ground_truth(&dir, 300);
    let start = std::time::Instant::now();
    while !ready(&dir) {
        assert!(
            start.elapsed() < common::PATIENCE,
            "never ready to kill {name}"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let pid = child(&p, name)["pid"].as_u64().unwrap();
    common::signal(pid, libc::SIGKILL);
    assert_eq!(wait_exit(&mut run), Some(0), "the run did not complete");
    let p = common::processes(&dir).unwrap();
    assert_eq!(
        child(&p, name)["restarts"],
        1,
        "{name} was not restarted once"
    );
    for other in ["sim-bridge", "rt-core", "planner"] {
        if other != name {
            assert_eq!(child(&p, other)["restarts"], 0, "{other} restarted too");
        }
    }
    let events = std::fs::read_to_string(dir.join("events.log")).unwrap();
    assert!(
        events.contains(&format!("{name}: exited signal 9")),
        "{events}"
    );
    dir
}

/// The first ground truth at or after `t_ns`.
fn truth_at(truth: &[GroundTruth], t_ns: u64) -> &GroundTruth {
    truth
        .iter()
        .find(|g| g.header.stamp_ns >= t_ns)
        .expect("ground truth after the instant")
}

#[test]
fn rt_core_killed_in_lockstep_the_watchdog_stops_the_robot_and_the_restart_drives_on() {
    // Killed on the route's third waypoint or later, so that a restart at waypoint 0 shows.
    let dir = run_and_kill_when("rt-core", |d| last_status(d).is_some_and(|(_, i)| i >= 2));
    let commands: Vec<MotorCommand> = recorded(&dir, "sim", "cmd/motors");
    // The restarted rt-core numbers its commands from 0 again.
    let restart = commands
        .windows(2)
        .position(|w| w[1].header.seq < w[0].header.seq)
        .expect("commands of a restarted rt-core");
    let last_old = commands[restart].header.stamp_ns;
    let first_new = commands[restart + 1].header.stamp_ns;
    let truth: Vec<GroundTruth> = recorded(&dir, "sim", "ground_truth");
    let stopped = truth_at(&truth, last_old + 110_000_000);
    assert!(
        stopped.header.stamp_ns < first_new,
        "rt-core was back within 110 ms of simulated time: no gap to test"
    );
    assert!(
        speed(stopped) < 1e-9,
        "robot still moving 110 ms after the last command: {:?}",
        stopped.twist
    );
    // ... and it drives again under the restarted controller.
    assert!(
        truth
            .iter()
            .filter(
                |g| g.header.stamp_ns > first_new && g.header.stamp_ns < first_new + 5_000_000_000
            )
            .any(|g| speed(g) > 0.01),
        "did not move again within 5 s of the restart"
    );
    assert!(dir.join("control.1.json").is_file());

    // Issue 18 item 2: the restarted follower takes the plan up at the waypoint the first
    // incarnation last recorded, never back at the route's start.
    let (plan, index) = last_status(&dir).unwrap();
    assert!(index >= 2);
    let resumed: Vec<ControlStatus> = Recording::open(incarnation_file(&dir, "control", 1))
        .unwrap()
        .messages
        .iter()
        .filter(|m| m.topic == "control/status")
        .map(|m| bytemuck::pod_read_unaligned::<ControlStatus>(&m.payload))
        .filter(|s| s.plan_id == plan)
        .collect();
    assert_eq!(
        resumed.first().map(|s| s.waypoint_index),
        Some(index),
        "the restart took plan {plan} up elsewhere"
    );
    assert!(resumed.iter().all(|s| s.waypoint_index >= index));

    // Both incarnations replay: the killed one up to its last complete tick (SIGKILL leaves no
    // footer), the restarted one in full from its own first keyframe.
    let out = Command::new(swivel())
        .args(["replay", "--json"])
        .arg(&dir)
        .output()
        .expect("run swivel replay");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    let r: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(r["identical"], true, "{r}");
    let files = r["files"].as_array().unwrap();
    assert_eq!(files.len(), 2, "{r}");
    assert_eq!(files[0]["end"], "truncated", "{r}");
    assert_eq!(files[1]["end"], "complete", "{r}");
    assert_eq!(files[1]["incarnation"], 1);
    assert!(files[0]["ticks"].as_u64().unwrap() > 100, "{r}");
    assert!(files[1]["ticks"].as_u64().unwrap() > 1000, "{r}");
    assert!(stderr.contains("truncated at byte"), "{stderr}");
}

#[test]
fn planner_killed_in_lockstep_the_robot_holds_then_resumes() {
    let dir = run_and_kill("planner");
    // The obstacles rt-core consumed (its recording is complete): a gap where the planner was gone.
    let obstacles: Vec<Obstacles> = recorded(&dir, "control", "obstacles");
    let gap = obstacles
        .windows(2)
        .find(|w| w[1].header.stamp_ns - w[0].header.stamp_ns > 600_000_000)
        .expect("a gap in the obstacle stream longer than the 0.5 s stale timeout");
    let (last_old, first_new) = (gap[0].header.stamp_ns, gap[1].header.stamp_ns);
    let truth: Vec<GroundTruth> = recorded(&dir, "sim", "ground_truth");
    // Stale after 0.5 s (rt.stale.obstacles), zero command, wheels stopped within 100 ms.
    let held = truth_at(&truth, last_old + 600_000_000);
    assert!(held.header.stamp_ns < first_new);
    assert!(
        speed(held) < 1e-3,
        "robot moving 0.1 s after the planner's inputs went stale: {:?}",
        held.twist
    );
    let later: Vec<&GroundTruth> = truth
        .iter()
        .filter(|g| g.header.stamp_ns > first_new)
        .collect();
    assert!(later.iter().any(|g| speed(g) > 0.01), "never moved again");
    // The restarted planner continued the tour with a new plan id, not plan 1.
    let plans: Vec<publishers::msg::plan::Plan> = recorded(&dir, "control", "plan");
    let after: Vec<_> = plans
        .iter()
        .filter(|p| p.header.stamp_ns >= first_new)
        .collect();
    assert!(after.first().is_some_and(|p| p.plan_id > 1));
}

#[test]
fn sim_killed_in_lockstep_resumes_where_it_stopped_at_rest() {
    let dir = run_and_kill("sim-bridge");
    let first: Vec<GroundTruth> = recorded(&incarnation_dir(&dir, 0), "sim", "ground_truth");
    let second: Vec<GroundTruth> = recorded(&incarnation_dir(&dir, 1), "sim", "ground_truth");
    let (last, resumed) = (first.last().unwrap(), second.first().unwrap());
    assert!(
        resumed.header.stamp_ns > last.header.stamp_ns,
        "the restarted sim's clock went back"
    );
    let moved = (resumed.pose[0] - last.pose[0]).hypot(resumed.pose[1] - last.pose[1]);
    assert!(
        moved < 0.02,
        "resumed {moved} m from the last recorded pose"
    );
    // At rest at the resume instant; one sample later it may have begun to accelerate.
    assert!(speed(resumed) < 0.05, "resumed moving: {:?}", resumed.twist);
    assert!(second.iter().any(|g| speed(g) > 0.01), "never moved again");
    let end = second.last().unwrap().header.stamp_ns;
    assert_eq!(end, 40_000_000_000, "the run ends at its duration");
}

/// A view of `dir` holding only incarnation `k`'s sim recording, for [`recorded`].
fn incarnation_dir(dir: &Path, k: u32) -> std::path::PathBuf {
    let view = dir.join(format!("sim-incarnation-{k}"));
    std::fs::create_dir_all(&view).unwrap();
    std::fs::copy(
        incarnation_file(dir, "sim", k),
        incarnation_file(&view, "sim", 0),
    )
    .unwrap();
    view
}

/// The control hash of `swivel explore` (in-process lockstep) for `seed`, `duration_s`.
fn explore_hash(seed: &str, duration_s: &str) -> String {
    let dir = run_dir(&format!("alone-{seed}"));
    let out = Command::new(swivel())
        .args([
            "explore",
            "--duration",
            duration_s,
            "--route",
            ROUTE,
            "--seed",
            seed,
        ])
        .args(["--json", "--out"])
        .arg(&dir)
        .stderr(Stdio::null())
        .output()
        .expect("run swivel explore");
    assert!(out.status.success(), "swivel explore failed");
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    summary["control_hash"].as_str().unwrap().to_owned()
}

#[test]
fn two_lockstep_runs_at_once_give_what_each_gives_alone() {
    let (dir_a, dir_b) = (run_dir("together-1"), run_dir("together-2"));
    let args = |seed| ["--duration", "10", "--route", ROUTE, "--seed", seed];
    let mut a = start_run(&dir_a, &args("1"));
    let mut b = start_run(&dir_b, &args("2"));
    assert_eq!(wait_exit(&mut a), Some(0));
    assert_eq!(wait_exit(&mut b), Some(0));
    let hash = |dir: &Path| json_file(&dir.join("control.json"))["output_hash"].clone();
    let (alone_a, alone_b) = (explore_hash("1", "10"), explore_hash("2", "10"));
    assert_ne!(
        alone_a, alone_b,
        "the seed changes nothing: the comparison proves nothing"
    );
    assert_eq!(
        hash(&dir_a),
        alone_a.as_str(),
        "run 1 differs when run next to run 2"
    );
    assert_eq!(
        hash(&dir_b),
        alone_b.as_str(),
        "run 2 differs when run next to run 1"
    );
}

/// Issue 18's first drill: a 20 s lockstep run in which sim-bridge (the time master), rt-core and
/// the planner are each stopped (SIGSTOP) for 2 s, one after the other, then continued. While the
/// master is stopped the members wait without ticks and repeat their last reply; repeating the
/// hello pushed the `Done` the stopped master had yet to read out of its 4-sample queue after 1 s,
/// and all three then waited on each other for ever. Now the run completes, nothing restarts, and
/// its control outputs are bit-identical to the in-process run's: a stall costs time, not
/// determinism.
#[test]
fn each_process_stopped_for_2_s_in_lockstep_the_run_completes_unchanged() {
    let dir = run_dir("stall");
    let mut run = start_run(&dir, &["--duration", "20", "--route", ROUTE]);
    let p = wait_all_running(&dir);
    wait_for_ground_truth(&dir, 100);
    for name in ["sim-bridge", "rt-core", "planner"] {
        let pid = child(&p, name)["pid"].as_u64().unwrap();
        common::signal(pid, libc::SIGSTOP);
        std::thread::sleep(Duration::from_secs(2));
        common::signal(pid, libc::SIGCONT);
        std::thread::sleep(Duration::from_millis(300));
    }
    // A deadlock shows as `wait_exit` running out of patience.
    assert_eq!(wait_exit(&mut run), Some(0), "the run did not complete");
    let p = common::processes(&dir).unwrap();
    for name in ["sim-bridge", "rt-core", "planner"] {
        assert_eq!(child(&p, name)["restarts"], 0, "{name} was restarted");
    }
    let control = json_file(&dir.join("control.json"));
    assert_eq!(control["ticks"], 2000, "{control}");
    assert_eq!(
        control["output_hash"].as_str().unwrap(),
        explore_hash("1", "20"),
        "the stalls changed the run"
    );
}
