//! `swivel explore`: one run in the in-process lockstep executive, the README's main job. The
//! planner explores (SLAM + iRotate) unless `--route FILE` makes it follow a route.
//!
//! Writes into the run directory: `config.toml` (resolved), `control.mcap` (every control tick:
//! inputs, outputs, record), `sim.mcap` (every simulator topic and the commands taken) and
//! `planner.mcap` (every planner topic), byte for byte what `swivel run`'s processes record, minus
//! the topics named in `--no-record-topics`, and none of the three with `--no-record`;
//! `ground_truth.tum` (the camera's true trajectory, TUM), `truth.csv`
//! (true pose, path length and rotations every 100 ms) and `summary.json`; exploring, also the
//! planner's `map.pgm` + `map.yaml`, `slam.tum`, `loops.csv`, `plans.csv`, `map_samples.csv`, and
//! the evaluation's `metrics.json`, `series.csv` (2 s buckets), `map.png` and plots (through
//! [`crate::evaluation`]); in route mode `route.toml`. With `--json` the summary is also the one JSON object on stdout. A live progress
//! line goes to stderr when it is a terminal.

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use model::grid::OccupancyGrid;
use planner::active::ActivePlanner;
use planner::active::outputs::write_run_outputs;
use planner::process::PlannerProcess;
use planner::recording::PlannerRecording;
use publishers::msg::control::ControlState;
use publishers::msg::ground_truth::GroundTruth;
use publishers::transport::RunId;
use rt_core::executive::{DEFAULT_RING_BYTES, RecordedClock, RecordingInfo, TickRecorder};
use serde::Serialize;
use sim_bridge::recording::SimRecorder;

use super::out_dir::OutArgs;
use super::record_topics::RecordTopics;
use super::scene::{Scene, SceneArgs};
use super::{EXIT_BAD_INPUT, EXIT_RUNTIME, say};
use crate::lockstep::{LockstepRun, PlannerMode};

/// Run the robot in the in-process lockstep executive (simulated time, deterministic)
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    scene: SceneArgs,
    #[command(flatten)]
    dir: OutArgs,
    /// Write no recording (`control.mcap`, `sim.mcap`, `planner.mcap`: about 10, 18 and 1 MB per
    /// simulated minute); a sweep's trials run this way
    #[arg(long)]
    no_record: bool,
    /// Topics left out of sim.mcap and planner.mcap, comma-separated (e.g. scan,camera)
    #[arg(long, value_name = "LIST")]
    no_record_topics: Option<String>,
}

/// What a run did, as `summary.json` and `--json` print it.
#[derive(Debug, Serialize)]
pub struct Summary {
    pub run_dir: String,
    pub executive: &'static str,
    /// `explore` or `route`.
    pub mode: &'static str,
    pub world: String,
    /// The route file in route mode.
    pub route: Option<String>,
    pub seed: u64,
    /// The requested duration, s.
    pub duration_s: f64,
    /// Simulated time actually run, s.
    pub simulated_s: f64,
    /// Why the run ended: `duration`, `exploration complete (…)` or `route complete`.
    pub end_reason: String,
    pub control_ticks: u64,
    /// FNV-1a over every published command, state and status: equal across executives.
    pub control_hash: String,
    /// Route mode: route waypoints the robot's true position came within the reach tolerance of.
    pub waypoints_visited: Option<usize>,
    pub waypoints: Option<usize>,
    /// Waypoints the control node reported reached.
    pub waypoints_reached: u64,
    pub path_length_m: f64,
    pub collisions: u64,
    /// Where each collision happened: [t s, x m, y m] of the true pose.
    pub collision_at: Vec<[f64; 3]>,
    /// Exploring: the planner's counts.
    pub planner: Option<PlannerSummary>,
    /// Exploring: the metrics of `metrics.json`.
    pub metrics: Option<eval::RunMetrics>,
    pub recorder_dropped: u64,
    pub wall_s: f64,
    pub realtime_factor: f64,
}

