//! `swivel explore`: one run in the in-process lockstep executive, the README's main job. Until the
//! exploring planner lands the planner runs in route mode, following the world's shipped route (or
//! `--route FILE`).
//!
//! Writes into the run directory: `config.toml` (resolved), `route.toml`, `control.mcap` (every
//! control tick: inputs, outputs, record), `ground_truth.tum` (the camera's true trajectory, TUM)
//! and `summary.json`; with `--json` the summary is also the one JSON object on stdout.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use publishers::msg::control::ControlState;
use publishers::msg::ground_truth::GroundTruth;
use publishers::transport::RunId;
use rt_core::executive::{DEFAULT_RING_BYTES, TickRecorder};
use serde::Serialize;
use sim_bridge::ground_truth::{TumFrame, write_tum};

use super::scene::{Scene, SceneArgs};
use super::{EXIT_BAD_INPUT, EXIT_RUNTIME, say};
use crate::lockstep::LockstepRun;

/// Run the robot in the in-process lockstep executive (simulated time, deterministic)
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    scene: SceneArgs,
    /// Run directory; default runs/<run-id>
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Print the summary as one JSON object on stdout
    #[arg(long)]
    json: bool,
}

/// What a run did, as `summary.json` and `--json` print it.
#[derive(Debug, Serialize)]
pub struct Summary {
    pub run_dir: String,
    pub executive: &'static str,
    pub world: String,
    pub route: String,
    pub seed: u64,
    pub duration_s: f64,
    pub control_ticks: u64,
    /// FNV-1a over every published command, state and status: equal across executives.
    pub control_hash: String,
    /// Route waypoints the robot's true position came within the reach tolerance of.
    pub waypoints_visited: usize,
    pub waypoints: usize,
    /// Waypoints the control node reported reached.
    pub waypoints_reached: u64,
    pub path_length_m: f64,
    pub collisions: u64,
    pub recorder_dropped: u64,
    pub wall_s: f64,
    pub realtime_factor: f64,
}

pub fn run(args: &Args) -> ExitCode {
    let scene = match args.scene.resolve() {
        Ok(scene) => scene,
        Err(message) => {
            say(&format!("swivel explore: {message}"));
            return ExitCode::from(EXIT_BAD_INPUT);
        }
    };
    match explore(&scene, &args.scene.world, args.out.as_deref()) {
        Ok(summary) => {
            say(&format!(
                "swivel explore: {:.0} s in {:.1} s ({:.0}x), {} of {} waypoints visited, \
                 control hash {} -> {}",
                summary.duration_s,
                summary.wall_s,
                summary.realtime_factor,
                summary.waypoints_visited,
                summary.waypoints,
                summary.control_hash,
                summary.run_dir
            ));
            if args.json {
                let line = serde_json::to_string(&summary).unwrap_or_default();
                let _ = writeln!(std::io::stdout().lock(), "{line}");
            }
            ExitCode::SUCCESS
        }
        Err(message) => {
            say(&format!("swivel explore: {message}"));
            ExitCode::from(EXIT_RUNTIME)
        }
    }
}

