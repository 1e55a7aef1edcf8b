//! `rt-core`: the deployed control process. Runs the control node in the real-time loop over
//! iceoryx2 for one run until the duration elapses or SIGINT/SIGTERM, then writes `latency.json`,
//! the `.hgrm` percentile files and the MCAP recording of every tick (`control.mcap`) into the run
//! directory and prints one summary line on stderr.
//!
//! Exit status (DESIGN §9): 0 done, 2 bad arguments or configuration, 1 runtime failure; every
//! error is one line on stderr.

use std::alloc::System;
use std::path::PathBuf;
use std::process::ExitCode;

use model::config::{Config, ConfigSources};
use publishers::lockstep::{Barrier, Member, MemberId};
use publishers::msg::control::{ControlState, ControlStatus};
use publishers::msg::state::State;
use publishers::process::{Failure, bad_input, exit_with, runtime};
use publishers::recorder::{earlier_incarnations, incarnation_file, last_recorded};
use publishers::topic;
use publishers::transport::RunId;
use publishers::transport::ipc::IpcTransport;
use rt_core::executive::{
    ControlLoop, DEFAULT_RING_BYTES, LatencyReport, NoHook, RecordedClock, RecordingInfo,
    RtAllocator, RunLimit, TickRecorder, write_reports,
};
use rt_core::follower::FollowerResume;
use rt_core::node::ControlNode;

/// The loop thread's small allocations (iceoryx2's per-send block, Clarabel's per-solve map) come
/// from its preallocated pool, so that a tick never calls the system allocator; every other
/// thread allocates from the system as usual.
#[global_allocator]
static GLOBAL: RtAllocator<System> = RtAllocator::new(System);

/// The recording's file stem in the run directory: `control.mcap`, `control.K.mcap` after
/// restarts.
const RECORDING_STEM: &str = "control";
/// The iceoryx2 node name of this process.
const NODE_NAME: &str = "swivel-rt";

/// Runs swivel's control node in its real-time loop over iceoryx2 for one run.
#[derive(clap::Parser)]
#[command(
    name = "rt-core",
    version,
    after_help = "Exit status: 0 done, 2 bad arguments or configuration, 1 runtime failure."
)]
struct Args {
    /// The run's id: its services are swivel/ID/<topic>
    #[arg(long, value_name = "ID")]
    run_id: String,
    /// A scenario overlay of the paper's Table I (a, a_nc, hh, hh_nc, oc, oc_nc, y0, y0_nc);
    /// default: the base configuration (hh)
    #[arg(long, value_name = "NAME")]
    scenario: Option<String>,
    /// Section files (robot.toml, ..., rt.toml) replacing that section, or one scenario file;
    /// repeatable, and the files up to the next option belong to it
    #[arg(long = "config", value_name = "FILE", num_args = 1.., action = clap::ArgAction::Append)]
    configs: Vec<PathBuf>,
    /// Start pose, m and rad: the odometry frame starts there
    #[arg(long, value_name = "X,Y,YAW", default_value = "0,0,0", value_parser = parse_start, allow_hyphen_values = true)]
    start: [f64; 3],
    /// Run this long, s (default: until SIGINT or SIGTERM)
    #[arg(long = "duration", value_name = "S", value_parser = publishers::process::parse_duration_seconds, allow_hyphen_values = true)]
    duration_s: Option<f64>,
    /// Where latency.json, control-*.hgrm and control.mcap go (default run-ID)
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Write no control.mcap
    #[arg(long = "no-record", action = clap::ArgAction::SetFalse)]
    record: bool,
    /// Be stepped by sim-bridge through the clock barrier (simulated time) instead of running the
    /// real-time loop; ends when the sim ends the run, then writes control.json (ticks and the
    /// fingerprint of every output) instead of the latency reports
    #[arg(long)]
    lockstep: bool,
    #[command(flatten)]
    restart: publishers::process::IncarnationArg,
}

