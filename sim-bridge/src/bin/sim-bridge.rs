//! sim-bridge: the simulation node as a process. It steps a [`SimNode`] in 1 ms steps, publishes
//! every sensor topic and `ground_truth` over iceoryx2, and applies the newest `cmd/motors`
//! command at each step.
//!
//! ```text
//! sim-bridge --run-id ID [--out DIR] [--incarnation K] [--lockstep | --realtime]
//!            [--world NAME|PATH.yaml] [--start X,Y,YAW] [--seed N] [--duration S]
//!            [--config FILE]... [--scenario NAME] [--tum FILE] [--no-record-topics LIST]
//! ```
//!
//! Clocks (DESIGN §2):
//! - `--lockstep`: the time master of the multi-process lockstep run. Simulated time from 0; at
//!   each instant it publishes the sensors, then steps rt-core and the planner through the clock
//!   barrier ([`publishers::lockstep`]) when they are due, in that order. It waits for both to say
//!   hello before the first step. A member whose process dies is dropped from the steps and the
//!   sim paces itself at wall-clock rate until every member is back (so the motor watchdog, the
//!   stale-input timeouts and the restart all happen within simulated seconds that match wall
//!   seconds); a restarted member is stepped again from the next instant it is due.
//! - `--realtime`: step n at n ms after the start on `CLOCK_MONOTONIC`, stamped with that clock, as
//!   rt-core and the planner stamp theirs.
//! - neither: free-running, as fast as it can, simulated time from 0, nobody stepped.
//!
//! It exits 0 once simulated time reaches `--duration` s (600 by default; a restarted sim still
//! ends at that instant, in real time too: it counts from the first incarnation's start). `--out DIR` records every topic it publishes and the commands it takes
//! to `DIR/sim.mcap` (`sim.K.mcap` for incarnation K; [`sim_bridge::recording`]), except those
//! named in `--no-record-topics` (comma-separated). `--incarnation K` (K > 0, the
//! launcher's restart count) resumes from the earlier incarnations' recordings: the last recorded
//! pose, camera angle, rotations and encoder ticks, at rest, at that instant (lockstep: at the
//! latest instant a member has already stepped, so nobody's clock goes back). `--tum` writes the
//! camera's ground-truth trajectory at the end. Bad arguments, configuration, world or start: one
//! line on stderr, exit 2; a transport or recording failure: one line, exit 1. SIGINT/SIGTERM end
//! the run cleanly (recording finished), exit 0.
//!
//! In real time with `--out`, it also logs when it took each command and the stamps the command
//! carries to `DIR/command_latency.csv` (`command_latency.K.csv`), for end-to-end latency.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use model::config::{Config, ConfigFileKind, ConfigSources, Scenario, ScenarioSource};
use model::world::{StartPose, World, parse_start};
use publishers::lockstep::{BarrierEvent, Master, MemberId, StepOutcome, StepSchedule};
use publishers::msg::encoders::{CameraEncoder, WheelEncoders};
use publishers::msg::ground_truth::GroundTruth;
use publishers::recorder::{earlier_incarnations, incarnation_file, last_recorded};
use publishers::topic;
use publishers::transport::RunId;
use publishers::transport::ipc::IpcTransport;
use sim_bridge::ground_truth::{TumFrame, write_tum};
use sim_bridge::process::SimProcess;
use sim_bridge::recording::{SimRecorder, SimTopic, SimTopics};
use sim_bridge::{STEP_NS, SimNode, SimResume};

/// How the sim keeps time.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Clock {
    Free,
    Realtime,
    Lockstep,
}

struct Options {
    run_id: RunId,
    world: String,
    start: Option<StartPose>,
    seed: u64,
    duration_s: f64,
    clock: Clock,
    out: Option<PathBuf>,
    incarnation: u32,
    configs: Vec<PathBuf>,
    scenario: Option<Scenario>,
    tum: Option<PathBuf>,
    record: SimTopics,
}

