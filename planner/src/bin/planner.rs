//! `planner`: the planner node as a process. Explores (SLAM + iRotate, `--start`) or follows a
//! route file (`--route`) for one run over iceoryx2, stepping every 10 ms on CLOCK_MONOTONIC
//! (`--realtime`, the default) until `--duration` or SIGINT/SIGTERM, or at the simulation's clock
//! barrier (`--lockstep`) until the run's end or a signal, and records what it publishes to
//! `planner.mcap` (`planner.K.mcap` for incarnation K) in the run directory. Exploring, it writes
//! the map, `slam.tum`, `loops.csv`, `plans.csv` and `map_samples.csv` there when it stops. In route mode an
//! incarnation K > 0 continues the tour from the last plan its predecessors recorded; exploring,
//! a restarted planner starts a new map (as RTAB-Map starts a new session), in the frame the
//! control node kept.
//!
//! Exit status (DESIGN §9): 0 done, 2 bad arguments, configuration or route, 1 runtime failure;
//! every error is one line on stderr.

use std::path::PathBuf;
use std::process::ExitCode;

use model::config::{Config, ConfigSources};
use planner::active::outputs::write_run_outputs;
use planner::active::{ActivePlanner, ActiveProcess};
use planner::process::{PlannerProcess, RouteProcess};
use planner::recording::{PlannerRecording, PlannerTopics};
use planner::resume::{last_recorded_ns, recording_path, resume_point};
use planner::route::Route;
use planner::route_mode::RoutePlanner;
use publishers::lockstep::{Barrier, Member, MemberId};
use publishers::process::{Failure, bad_input, exit_with, runtime};
use publishers::transport::RunId;
use publishers::transport::ipc::IpcTransport;

/// The iceoryx2 node name of this process.
const NODE_NAME: &str = "swivel-planner";
/// Step period in real time, ns (100 Hz: the obstacle and heading rates are 10 Hz).
const PERIOD_NS: u64 = 10_000_000;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Clock {
    Realtime,
    Lockstep,
}

/// What the planner does.
enum ModeArg {
    Explore { start: [f64; 3], seed: u64 },
    Route(PathBuf),
}

struct Args {
    run_id: String,
    out: PathBuf,
    mode: ModeArg,
    incarnation: u32,
    clock: Clock,
    duration_s: Option<f64>,
    configs: Vec<PathBuf>,
    scenario: Option<String>,
    record: PlannerTopics,
}

/// Runs swivel's planner over iceoryx2 for one run: exploring, or following a route.
#[derive(clap::Parser)]
#[command(
    name = "planner",
    version,
    after_help = "Exit status: 0 done, 2 bad arguments, configuration or route, 1 runtime failure."
)]
#[command(group = clap::ArgGroup::new("mode").required(true).args(["start", "route"]))]
struct Cli {
    /// The run's id: its services are swivel/ID/<topic>
    #[arg(long, value_name = "ID")]
    run_id: String,
    /// The run directory: planner.mcap and, exploring, the map go there
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Explore from this start pose (the control node's start; the map's centre)
    #[arg(long, value_name = "X,Y,YAW", value_parser = |v: &str| model::world::parse_start(v).map_err(|e| e.to_string()), allow_hyphen_values = true)]
    start: Option<model::world::StartPose>,
    /// Seed of the explorer's random choices
    #[arg(
        long,
        value_name = "N",
        default_value_t = 1,
        allow_hyphen_values = true
    )]
    seed: u64,
    /// Follow this route file instead of exploring
    #[arg(long, value_name = "FILE")]
    route: Option<PathBuf>,
    #[command(flatten)]
    restart: publishers::process::IncarnationArg,
    /// Step every 10 ms on CLOCK_MONOTONIC (the default)
    #[arg(long, conflicts_with = "lockstep")]
    realtime: bool,
    /// Be stepped by the simulation's clock barrier
    #[arg(long)]
    lockstep: bool,
    /// Stop after S seconds, in (0, 1e7] (default: until SIGINT or SIGTERM)
    #[arg(long = "duration", value_name = "S", value_parser = publishers::process::parse_duration_seconds, allow_hyphen_values = true)]
    duration_s: Option<f64>,
    /// Section files or one scenario file over the defaults; repeatable, and the files up to the
    /// next option belong to it
    #[arg(long = "config", value_name = "FILE", num_args = 1.., action = clap::ArgAction::Append)]
    configs: Vec<PathBuf>,
    /// A scenario of the paper's Table I (a, a_nc, hh, hh_nc, oc, oc_nc, y0, y0_nc)
    #[arg(long, value_name = "NAME")]
    scenario: Option<String>,
    /// Topics left out of planner.mcap, comma-separated (plan, obstacles, headings, diagnostics,
    /// odom/icp, loc/fix; default: all recorded). Without plans a restarted route-mode planner
    /// starts the tour over
    #[arg(long, value_name = "LIST", value_parser = |v: &str| PlannerTopics::without_list(v).map_err(|e| e.to_string()))]
    no_record_topics: Option<PlannerTopics>,
}

