//! `swivel drill`: the fault drills of issue 18's acceptance, on the real binaries. Each drill
//! starts `swivel run` on the apartment tour (lockstep or real time), waits until the simulated
//! run is a few seconds in, hurts one process (kill -9, or SIGSTOP for 2 s or 5 s, then SIGCONT)
//! and judges the run from what it left:
//!
//! - it completed (exit 0, `processes.json` says so) within its duration plus a margin;
//! - when the controller was lost (rt-core killed or stopped), how long after its last command
//!   the robot stood still (the sim's ground truth), and when the planner was lost, how long
//!   after its last obstacle update;
//! - the route went on from where it was: the follower's (plan, waypoint) never went back;
//! - nothing of the run was left in `/dev/shm`.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use publishers::msg::control::{ControlStatus, MotorCommand};
use publishers::msg::ground_truth::GroundTruth;
use publishers::msg::plan::Obstacles;
use publishers::recorder::{Recording, incarnation_file, run_messages as messages};
use publishers::transport::RunId;
use serde::Serialize;

/// The route every drill drives.
pub const ROUTE: &str = include_str!("../../configs/routes/apartment_tour.toml");

/// Below this speed (m/s, plus 0.17 m × |ω|) the robot counts as standing.
const STILL: f64 = 1e-3;

/// Which process a drill hurts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Victim {
    SimBridge,
    RtCore,
    Planner,
}

impl Victim {
    pub const ALL: [Victim; 3] = [Victim::SimBridge, Victim::RtCore, Victim::Planner];

    pub fn name(self) -> &'static str {
        match self {
            Victim::SimBridge => "sim-bridge",
            Victim::RtCore => "rt-core",
            Victim::Planner => "planner",
        }
    }
}

/// What is done to it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Fault {
    /// SIGKILL: the supervisor restarts it.
    Kill,
    /// SIGSTOP for this many seconds, then SIGCONT.
    Stop(u64),
}

impl Fault {
    pub const ALL: [Fault; 3] = [Fault::Kill, Fault::Stop(2), Fault::Stop(5)];

    pub fn label(self) -> String {
        match self {
            Fault::Kill => "kill -9".into(),
            Fault::Stop(s) => format!("SIGSTOP {s} s"),
        }
    }
}

/// One drill.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Drill {
    pub realtime: bool,
    pub victim: Victim,
    pub fault: Fault,
    /// Simulated seconds of the run.
    pub duration_s: u64,
    /// Simulated seconds into the run at which the fault is applied.
    pub at_s: u64,
}

/// What a drill found.
#[derive(Debug, Clone, Serialize)]
pub struct Outcome {
    pub drill: Drill,
    pub run: u32,
    pub exit_code: Option<i32>,
    pub completed: bool,
    /// Restarts `processes.json` counts for the victim.
    pub restarts: u64,
    /// ms from the controller's last command (rt-core) or the planner's last obstacle update
    /// (planner) to the robot standing still; `None` for the sim or when no gap was found.
    pub stopped_after_ms: Option<f64>,
    /// For rt-core killed: how much of its output its recording lost, ms: the newest command the
    /// sim took from it minus the newest command its `control.mcap` holds (issue 18 item 8).
    pub recording_lost_ms: Option<f64>,
    /// The follower's (plan, waypoint) never went back.
    pub route_went_on: bool,
    /// The last waypoint index reached before the run ended.
    pub last_waypoint: Option<u32>,
    /// Files of the run still in `/dev/shm` (and iceoryx2's directory) after it ended.
    pub shm_left: usize,
    pub wall_s: f64,
    /// What went wrong, if anything.
    pub failure: Option<String>,
}

impl Outcome {
    pub fn passed(&self) -> bool {
        self.failure.is_none()
    }
}

/// Runs `drill` (repetition `run`) in `dir` (created), with the `swivel` at `swivel`, the route at
/// `route`; `stop_limit_ms` is the longest the robot may take to stand once its controller is
/// gone.
pub fn run_drill(
    swivel: &Path,
    route: &Path,
    dir: &Path,
    drill: Drill,
    run: u32,
    stop_limit_ms: f64,
) -> Outcome {
    let started = Instant::now();
    let mut outcome = Outcome {
        drill,
        run,
        exit_code: None,
        completed: false,
        restarts: 0,
        stopped_after_ms: None,
        recording_lost_ms: None,
        route_went_on: false,
        last_waypoint: None,
        shm_left: 0,
        wall_s: 0.0,
        failure: None,
    };
    let result = drive(swivel, route, dir, drill, &mut outcome);
    outcome.wall_s = started.elapsed().as_secs_f64();
    let judged = result.and_then(|()| judge(dir, drill, stop_limit_ms, &mut outcome));
    if let Err(e) = judged {
        outcome.failure = Some(e);
    }
    outcome
}

