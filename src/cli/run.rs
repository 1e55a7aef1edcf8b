//! `swivel run`: the deployed topology, sim-bridge, rt-core and planner as three processes over
//! iceoryx2, under the [`supervisor`](crate::supervisor). Lockstep by default (sim-bridge steps
//! the others through its clock barrier), wall clock with `--realtime`.
//!
//! Without `--route` the planner explores; with it, it follows the route (route mode). Writes into
//! the run directory `config.toml` (resolved), `route.toml` (route mode), `processes.json`,
//! `events.log`, and whatever each process writes there (recordings, latency reports, and in
//! exploration the planner's map, `slam.tum`, `loops.csv`, `plans.csv` and `map_samples.csv`).
//! An exploring run that completed is then evaluated like `swivel explore`'s: the ground truth
//! is read back from sim-bridge's recordings into `ground_truth.tum` and `truth.csv`, and
//! `metrics.json`, `series.csv`, `map.png` and the plots are written (skipped, and said, when the
//! ground truth was not recorded).
//!
//! `--no-record-topics LIST` leaves topics out of `sim.mcap` and `planner.mcap` (each name goes to
//! the process that records it). `--realtime --sensors-from RUN_DIR` is a sensor replay: the
//! sensor player takes sim-bridge's place and publishes the recorded run's sensor topics at their
//! recorded times, rt-core and the planner run live on them on the recorded run's configuration
//! from where its log starts ([`super::sensors_from`]), and the player's exit 0 at the end of the
//! recording completes the run.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use publishers::transport::RunId;
use serde::Serialize;

use super::out_dir::OutArgs;
use super::record_topics::RecordTopics;
use super::scene::{Scene, SceneArgs};
use super::sensors_from::SensorReplay;
use super::{EXIT_BAD_INPUT, EXIT_RUNTIME, say};
use crate::foxglove::live::LiveView;
use crate::supervisor::{ChildSpec, supervise};

/// Run sim-bridge, rt-core and planner as processes over iceoryx2 (lockstep by default)
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    scene: SceneArgs,
    #[command(flatten)]
    dir: OutArgs,
    /// Wall clock (CLOCK_MONOTONIC) instead of the simulation's lockstep barrier
    #[arg(long)]
    realtime: bool,
    /// Delay before a crashed child's first restart, ms (doubles per restart, at most 2 s);
    /// longer delays make fault drills show the stale-input and watchdog stops
    #[arg(long, value_name = "MS", default_value_t = 100)]
    restart_delay_ms: u64,
    /// Replay the sensor topics of an earlier run (its sim.mcap) in real time instead of
    /// simulating: rt-core and the planner run live on them, from where the log starts, on its
    /// config.toml (--config files go over it); --world must be the recorded run's world
    #[arg(long, value_name = "RUN_DIR")]
    sensors_from: Option<PathBuf>,
    /// Topics left out of sim.mcap and planner.mcap, comma-separated (e.g. scan,camera)
    #[arg(long, value_name = "LIST")]
    no_record_topics: Option<String>,
    /// Serve the run live to Foxglove over its WebSocket protocol, on ADDR (default
    /// 127.0.0.1:8765, loopback; port 0 takes any free port, said on stderr)
    #[arg(long, value_name = "ADDR", num_args = 0..=1,
          default_missing_value = crate::foxglove::live::DEFAULT_ADDR)]
    foxglove: Option<std::net::SocketAddr>,
}

/// What `--json` prints.
#[derive(Serialize)]
struct Report {
    run_dir: String,
    run_id: String,
    completed: bool,
    exit_code: u8,
    restarts: std::collections::BTreeMap<&'static str, u32>,
    exit_codes: std::collections::BTreeMap<&'static str, Option<String>>,
    duration_s: f64,
    /// Lockstep only, and only meaningful without restarts: rt-core's fingerprint of every
    /// command, state and status it published (`control.json`), comparable with `swivel explore`'s.
    control_hash: Option<String>,
    /// An exploring run that completed: the metrics of `metrics.json`.
    metrics: Option<eval::RunMetrics>,
    /// Why a completed exploring run was not scored.
    evaluation_skipped: Option<String>,
    /// The recorded run whose sensors were replayed.
    sensors_from: Option<String>,
    /// With --foxglove: what the live view logged.
    foxglove: Option<crate::foxglove::live::LiveReport>,
}