fn parse_start(v: &str) -> Result<[f64; 3], String> {
    let bad = || format!("{v:?}: expected X,Y,YAW (three finite numbers, m, m, rad)");
    let parts: Vec<f64> = v
        .split(',')
        .map(|p| p.trim().parse::<f64>().ok().filter(|x| x.is_finite()))
        .collect::<Option<_>>()
        .ok_or_else(bad)?;
    parts.try_into().map_err(|_| bad())
}

fn run(args: Args) -> Result<String, Failure> {
    // First, so that a SIGTERM while the node starts (loading, creating services: long on a
    // loaded machine) ends the run as cleanly as one during it: the loop sees the flag at once.
    publishers::process::install_stop_handlers().map_err(runtime)?;
    let run = RunId::new(&args.run_id).map_err(bad_input)?;
    let sources = ConfigSources::from_command_line(args.scenario.as_deref(), &args.configs)
        .map_err(bad_input)?;
    let config = Config::load(&sources).map_err(bad_input)?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("run-{}", run.as_str())));
    std::fs::create_dir_all(&out)
        .map_err(|e| runtime(format!("cannot create {}: {e}", out.display())))?;
    // A restart starts a fresh estimate where the last recorded one was.
    let earlier = earlier_incarnations(&out, RECORDING_STEM, args.restart.incarnation);
    let resumed: Option<State> = last_recorded(&earlier, topic::STATE.name);
    let (pose, camera_angle) =
        resumed.map_or((args.start, 0.0), |s| (s.robot_pose, s.camera_angle));
    let mut node = ControlNode::new(&config, pose, camera_angle).map_err(bad_input)?;
    // ... and takes its plan up at the waypoint it was on, not at the plan's first one.
    let resumed_plan = last_recorded::<ControlStatus>(&earlier, topic::CONTROL_STATUS.name)
        .filter(|s| s.plan_id != 0)
        .map(|s| FollowerResume {
            plan_id: s.plan_id,
            waypoint_index: s.waypoint_index,
            reached: ControlState::from_wire(s.state) == Some(ControlState::Reached),
        });
    if let Some(r) = resumed_plan {
        node.resume_plan(r);
    }
    let recording = incarnation_file(&out, RECORDING_STEM, args.restart.incarnation);

    // The recorder's thread starts before the loop thread turns SCHED_FIFO, so it stays normal.
    let (recorder, recorder_handle) = if args.record {
        let clock = if args.lockstep {
            RecordedClock::Simulated
        } else {
            RecordedClock::Wall
        };
        let info = RecordingInfo::new(&config, clock, pose, camera_angle, args.restart.incarnation);
        let (r, h) = TickRecorder::start(&recording, DEFAULT_RING_BYTES, &info).map_err(runtime)?;
        (Some(r), Some(h))
    } else {
        (None, None)
    };
    let transport = IpcTransport::new(&run, NODE_NAME).map_err(runtime)?;
    let mut control = ControlLoop::new(&config, node, &transport, recorder).map_err(runtime)?;
    if let Some(s) = &resumed {
        eprintln!(
            "rt-core: incarnation {}: fresh estimate at the last recorded pose ({:.3}, {:.3}, {:.3})",
            args.restart.incarnation, s.robot_pose[0], s.robot_pose[1], s.robot_pose[2]
        );
    }
    if let Some(r) = resumed_plan {
        eprintln!(
            "rt-core: incarnation {}: plan {} resumes at waypoint {}{}",
            args.restart.incarnation,
            r.plan_id,
            r.waypoint_index,
            if r.reached { " (reached)" } else { "" }
        );
    }
    if args.lockstep {
        return run_lockstep(
            &args,
            &run,
            &out,
            control,
            &transport,
            recorder_handle,
            &recording,
        );
    }

    let limit = RunLimit {
        duration_ns: args.duration_s.map(|s| (s * 1e9).round() as u64),
        max_ticks: None,
    };
    let report = control.run(limit, publishers::process::stop_flag(), &mut NoHook);

    if let Some(h) = recorder_handle {
        h.finish()
            .map_err(|e| runtime(format!("{}: {e}", recording.display())))?;
    }
    write_control_counters(&out, args.restart.incarnation, &control.node().totals())?;
    let latency = LatencyReport::new(control.settings(), &report, control.latency());
    write_reports(&out, &latency, control.latency()).map_err(|e| {
        runtime(format!(
            "cannot write the reports into {}: {e}",
            out.display()
        ))
    })?;
    Ok(format!(
        "rt-core {}: {} -> {}",
        run.as_str(),
        latency.summary_line(),
        out.display()
    ))
}

