//! sensor-player: a recorded run's sensor topics published again over iceoryx2, at their recorded
//! offsets on CLOCK_MONOTONIC, exactly as `sim-bridge --realtime` publishes them (the same
//! services `swivel/<run-id>/<topic>`, the same messages with new stamps), so that rt-core and the
//! planner run live on a log, as they would on a hardware driver. Open loop: the motor commands
//! they send are recorded, and move nothing.
//!
//! ```text
//! sensor-player --run-id ID --from RUN_DIR [--out DIR] [--incarnation K] [--duration S]
//!               [--wait-for-control S] [--no-record-topics LIST]
//! ```
//!
//! It reads `RUN_DIR/sim.mcap` and the restarted incarnations' `sim.K.mcap` in order
//! ([`sim_bridge::replay::source`]) and plays their `imu/base`, `imu/camera`, `encoders/wheels`,
//! `encoders/camera`, `scan`, `camera` and `ground_truth` messages in recorded order: each is
//! stamped with its recorded offset from the first one on the new clock, numbered per topic from
//! 0, and published at its stamp ([`sim_bridge::replay::schedule`]). `--out DIR` records what it
//! published and the commands it received to `DIR/sim.mcap` (`sim.K.mcap` for incarnation K), the
//! same topics as sim-bridge records, minus those named in `--no-record-topics`. `--wait-for-control
//! S` holds the first message back until rt-core's first motor command arrives (at most S s), so
//! that no start of the log is lost to a control process still starting up. `--incarnation K`
//! (K > 0: the supervisor restarted it) carries on after the last message the earlier incarnations
//! recorded in DIR.
//!
//! It exits 0 when the recording is played out, at `--duration` s of recorded time from the
//! recording's first message, or on SIGINT/SIGTERM (recording finished). Bad arguments, no
//! recording in RUN_DIR, or one without the sensor topics (switched off, or by an older
//! sim-bridge): one line, exit 2. A damaged or truncated recording plays its readable prefix and
//! says so on stderr. A transport or recording failure: one line, exit 1.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, Instant};

use publishers::process::{Failure, bad_input, exit_with, runtime};
use publishers::recorder::{earlier_incarnations, incarnation_file};
use publishers::transport::RunId;
use publishers::transport::ipc::IpcTransport;
use sim_bridge::process::SimPorts;
use sim_bridge::recording::{SimRecorder, SimTopic, SimTopics};
use sim_bridge::replay::resume::resume_position;
use sim_bridge::replay::source::STEM;
use sim_bridge::replay::{PLAYED, load_recorded_run};

/// The iceoryx2 node name of this process.
const NODE_NAME: &str = "swivel-sensor-player";
/// Commands taken off the subscriber per wake-up; its buffer holds fewer.
const MAX_COMMANDS: usize = 64;
/// How often the wait for rt-core's first command looks.
const WAIT_POLL: Duration = Duration::from_millis(1);

/// Plays a recorded run's sensor topics into live rt-core and planner processes, in real time, as a
/// hardware driver would.
#[derive(clap::Parser)]
#[command(
    name = "sensor-player",
    version,
    after_help = "Exit status: 0 done, 2 bad arguments or recording, 1 runtime failure."
)]
struct Args {
    /// The run's id: its services are swivel/ID/<topic>
    #[arg(long, value_name = "ID", value_parser = |v: &str| RunId::new(v).map_err(|e| e.to_string()))]
    run_id: RunId,
    /// The run directory whose sim.mcap is played
    #[arg(long, value_name = "RUN_DIR")]
    from: PathBuf,
    /// Where this player's own recording goes (not the played directory)
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    #[command(flatten)]
    restart: publishers::process::IncarnationArg,
    /// Stop after S seconds, in (0, 1e7] (default: when the recording is played out)
    #[arg(long = "duration", value_name = "S", value_parser = publishers::process::parse_duration_seconds, allow_hyphen_values = true)]
    duration_s: Option<f64>,
    /// Wait up to S seconds for rt-core's first command before playing
    #[arg(long = "wait-for-control", value_name = "S", value_parser = publishers::process::parse_duration_seconds, allow_hyphen_values = true)]
    wait_for_control_s: Option<f64>,
    /// Topics to leave out of this player's recording, comma-separated
    #[arg(long = "no-record-topics", value_name = "LIST", default_value = "", hide_default_value = true, value_parser = |v: &str| SimTopics::without_list(v).map_err(|e| e.to_string()))]
    record: SimTopics,
}

/// Whether `a` and `b` name the same existing directory.
fn same_dir(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    }
}

/// Why playing stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum End {
    PlayedOut,
    Duration,
    Interrupted,
}