/// The binary `name` next to this executable.
pub(crate) fn sibling(name: &str) -> Result<PathBuf, String> {
    let exe = std::env::current_exe().map_err(|e| format!("cannot locate swivel: {e}"))?;
    let dir = exe.parent().unwrap_or(Path::new("."));
    let path = dir.join(name);
    if path.is_file() {
        Ok(path)
    } else {
        Err(format!(
            "{name} not found next to swivel in {} (build it: cargo build --bin {name})",
            dir.display()
        ))
    }
}

pub fn run(args: &Args) -> ExitCode {
    let Prepared {
        run,
        dir,
        children,
        scene,
        replay,
    } = match prepare(args) {
        Ok(p) => p,
        Err(message) => {
            say(&format!("swivel run: {message}"));
            return ExitCode::from(EXIT_BAD_INPUT);
        }
    };
    let clock = match &replay {
        Some(r) => format!("sensor replay of {}, real time", r.dir.display()),
        None if args.realtime => "real time".to_owned(),
        None => "lockstep".to_owned(),
    };
    say(&format!(
        "swivel run: {} ({clock}) -> {}",
        run.as_str(),
        dir.display()
    ));
    for note in replay.iter().flat_map(|r| &r.notes) {
        say(&format!("swivel run: {note}"));
    }
    let live = match args.foxglove {
        Some(addr) => {
            let start = [scene.start.x, scene.start.y, scene.start.yaw];
            match LiveView::start(&run, addr, &scene.config, start) {
                Ok(view) => {
                    say(&format!(
                        "swivel run: Foxglove live view on ws://{}",
                        view.addr()
                    ));
                    Some(view)
                }
                Err(e) => {
                    say(&format!("swivel run: {e}"));
                    return ExitCode::from(EXIT_BAD_INPUT);
                }
            }
        }
        None => None,
    };
    let supervised = supervise(
        &run,
        &dir,
        children,
        std::time::Duration::from_millis(args.restart_delay_ms),
    );
    let live = live.map(LiveView::stop);
    if let Some(r) = &live {
        let logged: u64 = r.logged.values().sum();
        say(&format!(
            "swivel run: the live view logged {logged} messages on {} channels ({} samples \
             dropped)",
            r.logged.values().filter(|n| **n > 0).count(),
            r.dropped.values().sum::<u64>()
        ));
        for topic in &r.unavailable {
            say(&format!("swivel run: the live view has no {topic}"));
        }
    }
    let outcome = match supervised {
        Ok(o) => o,
        Err(message) => {
            say(&format!("swivel run: {message}"));
            return ExitCode::from(EXIT_RUNTIME);
        }
    };
    let restarts: u32 = outcome.children.iter().map(|c| c.restarts).sum();
    say(&format!(
        "swivel run: {} in {:.1} s, {restarts} restarts -> {}",
        match outcome.exit_code {
            0 => "completed",
            130 => "interrupted",
            _ => "failed",
        },
        outcome.wall_s,
        dir.display()
    ));
    let (mut metrics, mut evaluation_skipped) = (None, None);
    if scene.route.is_none() && outcome.completed {
        // A replay plays the recording to its end or to --duration.
        let duration_s = replay
            .as_ref()
            .map_or(scene.duration_s, |r| r.span_s.min(scene.duration_s));
        match evaluate(&dir, &scene, duration_s) {
            Ok(Some(m)) => {
                say(&format!(
                    "swivel run: BAC {:.3}, ATE {:.3} m, {} closures, {:.1} m driven, {} collisions",
                    m.bac.bac, m.ate.rmse, m.loop_closures, m.path_length_m, m.collisions
                ));
                if replay.is_some() {
                    say(
                        &"swivel run: open loop: the path, wheel rotation and collisions are the \
                          recording's; the map, SLAM trajectory, ATE and closures are this run's \
                          planner's on its sensors",
                    );
                }
                metrics = Some(m);
            }
            Ok(None) => {
                let why = "no ground truth in sim.mcap (not recorded, or not in the replayed \
                           recording): nothing to score the map and trajectory against"
                    .to_owned();
                say(&format!("swivel run: evaluation skipped: {why}"));
                evaluation_skipped = Some(why);
            }
            Err(message) => {
                say(&format!("swivel run: evaluation: {message}"));
                return ExitCode::from(EXIT_RUNTIME);
            }
        }
    }
    if args.dir.json {
        let report = Report {
            run_dir: dir.display().to_string(),
            run_id: run.as_str().to_owned(),
            completed: outcome.completed,
            exit_code: outcome.exit_code,
            restarts: outcome
                .children
                .iter()
                .map(|c| (c.name, c.restarts))
                .collect(),
            exit_codes: outcome
                .children
                .iter()
                .map(|c| (c.name, c.last_exit.clone()))
                .collect(),
            duration_s: outcome.wall_s,
            control_hash: std::fs::read_to_string(dir.join("control.json"))
                .ok()
                .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
                .and_then(|v| v["output_hash"].as_str().map(str::to_owned)),
            metrics,
            evaluation_skipped,
            sensors_from: replay.map(|r| r.dir.display().to_string()),
            foxglove: live,
        };
        let line = serde_json::to_string(&report).unwrap_or_default();
        let _ = writeln!(std::io::stdout().lock(), "{line}");
    }
    ExitCode::from(outcome.exit_code)
}