impl From<Cli> for Args {
    fn from(c: Cli) -> Self {
        Args {
            run_id: c.run_id,
            out: c.out,
            // The group makes exactly one of the two present.
            mode: match (c.start, c.route) {
                (Some(p), _) => ModeArg::Explore {
                    start: [p.x, p.y, p.yaw],
                    seed: c.seed,
                },
                (None, Some(route)) => ModeArg::Route(route),
                (None, None) => unreachable!("clap requires --start or --route"),
            },
            incarnation: c.restart.incarnation,
            clock: if c.lockstep {
                Clock::Lockstep
            } else {
                Clock::Realtime
            },
            duration_s: c.duration_s,
            configs: c.configs,
            scenario: c.scenario,
            record: c.no_record_topics.unwrap_or(PlannerTopics::ALL),
        }
    }
}

/// Steps every [`PERIOD_NS`] on CLOCK_MONOTONIC, sleeping to absolute deadlines, until
/// `duration_s` or a signal; returns the steps taken.
fn realtime_loop(
    duration_s: Option<f64>,
    step: &mut impl FnMut(u64) -> Result<(), Failure>,
) -> Result<u64, Failure> {
    let started = publishers::process::monotonic_ns();
    let end = duration_s.map(|s| started.saturating_add((s * 1e9).round() as u64));
    let mut release = started;
    let mut steps = 0u64;
    while !publishers::process::stop_requested() && end.is_none_or(|end| release < end) {
        step(release)?;
        steps += 1;
        // Missed releases are skipped, not made up in a burst.
        let now = publishers::process::monotonic_ns();
        release += PERIOD_NS;
        if release <= now {
            release += (now - release) / PERIOD_NS * PERIOD_NS + PERIOD_NS;
        }
        while !publishers::process::stop_requested()
            && publishers::process::monotonic_ns() < release
        {
            let _ = publishers::process::sleep_until_ns(release);
        }
    }
    Ok(steps)
}