fn main() -> ExitCode {
    publishers::process::create_files_owner_only();
    let options: Options = match publishers::process::parse_command_line::<Cli>("sim-bridge") {
        Ok(cli) => cli.into(),
        Err(code) => return code,
    };
    let setup = Ok::<_, String>(options).and_then(|options| {
        let (config, world, start) = load(&options)?;
        let resume = resume_point(&options);
        let start = resume.map_or(start, |r| StartPose {
            x: r.truth.pose[0],
            y: r.truth.pose[1],
            yaw: r.truth.pose[2],
        });
        let mut node =
            SimNode::new(&config, &world, start, options.seed).map_err(|e| e.to_string())?;
        if let Some(r) = &resume {
            node = node.resume(r);
        }
        let rate = config.rt.loop_rate_hz;
        Ok((options, node, rate))
    });
    let (options, node, control_rate_hz) = match setup {
        Ok(ready) => ready,
        Err(message) => {
            eprintln!("sim-bridge: {message}");
            return ExitCode::from(2);
        }
    };
    if let Err(message) = publishers::process::install_stop_handlers() {
        eprintln!("sim-bridge: {message}");
        return ExitCode::from(1);
    }
    let outcome = run(&options, node, control_rate_hz);
    publishers::transport::run_files::clean_up_if_orphaned();
    match outcome {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("sim-bridge: {message}");
            ExitCode::from(1)
        }
    }
}

/// Simulates the robot and its world for one run and publishes its sensors over iceoryx2.
#[derive(clap::Parser)]
#[command(
    name = "sim-bridge",
    version,
    after_help = "Exit status: 0 done, 2 bad arguments, configuration, world or start, 1 runtime \
                  failure."
)]
struct Cli {
    /// The run's id: its services are swivel/ID/<topic>
    #[arg(long, value_name = "ID", value_parser = |v: &str| RunId::new(v).map_err(|e| e.to_string()))]
    run_id: RunId,
    /// Where sim.mcap (sim.K.mcap for incarnation K) and command_latency.csv go; nothing is
    /// recorded without it
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    #[command(flatten)]
    restart: publishers::process::IncarnationArg,
    /// Step rt-core and the planner through the clock barrier (simulated time)
    #[arg(long, conflicts_with = "realtime")]
    lockstep: bool,
    /// Run at wall-clock pace, stamped on CLOCK_MONOTONIC
    #[arg(long)]
    realtime: bool,
    /// A shipped world (apartment, bistro, bistro_people) or a map_server YAML file
    #[arg(long, value_name = "NAME|PATH.yaml", default_value = model::world::DEFAULT_WORLD)]
    world: String,
    /// Start pose X,Y,YAW (m, m, rad); default: the world's `start`
    #[arg(long, value_name = "X,Y,YAW", value_parser = |v: &str| parse_start(v).map_err(|e| e.to_string()), allow_hyphen_values = true)]
    start: Option<StartPose>,
    /// Seed of the simulator's noise
    #[arg(
        long,
        value_name = "N",
        default_value_t = 1,
        allow_hyphen_values = true
    )]
    seed: u64,
    /// Simulated seconds until the run ends, in (0, 1e7]
    #[arg(long = "duration", value_name = "S", default_value_t = 600.0, value_parser = publishers::process::parse_duration_seconds, allow_hyphen_values = true)]
    duration_s: f64,
    /// A section file (robot.toml, ..., rt.toml) replacing that section, or a scenario file;
    /// repeatable
    #[arg(long = "config", value_name = "FILE", action = clap::ArgAction::Append)]
    configs: Vec<PathBuf>,
    /// A scenario of the paper's Table I (a, a_nc, hh, hh_nc, oc, oc_nc, y0, y0_nc)
    #[arg(long, value_name = "NAME", value_parser = |v: &str| Scenario::from_name(v).ok_or_else(|| format!("unknown scenario {v:?}")))]
    scenario: Option<Scenario>,
    /// Write the camera's ground-truth trajectory (TUM) here at the end
    #[arg(long, value_name = "FILE")]
    tum: Option<PathBuf>,
    /// Topics to leave out of sim.mcap, comma-separated
    #[arg(long, value_name = "LIST", value_parser = |v: &str| SimTopics::without_list(v).map_err(|e| e.to_string()))]
    no_record_topics: Option<SimTopics>,
}