/// The evaluation of a completed exploring run from the files the three processes left; `None`
/// when no ground truth was recorded.
fn evaluate(
    dir: &Path,
    scene: &Scene,
    duration_s: f64,
) -> Result<Option<eval::RunMetrics>, String> {
    let truth = crate::evaluation::recorded_truth(dir)?;
    if truth.is_empty() {
        return Ok(None);
    }
    crate::evaluation::write_truth_files(dir, &truth)?;
    // rt-core's recorded states against the truth, as `swivel explore` measures them live.
    if let Some(estimates) = crate::consistency::recorded_estimates(dir)? {
        crate::consistency::write_estimator_consistency(
            dir,
            &crate::consistency::estimator_consistency(&truth, &estimates),
        )?;
    }
    crate::evaluation::evaluate(dir, scene.world.grid(), duration_s).map(Some)
}

/// A run ready to start.
struct Prepared {
    run: RunId,
    dir: PathBuf,
    children: Vec<ChildSpec>,
    scene: Scene,
    replay: Option<SensorReplay>,
}

/// Checks the input, makes the run directory and writes its config and route; returns the
/// children to start and the resolved scene.
fn prepare(args: &Args) -> Result<Prepared, String> {
    let topics = RecordTopics::parse(args.no_record_topics.as_deref())?;
    let replay = match &args.sensors_from {
        Some(_) if !args.realtime => {
            return Err(
                "--sensors-from needs --realtime: sensor replay is wall-clock only".to_owned(),
            );
        }
        Some(from) => Some(SensorReplay::open(from)?),
        None => None,
    };
    let mut scene = match &replay {
        Some(r) => r.scene_args(&args.scene)?.resolve()?,
        None => args.scene.resolve()?,
    };
    if let Some(r) = &replay {
        scene.start = r.start(&scene)?;
    }
    let programs = [
        sibling(if replay.is_some() {
            "sensor-player"
        } else {
            "sim-bridge"
        })?,
        sibling("rt-core")?,
        sibling("planner")?,
    ];
    let run = RunId::unique("run").map_err(|e| e.to_string())?;
    let dir = args
        .dir
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("runs").join(run.as_str()));
    if args.dir.out.is_some() {
        super::out_dir::ready(&dir, args.dir.force)?;
    } else {
        create_private_dir(&dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    }
    let write = |name: &str, text: &str| {
        model::regular_file::write_regular(dir.join(name), text)
            .map_err(|e| format!("cannot write {}: {e}", dir.join(name).display()))
    };
    write("config.toml", &scene.config.to_toml_string())?;
    if let Some(route) = &scene.route {
        write("route.toml", &route.text)?;
    }

    let s = &args.scene;
    let start = format!("{},{},{}", scene.start.x, scene.start.y, scene.start.yaw);
    let common = vec![
        "--run-id".to_owned(),
        run.as_str().to_owned(),
        "--out".to_owned(),
        dir.display().to_string(),
    ];
    // The configuration of rt-core and the planner: as given, or for a replay the one resolved
    // here from the recorded run's (a scenario file, so no --scenario).
    let mut tail = Vec::new();
    if replay.is_some() {
        tail.push("--config".to_owned());
        tail.push(dir.join("config.toml").display().to_string());
    } else {
        for c in &s.configs {
            tail.push("--config".to_owned());
            tail.push(c.display().to_string());
        }
        tail.push("--scenario".to_owned());
        tail.push(s.scenario.clone());
    }
    let clock = if args.realtime {
        "--realtime"
    } else {
        "--lockstep"
    }
    .to_owned();
    let [sim, rt, planner] = programs;

    let spec = |name: &'static str, program: PathBuf, own: Vec<String>, configured: bool| {
        let (common, tail) = (common.clone(), tail.clone());
        ChildSpec {
            name,
            program,
            args: Box::new(move |k: u32| {
                let mut a = common.clone();
                a.push("--incarnation".to_owned());
                a.push(k.to_string());
                a.extend(own.iter().cloned());
                if configured {
                    a.extend(tail.iter().cloned());
                }
                a
            }),
            time_master: false,
        }
    };
    let master = match &replay {
        Some(r) => {
            let mut own = vec![
                "--from".to_owned(),
                r.dir.display().to_string(),
                "--duration".to_owned(),
                s.duration.to_string(),
                // Nothing of the log is played before rt-core is there to take it.
                "--wait-for-control".to_owned(),
                WAIT_FOR_CONTROL_S.to_string(),
            ];
            own.extend(topics.sim_args());
            spec("sensor-player", sim, own, false)
        }
        None => {
            let mut own = vec![
                clock.clone(),
                "--world".to_owned(),
                s.world.clone(),
                "--start".to_owned(),
                start.clone(),
                "--seed".to_owned(),
                s.seed.to_string(),
                "--duration".to_owned(),
                s.duration.to_string(),
            ];
            own.extend(topics.sim_args());
            spec("sim-bridge", sim, own, true)
        }
    };
    let mut rt_args = vec!["--start".to_owned(), start.clone()];
    if !args.realtime {
        rt_args.insert(0, "--lockstep".to_owned());
    }
    // Route mode follows the copy in the run directory; without a route the planner explores
    // from the start pose, with the run's seed for its random choices.
    let mut planner_args = match &scene.route {
        Some(_) => vec![
            clock,
            "--route".to_owned(),
            dir.join("route.toml").display().to_string(),
        ],
        None => vec![
            clock,
            "--start".to_owned(),
            start,
            "--seed".to_owned(),
            s.seed.to_string(),
        ],
    };
    planner_args.extend(topics.planner_args());
    Ok(Prepared {
        run,
        dir,
        children: vec![
            ChildSpec {
                time_master: true,
                ..master
            },
            spec("rt-core", rt, rt_args, true),
            spec("planner", planner, planner_args, true),
        ],
        scene,
        replay,
    })
}

/// How long the sensor player holds the log back for rt-core's first command, s: rt-core starts
/// in well under a second; this only bounds a rt-core that never comes.
const WAIT_FOR_CONTROL_S: u32 = 30;

/// The run directory, owner-only (0700): the run's files are nobody else's business.
pub(super) fn create_private_dir(dir: &Path) -> std::io::Result<()> {
    use std::os::unix::fs::DirBuilderExt;
    std::fs::DirBuilder::new()
        .recursive(true)
        .mode(0o700)
        .create(dir)?;
    std::fs::set_permissions(dir, std::os::unix::fs::PermissionsExt::from_mode(0o700))
}