fn run(args: &Args) -> Result<String, Failure> {
    if let Some(out) = &args.out
        && same_dir(out, &args.from)
    {
        return Err(bad_input(format!(
            "--out {} is the recording's own directory: the player would overwrite what it plays",
            out.display()
        )));
    }
    let recorded = load_recorded_run(&args.from).map_err(bad_input)?;
    for damage in &recorded.damage {
        eprintln!("sensor-player: {damage}");
    }
    let schedule = &recorded.schedule;
    if schedule.backwards() > 0 {
        eprintln!(
            "sensor-player: {} messages left out: stamped before their topic's previous one \
             (incarnations' recordings overlap)",
            schedule.backwards()
        );
    }
    let from = match &args.out {
        Some(dir) if args.restart.incarnation > 0 => resume_position(
            schedule,
            &earlier_incarnations(dir, STEM, args.restart.incarnation),
        ),
        _ => 0,
    };
    let first_ns = schedule.entries().first().map_or(0, |e| e.stamp_ns);
    let end_offset_ns = args.duration_s.map(|s| (s * 1e9).round() as u64);

    let mut recorder = match &args.out {
        Some(dir) => {
            std::fs::create_dir_all(dir)
                .map_err(|e| runtime(format!("cannot create {}: {e}", dir.display())))?;
            let path = incarnation_file(dir, STEM, args.restart.incarnation);
            Some(
                SimRecorder::create(&path, args.record, false)
                    .map_err(|e| runtime(format!("{}: {e}", path.display())))?,
            )
        }
        None => None,
    };
    let transport = IpcTransport::new(&args.run_id, NODE_NAME).map_err(runtime)?;
    let mut ports = SimPorts::open(&transport).map_err(runtime)?;
    publishers::process::install_stop_handlers().map_err(runtime)?;

    let mut commands = 0u64;
    let mut take_commands = |ports: &mut SimPorts<IpcTransport>,
                             recorder: &mut Option<SimRecorder>|
     -> Result<usize, Failure> {
        let n = ports
            .drain_commands(MAX_COMMANDS, |c| {
                if let Some(r) = recorder.as_mut() {
                    r.record_command(c);
                }
            })
            .map_err(runtime)?;
        commands += n as u64;
        Ok(n)
    };

    if let Some(wait_s) = args.wait_for_control_s {
        let waiting = Instant::now();
        let limit = Duration::from_secs_f64(wait_s);
        while take_commands(&mut ports, &mut recorder)? == 0 {
            if publishers::process::stop_requested() {
                break;
            }
            if waiting.elapsed() >= limit {
                eprintln!(
                    "sensor-player: no motor command from rt-core within {wait_s} s: playing anyway"
                );
                break;
            }
            std::thread::sleep(WAIT_POLL);
        }
    }

    let started = Instant::now();
    let base_ns = publishers::process::monotonic_ns();
    let mut played = [0u64; SimTopic::ALL.len()];
    let mut end = End::PlayedOut;
    for (i, due) in schedule.play(from, base_ns).enumerate() {
        if publishers::process::stop_requested() {
            end = End::Interrupted;
            break;
        }
        let recorded_ns = schedule.entries()[from + i].stamp_ns;
        if end_offset_ns.is_some_and(|end| recorded_ns.saturating_sub(first_ns) >= end) {
            end = End::Duration;
            break;
        }
        // A signal ends the sleep early; the next message then sees the stop flag.
        if publishers::process::sleep_until_ns(due.due_ns).is_err()
            && publishers::process::stop_requested()
        {
            end = End::Interrupted;
            break;
        }
        take_commands(&mut ports, &mut recorder)?;
        ports.publish(&due).map_err(runtime)?;
        if let Some(r) = recorder.as_mut() {
            r.record_due(&due);
        }
        played[due.topic as usize] += 1;
    }
    take_commands(&mut ports, &mut recorder)?;

    let mut recorded_to = String::new();
    if let Some(r) = recorder {
        let path = r.path().to_path_buf();
        let stats = r
            .finish()
            .map_err(|e| runtime(format!("{}: {e}", path.display())))?;
        if stats.dropped > 0 {
            eprintln!(
                "sensor-player: {}: {} messages dropped (the recorder fell behind)",
                path.display(),
                stats.dropped
            );
        }
        recorded_to = format!(" -> {}", path.display());
    }
    let total: u64 = played.iter().sum();
    let per_topic: Vec<String> = PLAYED
        .iter()
        .map(|t| format!("{} {}", t.name(), played[*t as usize]))
        .collect();
    let resumed = if from > 0 {
        format!(", resumed at message {from}")
    } else {
        String::new()
    };
    let ended = match end {
        End::PlayedOut => "played out",
        End::Duration => "stopped at --duration",
        End::Interrupted => "interrupted",
    };
    Ok(format!(
        "sensor-player {}: {total} of {} messages of {} ({}){resumed} in {:.2} s, {ended}; {commands} \
         motor commands received{recorded_to}",
        args.run_id.as_str(),
        schedule.len(),
        args.from.display(),
        per_topic.join(", "),
        started.elapsed().as_secs_f64(),
    ))
}

fn main() -> ExitCode {
    publishers::process::create_files_owner_only();
    let args = match publishers::process::parse_command_line::<Args>("sensor-player") {
        Ok(args) => args,
        Err(code) => return code,
    };
    exit_with("sensor-player", run(&args))
}