/// The lockstep member: one control tick per barrier step, at the step's simulated time.
fn run_lockstep(
    args: &Args,
    run: &RunId,
    out: &std::path::Path,
    mut control: ControlLoop<IpcTransport>,
    transport: &IpcTransport,
    recorder_handle: Option<publishers::recorder::RecorderHandle>,
    recording: &std::path::Path,
) -> Result<String, Failure> {
    control.set_lossless_recording(true);
    let mut member =
        Member::new(transport, MemberId::Control, args.restart.incarnation, 0).map_err(runtime)?;
    let (mut first_ns, mut last_ns) = (None, 0);
    // Barrier::End or Barrier::Interrupted end the run.
    while let Barrier::Step(now_ns) = member
        .wait(publishers::process::stop_flag())
        .map_err(runtime)?
    {
        control.step_simulated(now_ns);
        member.done(now_ns).map_err(runtime)?;
        first_ns.get_or_insert(now_ns);
        last_ns = now_ns;
    }
    if let Some(h) = recorder_handle {
        h.finish()
            .map_err(|e| runtime(format!("{}: {e}", recording.display())))?;
    }
    write_control_counters(out, args.restart.incarnation, &control.node().totals())?;
    let hash = control.output_hash();
    let report = serde_json::json!({
        "executive": "multi-process lockstep",
        "run_id": run.as_str(),
        "incarnation": args.restart.incarnation,
        "ticks": hash.ticks(),
        "output_hash": hash.hex(),
        "first_tick_ns": first_ns.unwrap_or(0),
        "last_tick_ns": last_ns,
        "recorder_dropped": control.recorder_dropped(),
    });
    let name = if args.restart.incarnation == 0 {
        "control.json".to_owned()
    } else {
        format!("control.{}.json", args.restart.incarnation)
    };
    let path = out.join(name);
    model::regular_file::write_regular(&path, format!("{report:#}\n"))
        .map_err(|e| runtime(format!("cannot write {}: {e}", path.display())))?;
    Ok(format!(
        "rt-core {}: lockstep, {} ticks, output hash {} -> {}",
        run.as_str(),
        hash.ticks(),
        hash.hex(),
        out.display()
    ))
}

/// Writes the safety layer's and the smoothness counters to `control_counters.json` (incarnation
/// K > 0: `control_counters.K.json`, beside the earlier incarnations' files) for the evaluation.
fn write_control_counters(
    out: &std::path::Path,
    incarnation: u32,
    totals: &rt_core::safety::Totals,
) -> Result<(), Failure> {
    let name = if incarnation == 0 {
        rt_core::safety::CONTROL_COUNTERS_JSON.to_owned()
    } else {
        format!("control_counters.{incarnation}.json")
    };
    let path = out.join(name);
    let text = serde_json::to_string_pretty(totals).map_err(runtime)?;
    model::regular_file::write_regular(&path, text + "\n")
        .map_err(|e| runtime(format!("cannot write {}: {e}", path.display())))
}

fn main() -> ExitCode {
    publishers::process::create_files_owner_only();
    let args = match publishers::process::parse_command_line::<Args>("rt-core") {
        Ok(args) => args,
        Err(code) => return code,
    };
    exit_with("rt-core", run(args))
}