/// Starts the run, applies the fault and waits for the run's end.
fn drive(
    swivel: &Path,
    route: &Path,
    dir: &Path,
    drill: Drill,
    outcome: &mut Outcome,
) -> Result<(), String> {
    let duration = drill.duration_s.to_string();
    let mut cmd = Command::new(swivel);
    cmd.args(["run", "--route"])
        .arg(route)
        .args(["--duration", &duration, "--out"])
        .arg(dir)
        .stdout(Stdio::null())
        .stderr(Stdio::null());
    if drill.realtime {
        cmd.arg("--realtime");
    }
    let mut child = cmd
        .spawn()
        .map_err(|e| format!("cannot start swivel run: {e}"))?;
    // Simulated time runs at about wall pace (real time) or faster (lockstep); a stopped process
    // adds its stop, a restart its backoff. Beyond this the run is hung.
    let patience = Duration::from_secs(drill.duration_s * 3 + 60);
    let deadline = Instant::now() + patience;
    let pid = wait_until(&mut child, deadline, || victim_pid(dir, drill))?;
    match drill.fault {
        Fault::Kill => signal(pid, libc::SIGKILL),
        Fault::Stop(s) => {
            signal(pid, libc::SIGSTOP);
            std::thread::sleep(Duration::from_secs(s));
            signal(pid, libc::SIGCONT);
        }
    }
    loop {
        if let Some(status) = child.try_wait().map_err(|e| e.to_string())? {
            outcome.exit_code = status.code();
            return Ok(());
        }
        if Instant::now() > deadline {
            let _ = child.kill();
            let _ = child.wait();
            return Err(format!(
                "the run did not end within {} s",
                patience.as_secs()
            ));
        }
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// Polls `ready` until it gives a pid, the run ends early, or `deadline`.
fn wait_until(
    child: &mut Child,
    deadline: Instant,
    mut ready: impl FnMut() -> Option<u32>,
) -> Result<u32, String> {
    loop {
        if let Some(pid) = ready() {
            return Ok(pid);
        }
        if let Some(status) = child.try_wait().map_err(|e| e.to_string())? {
            return Err(format!("the run ended ({status}) before the fault"));
        }
        if Instant::now() > deadline {
            let _ = child.kill();
            let _ = child.wait();
            return Err("the run never got to the fault".into());
        }
        std::thread::sleep(Duration::from_millis(50));
    }
}

/// The victim's pid once every child runs and the sim has recorded `at_s` seconds.
fn victim_pid(dir: &Path, drill: Drill) -> Option<u32> {
    let p = processes(dir)?;
    let children = p["children"].as_array()?;
    if children.len() != 3 || !children.iter().all(|c| c["running"] == true) {
        return None;
    }
    let truth: Vec<u64> = messages::<GroundTruth>(dir, "sim", "ground_truth")
        .iter()
        .map(|(t, _)| *t)
        .collect();
    let (first, last) = (truth.first()?, truth.last()?);
    if last - first < drill.at_s * 1_000_000_000 {
        return None;
    }
    let c = children.iter().find(|c| c["name"] == drill.victim.name())?;
    c["pid"].as_u64().map(|p| p as u32)
}

/// Judges the finished run in `dir`.
fn judge(
    dir: &Path,
    drill: Drill,
    stop_limit_ms: f64,
    outcome: &mut Outcome,
) -> Result<(), String> {
    let p = processes(dir).ok_or("no processes.json")?;
    outcome.completed = p["completed"] == true;
    outcome.restarts = p["children"]
        .as_array()
        .and_then(|c| c.iter().find(|c| c["name"] == drill.victim.name()))
        .and_then(|c| c["restarts"].as_u64())
        .unwrap_or(0);
    if let Some(id) = p["run_id"].as_str().and_then(|s| RunId::new(s).ok()) {
        outcome.shm_left = publishers::transport::run_files::run_files(&id)
            .map(|f| f.len())
            .unwrap_or(0);
    }
    let statuses: Vec<(u64, u32)> = messages::<ControlStatus>(dir, "control", "control/status")
        .iter()
        .filter(|(_, s)| s.plan_id != 0)
        .map(|(_, s)| (s.plan_id, s.waypoint_index))
        .collect();
    outcome.route_went_on = statuses.windows(2).all(|w| w[1] >= w[0]);
    outcome.last_waypoint = statuses.last().map(|s| s.1);
    let truth = messages::<GroundTruth>(dir, "sim", "ground_truth");
    outcome.stopped_after_ms = match drill.victim {
        Victim::RtCore => {
            let commands = messages::<MotorCommand>(dir, "sim", "cmd/motors");
            if drill.fault == Fault::Kill {
                outcome.recording_lost_ms = recording_lost_ms(dir, &commands);
            }
            stopped_after(&stamps(&commands), &truth)
        }
        Victim::Planner => {
            let obstacles = messages::<Obstacles>(dir, "control", "obstacles");
            stopped_after(&stamps(&obstacles), &truth)
        }
        Victim::SimBridge => None,
    };

    if outcome.exit_code != Some(0) || !outcome.completed {
        return Err(format!(
            "the run did not complete (exit {:?})",
            outcome.exit_code
        ));
    }
    if drill.fault == Fault::Kill && outcome.restarts != 1 {
        return Err(format!(
            "{} restarted {} times",
            drill.victim.name(),
            outcome.restarts
        ));
    }
    if !outcome.route_went_on {
        return Err("the follower went back along the route".into());
    }
    if outcome.shm_left > 0 {
        return Err(format!("{} files left in /dev/shm", outcome.shm_left));
    }
    let limit = match drill.victim {
        // A stopped lockstep member is alive, so the barrier waits for it: simulated time stands
        // still with it, and nothing moves to be stopped.
        _ if !drill.realtime && drill.fault != Fault::Kill => None,
        Victim::RtCore => Some(stop_limit_ms),
        // The planner's inputs go stale after rt.stale.obstacles (0.5 s), then the same stop.
        Victim::Planner => Some(500.0 + stop_limit_ms),
        Victim::SimBridge => None,
    };
    if let (Some(limit), Some(ms)) = (limit, outcome.stopped_after_ms)
        && ms > limit
    {
        return Err(format!(
            "the robot stood only {ms:.0} ms after it lost its input"
        ));
    }
    // A lost controller always leaves a gap in the commands; a planner restarted within its
    // 0.5 s stale limit leaves none worth stopping for.
    if drill.victim == Victim::RtCore && limit.is_some() && outcome.stopped_after_ms.is_none() {
        return Err("no gap in the commands: was rt-core hurt?".into());
    }
    Ok(())
}

/// The stamp of the last command the sim took from rt-core's first incarnation (a restarted
/// rt-core numbers its commands from 0 again) minus that of the last one `control.mcap` holds.
fn recording_lost_ms(dir: &Path, taken: &[(u64, MotorCommand)]) -> Option<f64> {
    let restart = taken
        .windows(2)
        .position(|w| w[1].1.header.seq < w[0].1.header.seq)?;
    let last_taken = taken[restart].1.header.stamp_ns;
    let path = incarnation_file(dir, "control", 0);
    let recorded = Recording::open(&path).ok()?;
    let last_recorded = recorded
        .messages
        .iter()
        .rev()
        .find(|m| m.topic == "cmd/motors")
        .and_then(|m| bytemuck::try_pod_read_unaligned::<MotorCommand>(&m.payload).ok())?
        .header
        .stamp_ns;
    Some(last_taken.saturating_sub(last_recorded) as f64 * 1e-6)
}

fn stamps<T>(messages: &[(u64, T)]) -> Vec<u64> {
    messages.iter().map(|(t, _)| *t).collect()
}

/// How long after the last message before the longest gap in `stamps` (ms) the robot first
/// stood still, if the gap is longer than 150 ms (a victim's output stops for at least its
/// restart or its stop; the stream's own period is 10 ms, or 100 ms for obstacles).
fn stopped_after(stamps: &[u64], truth: &[(u64, GroundTruth)]) -> Option<f64> {
    let (gap, at) = stamps
        .windows(2)
        .map(|w| (w[1].saturating_sub(w[0]), w[0]))
        .max()?;
    if gap < 150_000_000 {
        return None;
    }
    let still = truth.iter().find(|(t, g)| *t >= at && speed(g) < STILL)?;
    Some((still.0 - at) as f64 * 1e-6)
}

fn speed(g: &GroundTruth) -> f64 {
    g.twist[0].hypot(g.twist[1]) + g.twist[2].abs() * 0.17
}

fn processes(dir: &Path) -> Option<serde_json::Value> {
    let text = std::fs::read_to_string(dir.join("processes.json")).ok()?;
    serde_json::from_str(&text).ok()
}

fn signal(pid: u32, signal: libc::c_int) {
    // SAFETY: kill with a plain pid and signal number.
    unsafe { libc::kill(pid as libc::pid_t, signal) };
}

/// The drill's run directory under `root`.
pub fn drill_dir(root: &Path, drill: &Drill, run: u32) -> PathBuf {
    let mode = if drill.realtime { "rt" } else { "lockstep" };
    let fault = match drill.fault {
        Fault::Kill => "kill".to_owned(),
        Fault::Stop(s) => format!("stop{s}"),
    };
    root.join(format!("{mode}-{}-{fault}-{run}", drill.victim.name()))
}