fn explore(scene: &Scene, world_name: &str, out: Option<&Path>) -> Result<Summary, String> {
    let run = RunId::unique("explore").map_err(|e| e.to_string())?;
    let dir = out.map_or_else(
        || PathBuf::from("runs").join(run.as_str()),
        Path::to_path_buf,
    );
    std::fs::create_dir_all(&dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let write = |name: &str, text: &str| {
        std::fs::write(dir.join(name), text)
            .map_err(|e| format!("cannot write {}: {e}", dir.join(name).display()))
    };
    write("config.toml", &scene.config.to_toml_string())?;
    write("route.toml", &scene.route_text)?;

    let recording = dir.join("control.mcap");
    let (recorder, handle) = TickRecorder::start(&recording, DEFAULT_RING_BYTES)
        .map_err(|e| format!("{}: {e}", recording.display()))?;
    let mut lockstep = LockstepRun::new(
        &scene.config,
        &scene.world,
        scene.start,
        scene.seed,
        scene.route.clone(),
        Some(recorder),
    )
    .map_err(|e| e.to_string())?;

    let steps = (scene.duration_s * 1000.0).round() as u64;
    let progress_every = 60_000;
    let mut truth: Vec<GroundTruth> = Vec::with_capacity((steps / 10 + 1) as usize);
    let mut reached = Reached::default();
    let started = Instant::now();
    for n in 1..=steps {
        let out = lockstep.step().map_err(|e| e.to_string())?;
        if let Some(gt) = out.ground_truth {
            truth.push(gt);
        }
        if out.control.is_some() {
            reached.see(lockstep.control().last_status());
        }
        if n % progress_every == 0 {
            say(&format!(
                "swivel explore: {:.0} s simulated, {:.1} s wall",
                n as f64 / 1000.0,
                started.elapsed().as_secs_f64()
            ));
        }
    }
    let wall_s = started.elapsed().as_secs_f64();
    let hash = *lockstep.control().output_hash();
    let recorder_dropped = lockstep.control().recorder_dropped();
    let collisions = lockstep.sim().node().counters().collisions;
    drop(lockstep);
    handle
        .finish()
        .map_err(|e| format!("{}: {e}", recording.display()))?;

    let tum = dir.join("ground_truth.tum");
    let mut file = std::io::BufWriter::new(
        std::fs::File::create(&tum).map_err(|e| format!("{}: {e}", tum.display()))?,
    );
    write_tum(&mut file, &truth, TumFrame::Camera)
        .and_then(|()| file.flush())
        .map_err(|e| format!("{}: {e}", tum.display()))?;

    let tolerance = scene.config.nmpc.dist_tolerance;
    let summary = Summary {
        run_dir: dir.display().to_string(),
        executive: "in-process lockstep",
        world: world_name.to_owned(),
        route: scene.route_source.clone(),
        seed: scene.seed,
        duration_s: scene.duration_s,
        control_ticks: hash.ticks(),
        control_hash: hash.hex(),
        waypoints_visited: visited(&scene.route, &truth, tolerance),
        waypoints: scene.route.waypoints.len(),
        waypoints_reached: reached.count,
        path_length_m: path_length(&truth),
        collisions,
        recorder_dropped,
        wall_s,
        realtime_factor: scene.duration_s / wall_s.max(1e-9),
    };
    let json = serde_json::to_string_pretty(&summary).map_err(|e| e.to_string())?;
    write("summary.json", &json)?;
    Ok(summary)
}

/// Counts the waypoints the control node reported reached (each (plan, waypoint) once).
#[derive(Default)]
struct Reached {
    last: Option<(u64, u32)>,
    count: u64,
}

impl Reached {
    fn see(&mut self, status: &publishers::msg::control::ControlStatus) {
        if ControlState::from_wire(status.state) == Some(ControlState::Reached) {
            let key = (status.plan_id, status.waypoint_index);
            if self.last != Some(key) {
                self.last = Some(key);
                self.count += 1;
            }
        }
    }
}

/// Route waypoints the true base position came within `tolerance` of (the control node's own
/// reach test is on its estimate; this is on the truth).
pub fn visited(route: &planner::route::Route, truth: &[GroundTruth], tolerance: f64) -> usize {
    route
        .waypoints
        .iter()
        .filter(|w| {
            truth.iter().any(|g| {
                let dx = g.pose[0] - w.position[0];
                let dy = g.pose[1] - w.position[1];
                dx.hypot(dy) <= tolerance
            })
        })
        .count()
}

fn path_length(truth: &[GroundTruth]) -> f64 {
    truth
        .windows(2)
        .map(|w| (w[1].pose[0] - w[0].pose[0]).hypot(w[1].pose[1] - w[0].pose[1]))
        .sum()
}