impl From<Cli> for Options {
    fn from(c: Cli) -> Self {
        Options {
            run_id: c.run_id,
            world: c.world,
            start: c.start,
            seed: c.seed,
            duration_s: c.duration_s,
            clock: match (c.lockstep, c.realtime) {
                (true, _) => Clock::Lockstep,
                (_, true) => Clock::Realtime,
                _ => Clock::Free,
            },
            out: c.out,
            incarnation: c.restart.incarnation,
            configs: c.configs,
            scenario: c.scenario,
            tum: c.tum,
            record: c.no_record_topics.unwrap_or(SimTopics::ALL),
        }
    }
}

fn load(options: &Options) -> Result<(Config, World, StartPose), String> {
    let mut sources = ConfigSources::default();
    for path in &options.configs {
        sources = match ConfigFileKind::of(path).map_err(|e| e.to_string())? {
            ConfigFileKind::Section(section) => sources.with_section_file(section, path),
            ConfigFileKind::Scenario => sources.with_scenario(ScenarioSource::File(path.clone())),
        };
    }
    if let Some(scenario) = options.scenario {
        if matches!(sources.scenario, Some(ScenarioSource::File(_))) {
            return Err("--scenario and a scenario --config file exclude each other".into());
        }
        sources = sources.with_scenario(ScenarioSource::Named(scenario));
    }
    let config = Config::load(&sources).map_err(|e| e.to_string())?;
    let world = World::load(&options.world).map_err(|e| e.to_string())?;
    let start = world.start_pose(options.start).map_err(|e| e.to_string())?;
    Ok((config, world, start))
}

/// The recording's file stem in the run directory.
const RECORDING_STEM: &str = "sim";
/// How long a first start waits for rt-core and the planner to say hello.
const GATHER_FIRST: Duration = Duration::from_secs(60);
/// How long a restarted sim waits before it carries on with whoever is there.
const GATHER_RESTART: Duration = Duration::from_secs(3);

/// Where a restarted sim resumes: the last ground truth and encoder ticks its earlier
/// incarnations recorded.
fn resume_point(options: &Options) -> Option<SimResume> {
    let dir = options.out.as_ref().filter(|_| options.incarnation > 0)?;
    let paths = earlier_incarnations(dir, RECORDING_STEM, options.incarnation);
    let truth: GroundTruth = last_recorded(&paths, topic::GROUND_TRUTH.name)?;
    let wheels: Option<WheelEncoders> = last_recorded(&paths, topic::ENCODERS_WHEELS.name);
    let joint: Option<CameraEncoder> = last_recorded(&paths, topic::ENCODERS_CAMERA.name);
    Some(SimResume {
        truth,
        wheel_ticks: wheels.map(|m| m.ticks),
        joint_ticks: joint.map(|m| m.ticks),
    })
}

/// When a restarted real-time sim's run began: one step before the first ground truth its first
/// incarnation recorded (exact when ground truth is published every step, else late by less
/// than its period). `None` for the first incarnation, or when nothing was recorded.
fn run_started_ns(options: &Options) -> Option<u64> {
    let dir = options.out.as_ref().filter(|_| options.incarnation > 0)?;
    let first =
        publishers::recorder::Recording::open(incarnation_file(dir, RECORDING_STEM, 0)).ok()?;
    let truth = first
        .messages
        .iter()
        .find(|m| m.topic == topic::GROUND_TRUTH.name)?;
    Some(truth.stamp_ns.saturating_sub(STEP_NS))
}