fn run(args: Args) -> Result<String, Failure> {
    let run = RunId::new(&args.run_id).map_err(bad_input)?;
    let config = Config::load(
        &ConfigSources::from_command_line(args.scenario.as_deref(), &args.configs)
            .map_err(bad_input)?,
    )
    .map_err(bad_input)?;
    let route = match &args.mode {
        ModeArg::Route(path) => Some(Route::load(path).map_err(bad_input)?),
        ModeArg::Explore { .. } => None,
    };
    std::fs::create_dir_all(&args.out)
        .map_err(|e| runtime(format!("cannot create {}: {e}", args.out.display())))?;
    let (resume, last_ns) = if args.incarnation > 0 {
        let resume = match &route {
            Some(route) => resume_point(&args.out, args.incarnation, route).map_err(runtime)?,
            None => None,
        };
        (
            resume,
            last_recorded_ns(&args.out, args.incarnation).map_err(runtime)?,
        )
    } else {
        (None, 0)
    };
    let path = recording_path(&args.out, args.incarnation);
    let mut recording = PlannerRecording::create(&path, args.record, true).map_err(runtime)?;

    let transport = IpcTransport::new(&run, NODE_NAME).map_err(runtime)?;
    let mut process = match (route, &args.mode) {
        (Some(route), _) => {
            let node = RoutePlanner::new(&config, route).map_err(bad_input)?;
            let mut p = RouteProcess::new(node, &transport).map_err(runtime)?;
            if let Some(resume) = resume {
                p = p.with_resume(resume);
            }
            PlannerProcess::Route(Box::new(p))
        }
        (None, ModeArg::Explore { start, seed }) => {
            let node = ActivePlanner::new(&config, *start, *seed).map_err(bad_input)?;
            PlannerProcess::Explore(Box::new(
                ActiveProcess::new(node, &transport).map_err(runtime)?,
            ))
        }
        (None, ModeArg::Route(path)) => {
            return Err(bad_input(format!("{}: no route loaded", path.display())));
        }
    };
    publishers::process::install_stop_handlers().map_err(runtime)?;

    let mut last_now_ns = 0u64;
    let mut step = |now_ns: u64| -> Result<(), Failure> {
        process.step(now_ns).map_err(runtime)?;
        last_now_ns = now_ns;
        recording
            .record(process.outputs())
            .map_err(|e| runtime(format!("{}: {e}", path.display())))
    };
    let steps = match args.clock {
        Clock::Realtime => realtime_loop(args.duration_s, &mut step)?,
        Clock::Lockstep => {
            // Every other port exists by now, so the master's first step finds them connected.
            let mut member = Member::new(&transport, MemberId::Planner, args.incarnation, last_ns)
                .map_err(runtime)?;
            let mut steps = 0u64;
            loop {
                // A signal can end the wait as an error of the wake-up event's receive: with
                // STOP raised that is the stop asked for, not a failure.
                let barrier = match member.wait(publishers::process::stop_flag()) {
                    Err(_) if publishers::process::stop_requested() => Barrier::Interrupted,
                    other => other.map_err(runtime)?,
                };
                match barrier {
                    Barrier::Step(now_ns) => {
                        step(now_ns)?;
                        member.done(now_ns).map_err(runtime)?;
                        steps += 1;
                    }
                    Barrier::End | Barrier::Interrupted => break steps,
                }
            }
        }
    };

    let plans = recording.plans();
    recording
        .finish()
        .map_err(|e| runtime(format!("{}: {e}", path.display())))?;
    match &mut process {
        PlannerProcess::Route(p) => {
            let resumed = resume.map_or(String::new(), |r| {
                format!(
                    ", resumed after plan {} at route waypoint {}",
                    r.last_plan_id, r.route_index
                )
            });
            Ok(format!(
                "planner {}: {steps} steps, {plans} plans (last id {}){resumed} -> {}",
                run.as_str(),
                p.planner().plan_id(),
                path.display()
            ))
        }
        PlannerProcess::Explore(p) => {
            let node = p.planner_mut();
            write_run_outputs(node, last_now_ns, &args.out).map_err(runtime)?;
            let (visual, proximity) = node.slam().accepted_closures();
            let finished = node.finished().map_or(String::new(), |f| {
                format!(", exploration complete ({})", f.as_str())
            });
            Ok(format!(
                "planner {}: {steps} steps, {plans} plans, {} keyframes, {} loop closures{finished} -> {}",
                run.as_str(),
                node.slam().keyframes().count(),
                visual + proximity,
                args.out.display()
            ))
        }
    }
}

fn main() -> ExitCode {
    publishers::process::create_files_owner_only();
    let args: Args = match publishers::process::parse_command_line::<Cli>("planner") {
        Ok(cli) => cli.into(),
        Err(code) => return code,
    };
    exit_with("planner", run(args))
}