/// The exploring planner's counts over a run.
#[derive(Debug, Serialize)]
pub struct PlannerSummary {
    pub keyframes: u64,
    pub closures_visual: u32,
    pub closures_proximity: u32,
    pub closures_rejected: u64,
    pub fixes_sent: u64,
    pub plans_sent: u64,
    /// Stalls (no progress for 20 s) the planner treated as OSCILLATING.
    pub stalls: u64,
    pub slam_errors: u64,
    pub explorer_errors: u64,
    pub last_error: Option<String>,
    pub explorer: planner::explore::ExplorerCounters,
}

pub fn run(args: &Args) -> ExitCode {
    let resolved = args.scene.resolve().and_then(|scene| {
        let topics = RecordTopics::parse(args.no_record_topics.as_deref())?;
        Ok((scene, topics))
    });
    let (scene, topics) = match resolved {
        Ok(ready) => ready,
        Err(message) => {
            say(&format!("swivel explore: {message}"));
            return ExitCode::from(EXIT_BAD_INPUT);
        }
    };
    let record = (!args.no_record).then_some(&topics);
    if let Some(out) = &args.dir.out
        && let Err(message) = super::out_dir::ready(out, args.dir.force)
    {
        say(&format!("swivel explore: {message}"));
        return ExitCode::from(EXIT_BAD_INPUT);
    }
    match explore(&scene, &args.scene.world, args.dir.out.as_deref(), record) {
        Ok(summary) => {
            say(&closing_line(&summary));
            if args.dir.json {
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

fn closing_line(s: &Summary) -> String {
    let mut line = format!(
        "swivel explore: {:.0} s simulated in {:.1} s ({:.0}x), {}, {:.1} m driven, {} collisions",
        s.simulated_s, s.wall_s, s.realtime_factor, s.end_reason, s.path_length_m, s.collisions
    );
    if let Some(m) = &s.metrics {
        line += &format!(
            "; explored {:.0} % of the free area, BAC {:.3}, ATE {:.3} m, {} closures ({:.3}/m)",
            100.0 * m.explored.free_coverage.unwrap_or(0.0),
            m.bac.bac,
            m.ate.rmse,
            m.loop_closures,
            m.loops_per_metre.unwrap_or(0.0)
        );
    }
    if let (Some(v), Some(n)) = (s.waypoints_visited, s.waypoints) {
        line += &format!("; {v} of {n} waypoints visited");
    }
    line + &format!("; control hash {} -> {}", s.control_hash, s.run_dir)
}

fn explore(
    scene: &Scene,
    world_name: &str,
    out: Option<&Path>,
    record: Option<&RecordTopics>,
) -> Result<Summary, String> {
    let run = RunId::unique("explore").map_err(|e| e.to_string())?;
    let dir = out.map_or_else(
        || PathBuf::from("runs").join(run.as_str()),
        Path::to_path_buf,
    );
    std::fs::create_dir_all(&dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let write = |name: &str, text: &str| {
        model::regular_file::write_regular(dir.join(name), text)
            .map_err(|e| format!("cannot write {}: {e}", dir.join(name).display()))
    };
    write("config.toml", &scene.config.to_toml_string())?;
    let mode = match &scene.route {
        Some(route) => {
            write("route.toml", &route.text)?;
            PlannerMode::Route(route.route.clone())
        }
        None => PlannerMode::Explore,
    };

    let recording = dir.join("control.mcap");
    let (recorder, handle) = if record.is_some() {
        let start = [scene.start.x, scene.start.y, scene.start.yaw];
        let info = RecordingInfo::new(&scene.config, RecordedClock::Simulated, start, 0.0, 0);
        let (recorder, handle) = TickRecorder::start(&recording, DEFAULT_RING_BYTES, &info)
            .map_err(|e| format!("{}: {e}", recording.display()))?;
        (Some(recorder), Some(handle))
    } else {
        (None, None)
    };
    let mut lockstep = LockstepRun::new(
        &scene.config,
        &scene.world,
        scene.start,
        scene.seed,
        mode,
        recorder,
    )
    .map_err(|e| e.to_string())?;
    if let Some(topics) = record {
        let sim = dir.join("sim.mcap");
        let planner = dir.join("planner.mcap");
        lockstep.record(
            Some(
                SimRecorder::create(&sim, topics.sim(), true)
                    .map_err(|e| format!("{}: {e}", sim.display()))?,
            ),
            Some(
                PlannerRecording::create(&planner, topics.planner(), false)
                    .map_err(|e| format!("{}: {e}", planner.display()))?,
            ),
        );
    }

    let steps = (scene.duration_s * 1000.0).round() as u64;
    let mut truth: Vec<GroundTruth> = Vec::with_capacity((steps / 10 + 1) as usize);
    let mut reached = Reached::default();
    let mut progress = Progress::new(scene.world.grid());
    let mut estimates =
        crate::consistency::StateObserver::new(lockstep.transport()).map_err(|e| e.to_string())?;
    let started = Instant::now();
    let mut end_reason = "duration".to_owned();
    for _ in 1..=steps {
        let out = lockstep.step().map_err(|e| e.to_string())?;
        if let Some(gt) = out.ground_truth {
            truth.push(gt);
        }
        estimates.step().map_err(|e| e.to_string())?;
        if out.control.is_some() {
            reached.see(lockstep.control().last_status());
        }
        progress.show(&lockstep, &started);
        if lockstep.planner().done() {
            end_reason = match lockstep.planner() {
                PlannerProcess::Explore(p) => format!(
                    "exploration complete ({})",
                    p.planner().finished().map_or("", |f| f.as_str())
                ),
                PlannerProcess::Route(_) => "route complete".to_owned(),
            };
            break;
        }
    }
    progress.clear();
    let wall_s = started.elapsed().as_secs_f64();
    let now_ns = lockstep.now_ns();
    let hash = *lockstep.control().output_hash();
    let recorder_dropped = lockstep.control().recorder_dropped();
    let collisions = lockstep.sim().node().counters().collisions;

    crate::evaluation::write_truth_files(&dir, &truth)?;
    // The control node's safety interventions and command smoothness, for metrics.json.
    let totals = lockstep.control().node().totals();
    write(
        rt_core::safety::CONTROL_COUNTERS_JSON,
        &(serde_json::to_string_pretty(&totals).map_err(|e| e.to_string())? + "\n"),
    )?;
    // The estimators against the truth, for metrics.json.
    crate::consistency::write_estimator_consistency(
        &dir,
        &crate::consistency::estimator_consistency(&truth, &estimates.into_estimates()),
    )?;
    let path_length_m = path_length(&truth);

    let (planner, metrics) = match lockstep.planner_mut() {
        PlannerProcess::Explore(p) => {
            let node = p.planner_mut();
            write_run_outputs(node, now_ns, &dir).map_err(|e| e.to_string())?;
            let metrics = crate::evaluation::evaluate(&dir, scene.world.grid(), scene.duration_s)?;
            (Some(planner_summary(node)), Some(metrics))
        }
        PlannerProcess::Route(_) => (None, None),
    };
    lockstep.finish_recordings().map_err(|e| e.to_string())?;
    drop(lockstep);
    if let Some(handle) = handle {
        handle
            .finish()
            .map_err(|e| format!("{}: {e}", recording.display()))?;
    }

    let tolerance = scene.config.nmpc.dist_tolerance;
    let simulated_s = now_ns as f64 * 1e-9;
    let summary = Summary {
        run_dir: dir.display().to_string(),
        executive: "in-process lockstep",
        mode: if scene.route.is_some() {
            "route"
        } else {
            "explore"
        },
        world: world_name.to_owned(),
        route: scene.route.as_ref().map(|r| r.source.clone()),
        seed: scene.seed,
        duration_s: scene.duration_s,
        simulated_s,
        end_reason,
        control_ticks: hash.ticks(),
        control_hash: hash.hex(),
        waypoints_visited: scene
            .route
            .as_ref()
            .map(|r| visited(&r.route, &truth, tolerance)),
        waypoints: scene.route.as_ref().map(|r| r.route.waypoints.len()),
        waypoints_reached: reached.count,
        path_length_m,
        collisions,
        collision_at: collision_places(&truth),
        planner,
        metrics,
        recorder_dropped,
        wall_s,
        realtime_factor: simulated_s / wall_s.max(1e-9),
    };
    let json = serde_json::to_string_pretty(&summary).map_err(|e| e.to_string())?;
    write("summary.json", &json)?;
    Ok(summary)
}

fn planner_summary(node: &ActivePlanner) -> PlannerSummary {
    let (visual, proximity) = node.slam().accepted_closures();
    let rejected = node
        .slam()
        .closures()
        .iter()
        .filter(|c| !c.accepted)
        .count() as u64;
    let errors = node.stage_errors();
    PlannerSummary {
        keyframes: node.slam().keyframes().count() as u64,
        closures_visual: visual,
        closures_proximity: proximity,
        closures_rejected: rejected,
        fixes_sent: node.fixes_sent(),
        plans_sent: node.plans_sent(),
        stalls: node.stalls(),
        slam_errors: errors.slam,
        explorer_errors: errors.explorer,
        last_error: node.last_error().map(str::to_owned),
        explorer: node.explorer().counters(),
    }
}

/// The live progress line on stderr (only when it is a terminal): simulated time, explored
/// share, keyframes and loop closures, at most five times a second.
struct Progress {
    enabled: bool,
    /// The ground truth's known area, m²: the denominator of the live explored share.
    truth_area_m2: f64,
    last_wall: Option<Instant>,
}

impl Progress {
    fn new(truth: &OccupancyGrid) -> Self {
        let c = truth.counts();
        Self {
            enabled: std::io::stderr().is_terminal(),
            truth_area_m2: (c.free + c.occupied) as f64 * truth.cell_area(),
            last_wall: None,
        }
    }

    fn show(&mut self, run: &LockstepRun, started: &Instant) {
        if !self.enabled
            || self
                .last_wall
                .is_some_and(|t| t.elapsed().as_millis() < 200)
        {
            return;
        }
        self.last_wall = Some(Instant::now());
        let t = run.now_ns() as f64 * 1e-9;
        let detail = match run.planner() {
            PlannerProcess::Explore(p) => {
                let node = p.planner();
                let known = node.series().last().map_or(0.0, |s| s.known_area_m2);
                let (visual, proximity) = node.slam().accepted_closures();
                format!(
                    "explored {:3.0} %  keyframes {:5}  loop closures {:4}",
                    100.0 * known / self.truth_area_m2.max(1e-9),
                    node.slam().keyframes().count(),
                    visual + proximity
                )
            }
            PlannerProcess::Route(_) => "route mode".to_owned(),
        };
        let _ = write!(
            std::io::stderr().lock(),
            "\r\x1b[2Kswivel explore: {t:6.1} s  {detail}  ({:.1} s wall)",
            started.elapsed().as_secs_f64()
        );
    }

    fn clear(&self) {
        if self.enabled && self.last_wall.is_some() {
            let _ = write!(std::io::stderr().lock(), "\r\x1b[2K");
        }
    }
}

/// [t, x, y] of every ground-truth sample at which the collision counter went up.
fn collision_places(truth: &[GroundTruth]) -> Vec<[f64; 3]> {
    truth
        .windows(2)
        .filter(|w| w[1].collisions > w[0].collisions)
        .map(|w| {
            [
                w[1].header.stamp_ns as f64 * 1e-9,
                w[1].pose[0],
                w[1].pose[1],
            ]
        })
        .collect()
}

/// Planar true path length, m (every ground-truth sample).
fn path_length(truth: &[GroundTruth]) -> f64 {
    truth
        .windows(2)
        .map(|w| (w[1].pose[0] - w[0].pose[0]).hypot(w[1].pose[1] - w[0].pose[1]))
        .sum()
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