/// Starts the recording of incarnation `incarnation` in `dir`.
fn start_recording(
    dir: &std::path::Path,
    incarnation: u32,
    topics: SimTopics,
    lossless: bool,
) -> Result<SimRecorder, String> {
    std::fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let path = incarnation_file(dir, RECORDING_STEM, incarnation);
    if !topics.records(SimTopic::GroundTruth) {
        eprintln!(
            "sim-bridge: ground_truth is not recorded: a restarted sim-bridge starts over at the \
             start pose, and the run cannot be scored"
        );
    }
    SimRecorder::create(&path, topics, lossless).map_err(|e| format!("{}: {e}", path.display()))
}

fn log_events(master: &mut Master) {
    for event in master.take_events() {
        match event {
            BarrierEvent::Joined {
                member,
                pid,
                incarnation,
                last_ns,
            } => eprintln!(
                "sim-bridge: lockstep: {} joined (pid {pid}, incarnation {incarnation}, last step \
                 {:.3} s)",
                member.process_name(),
                last_ns as f64 * 1e-9
            ),
            BarrierEvent::Lost { member, pid, at_ns } => eprintln!(
                "sim-bridge: lockstep: {} (pid {pid}) is gone at {:.3} s simulated; stepping \
                 without it at wall-clock pace until it is back",
                member.process_name(),
                at_ns as f64 * 1e-9
            ),
        }
    }
}

fn run(options: &Options, node: SimNode, control_rate_hz: f64) -> Result<(), String> {
    let fail = |e: publishers::transport::TransportError| e.to_string();
    let transport = IpcTransport::new(&options.run_id, "swivel-sim").map_err(fail)?;
    let recording = match &options.out {
        Some(dir) => Some(start_recording(
            dir,
            options.incarnation,
            options.record,
            options.clock == Clock::Lockstep,
        )?),
        None => None,
    };
    let mut master = match options.clock {
        Clock::Lockstep => Some(Master::new(&transport, options.incarnation).map_err(fail)?),
        _ => None,
    };
    let schedule = StepSchedule::new(control_rate_hz);
    let end_ns = (options.duration_s * 1e9).round() as u64;

    // Where the clock starts: 0, or where an earlier incarnation (or a member) got to.
    let mut node = node;
    let mut now_ns = node.now_ns();
    let mut mono_offset_ns = 0;
    match options.clock {
        Clock::Lockstep => {
            let master = master.as_mut().expect("lockstep has a master");
            let timeout = if options.incarnation == 0 {
                GATHER_FIRST
            } else {
                GATHER_RESTART
            };
            let Some(latest) = master
                .gather(timeout, publishers::process::stop_flag())
                .map_err(fail)?
            else {
                return finish(options, recording, &[], &node, Instant::now());
            };
            log_events(master);
            if options.incarnation == 0 && !master.all_present() {
                return Err(format!(
                    "lockstep: rt-core and the planner did not both say hello within {} s",
                    timeout.as_secs()
                ));
            }
            let resume_ns = schedule.align_up(now_ns.max(latest));
            node = node.starting_at(resume_ns);
            now_ns = resume_ns;
        }
        Clock::Realtime => {
            // Stamps are CLOCK_MONOTONIC; the run's duration counts from the first
            // incarnation's start, so that a restart ends the run when it would have ended.
            let start = publishers::process::monotonic_ns() / STEP_NS * STEP_NS;
            mono_offset_ns = run_started_ns(options).map_or(start, |t| t.min(start));
            node = node.starting_at(start);
            now_ns = start;
        }
        Clock::Free => {}
    }
    let mut sim = SimProcess::new(node, &transport).map_err(fail)?;
    if let Some(r) = recording {
        sim.record_to(r);
    }
    if options.clock == Clock::Realtime && options.out.is_some() {
        // Room for a command per control period, twice over.
        let rows = 2.0 * (options.duration_s + 1.0) * control_rate_hz;
        sim.log_command_latency(rows.min(1e9) as usize);
    }

    let mut trajectory: Vec<GroundTruth> = Vec::new();
    let started = Instant::now();
    // Lockstep pacing while a member is missing: (wall instant, simulated ns) when it began.
    let mut degraded: Option<(Instant, u64)> = None;
    let mut last_complete = (Instant::now(), now_ns);
    while now_ns - mono_offset_ns < end_ns && !publishers::process::stop_requested() {
        now_ns += STEP_NS;
        if options.clock == Clock::Realtime {
            // A signal ends the sleep early; the loop then sees the stop flag.
            let _ = publishers::process::sleep_until_ns(now_ns);
        }
        if let Some(master) = &mut master {
            master.poll_joins().map_err(fail)?;
            log_events(master);
        }
        let published = sim.step(now_ns).map_err(|e| e.to_string())?;
        if let Some(m) = &published.ground_truth
            && options.tum.is_some()
        {
            trajectory.push(*m);
        }
        if let Some(master) = &mut master {
            for member in MemberId::ALL {
                if schedule.due(member, now_ns)
                    && master
                        .step(member, now_ns, publishers::process::stop_flag())
                        .map_err(fail)?
                        == StepOutcome::Interrupted
                {
                    break;
                }
            }
            log_events(master);
            if master.all_present() {
                degraded = None;
                last_complete = (Instant::now(), now_ns);
            } else {
                // Paced from the last instant every member answered, so the time it took to
                // notice the loss counts as simulated time too.
                let (since, at_ns) = *degraded.get_or_insert(last_complete);
                let ahead = Duration::from_nanos(now_ns - at_ns).saturating_sub(since.elapsed());
                if !ahead.is_zero() {
                    std::thread::sleep(ahead);
                }
            }
        }
    }
    if let Some(master) = &mut master {
        master.end(now_ns).map_err(fail)?;
    }
    let recording = sim.take_recorder();
    if let (Some(dir), Some(log)) = (&options.out, sim.command_latency()) {
        let path = sim_bridge::command_latency::file_path(dir, options.incarnation);
        log.write_file(&path)
            .map_err(|e| format!("{}: cannot write: {e}", path.display()))?;
    }
    finish(options, recording, &trajectory, sim.node(), started)
}

fn finish(
    options: &Options,
    recording: Option<SimRecorder>,
    trajectory: &[GroundTruth],
    node: &SimNode,
    started: Instant,
) -> Result<(), String> {
    if let Some(r) = recording {
        let path = r.path().to_path_buf();
        let stats = r.finish().map_err(|e| format!("{}: {e}", path.display()))?;
        if stats.dropped > 0 {
            eprintln!(
                "sim-bridge: {}: {} messages dropped (the recorder fell behind)",
                path.display(),
                stats.dropped
            );
        }
    }
    if let Some(path) = &options.tum {
        let write = || -> std::io::Result<()> {
            let mut out = std::io::BufWriter::new(model::regular_file::create_regular(path)?);
            write_tum(&mut out, trajectory, TumFrame::Camera)?;
            std::io::Write::flush(&mut out)
        };
        write().map_err(|e| format!("{}: cannot write: {e}", path.display()))?;
    }
    let c = node.counters();
    eprintln!(
        "sim-bridge: {:.3} s simulated in {:.2} s; {} commands taken, {} rejected, {} watchdog \
         stops, {} collisions",
        node.now_ns().saturating_sub(node.start_ns()) as f64 * 1e-9,
        started.elapsed().as_secs_f64(),
        c.commands_accepted,
        c.commands_invalid + c.commands_over_limit,
        c.watchdog_stops,
        c.collisions
    );
    Ok(())
}
