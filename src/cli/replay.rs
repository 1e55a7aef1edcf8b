//! `swivel replay RUN_DIR [--from T] [--json]`: re-executes the control node over a run's recorded
//! ticks (`control.mcap`, then each restarted incarnation's `control.K.mcap`) and checks that
//! every output comes out bit-identical (see [`rt_core::replay`]).
//!
//! Exit 0: every replayed tick was bit-identical (a recording cut short by a crash replays up to
//! its last complete tick and says so). Exit 1: a divergence, a corrupt recording (a checksum
//! mismatch; the ticks before it are still checked), or a tick the recorder did not record
//! completely. Exit 2: no such directory, no control recording in it, not a replayable one, or a
//! directory whose later recordings are not its restarts' (another run's files copied in).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use publishers::msg::state::State;
use publishers::recorder::{Recording, RecordingEnd, incarnation_file, last_recorded};
use publishers::topic;
use rt_core::executive::keyframe::{BuildId, RecordingInfo};
use rt_core::replay::{
    Divergence, ReplayError, ReplayOptions, ReplayOutcome, first_keyframe_ns, recording_info,
    replay,
};
use serde::Serialize;

use super::{EXIT_BAD_INPUT, EXIT_RUNTIME, say};

/// The control process's recording stem in a run directory.
const STEM: &str = "control";
/// Restarts a supervisor may have made; incarnation files are looked for up to this.
const MAX_INCARNATIONS: u32 = 64;

/// Re-run a recorded run's control ticks and check that every output is bit-identical
#[derive(clap::Args)]
pub struct Args {
    /// A run directory (with control.mcap), or one control recording (.mcap)
    #[arg(value_name = "RUN_DIR")]
    run: PathBuf,
    /// Start at the last keyframe at or before T seconds after the run's first tick (keyframes
    /// are 10 s apart), instead of at the first tick
    #[arg(long, value_name = "T")]
    from: Option<f64>,
    /// Print the outcome as one JSON object on stdout
    #[arg(long)]
    json: bool,
}

/// One file's outcome, as `--json` prints it.
#[derive(Serialize)]
struct FileReport {
    path: String,
    incarnation: u32,
    /// `simulated` (lockstep) or `wall` (real time).
    clock: rt_core::executive::RecordedClock,
    producer: String,
    build_matches: bool,
    start_tick: u64,
    start_s: f64,
    ticks: u64,
    keyframes_matched: u64,
    identical: bool,
    divergence: Option<DivergenceReport>,
    /// `complete`, `truncated` or `corrupt`.
    end: &'static str,
    end_at_byte: Option<u64>,
    end_reason: Option<String>,
    /// The recording ends inside a tick, which was not replayed.
    partial_tail: bool,
}

#[derive(Serialize)]
struct DivergenceReport {
    #[serde(flatten)]
    divergence: Divergence,
    /// Seconds after the run's first tick.
    time_s: f64,
}

#[derive(Serialize)]
struct Report {
    run: String,
    files: Vec<FileReport>,
    ticks: u64,
    identical: bool,
    elapsed_s: f64,
    ticks_per_s: f64,
}

enum Failure {
    BadInput(String),
    Runtime(String),
}

pub fn run(args: &Args) -> ExitCode {
    match replay_run(args) {
        Ok(code) => code,
        Err(Failure::BadInput(line)) => {
            say(&format!("swivel replay: {line}"));
            ExitCode::from(EXIT_BAD_INPUT)
        }
        Err(Failure::Runtime(line)) => {
            say(&format!("swivel replay: {line}"));
            ExitCode::from(EXIT_RUNTIME)
        }
    }
}

/// The control recordings of `run`, with their incarnation numbers, oldest first.
fn recordings(run: &Path) -> Result<Vec<(u32, PathBuf)>, Failure> {
    if run.is_file() {
        return Ok(vec![(0, run.to_path_buf())]);
    }
    if !run.is_dir() {
        return Err(Failure::BadInput(format!(
            "{}: no such run directory or recording",
            run.display()
        )));
    }
    let found: Vec<(u32, PathBuf)> = (0..=MAX_INCARNATIONS)
        .map(|k| (k, incarnation_file(run, STEM, k)))
        .filter(|(_, p)| p.is_file())
        .collect();
    if found.is_empty() {
        return Err(Failure::BadInput(format!(
            "{}: no control recording (control.mcap); was the run made with --no-record?",
            run.display()
        )));
    }
    Ok(found)
}

/// Refuses a file that is not the next incarnation of the run before it: its info must name
/// its place (`control.K.mcap` is incarnation K), and a restarted rt-core starts from the last
/// state its earlier incarnations recorded (`rt-core`'s resume, through the same
/// `last_recorded`), so a file that starts anywhere else was not made by this run's restart (a
/// run's files copied over another's). Checked to the bit, like everything a replay compares.
fn resumes_the_run(
    name: &str,
    info: &RecordingInfo,
    incarnation: u32,
    earlier: &[(u32, PathBuf)],
) -> Result<(), Failure> {
    if info.incarnation != incarnation {
        return Err(Failure::BadInput(format!(
            "{name}: recorded by incarnation {} of its run, not {incarnation}",
            info.incarnation
        )));
    }
    let paths: Vec<PathBuf> = earlier.iter().map(|(_, p)| p.clone()).collect();
    let Some(last) = last_recorded::<State>(&paths, topic::STATE.name) else {
        return Ok(());
    };
    let bits = |p: &[f64]| p.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
    let start = [&info.initial_pose[..], &[info.initial_camera_angle]].concat();
    let resumed = [&last.robot_pose[..], &[last.camera_angle]].concat();
    if bits(&start) != bits(&resumed) {
        return Err(Failure::BadInput(format!(
            "{name}: starts at ({:.3}, {:.3}, {:.3}), not at the last state the run's earlier \
             incarnations recorded ({:.3}, {:.3}, {:.3}): the directory mixes runs",
            start[0], start[1], start[2], resumed[0], resumed[1], resumed[2]
        )));
    }
    Ok(())
}

/// A file with not one readable message is not a recording at all when its walk ended early:
/// says where and why (bad magic, or empty) rather than that it lacks an info record.
fn not_a_recording(name: &str, end: &RecordingEnd) -> Result<(), Failure> {
    match end {
        RecordingEnd::Complete => Ok(()),
        RecordingEnd::Truncated { at_byte: 0 } => Err(Failure::BadInput(format!(
            "{name}: not an MCAP recording: the file is empty"
        ))),
        RecordingEnd::Truncated { at_byte } => Err(Failure::BadInput(format!(
            "{name}: not a replayable control recording: it ends at byte {at_byte}, before its \
             first chunk is complete"
        ))),
        RecordingEnd::Corrupt { at_byte, reason } => Err(Failure::BadInput(format!(
            "{name}: not an MCAP recording: {reason} at byte {at_byte}"
        ))),
    }
}

fn end_fields(end: &RecordingEnd) -> (&'static str, Option<u64>, Option<String>) {
    match end {
        RecordingEnd::Complete => ("complete", None, None),
        RecordingEnd::Truncated { at_byte } => ("truncated", Some(*at_byte), None),
        RecordingEnd::Corrupt { at_byte, reason } => {
            ("corrupt", Some(*at_byte), Some(reason.clone()))
        }
    }
}

fn replay_run(args: &Args) -> Result<ExitCode, Failure> {
    if args.from.is_some_and(|t| !(t.is_finite() && t >= 0.0)) {
        return Err(Failure::BadInput(
            "--from must be a time >= 0 in seconds".into(),
        ));
    }
    let files = recordings(&args.run)?;
    let started = Instant::now();
    let mut reports = Vec::with_capacity(files.len());
    // Times are reported from the run's first tick: the first file's first keyframe.
    let mut t0_ns: Option<u64> = None;
    let mut failed = false;
    for (i, (incarnation, path)) in files.iter().enumerate() {
        let name = path.display().to_string();
        let recording = Recording::open(path).map_err(|e| Failure::BadInput(e.to_string()))?;
        if recording.messages.is_empty() {
            not_a_recording(&name, &recording.end)?;
        }
        let info = recording_info(&recording.messages).map_err(|e| classify(&name, e))?;
        if args.run.is_dir() {
            resumes_the_run(&name, &info, *incarnation, &files[..i])?;
        }
        if t0_ns.is_none() {
            t0_ns = first_keyframe_ns(&recording.messages);
        }
        let from_ns = match (args.from, t0_ns) {
            (Some(t), Some(t0)) => Some(t0 + (t * 1e9).round() as u64),
            _ => None,
        };
        // A later incarnation that ends before --from has nothing to check.
        if let (Some(from), Some(last)) = (from_ns, recording.messages.last())
            && last.stamp_ns < from
            && *incarnation > 0
        {
            continue;
        }
        let outcome = replay(&recording.messages, ReplayOptions { from_ns })
            .map_err(|e| classify(&name, e))?;
        let t0 = t0_ns.unwrap_or(outcome.first_ns);
        if !outcome.build_matches {
            let b = BuildId::current();
            say(&format!(
                "swivel replay: warning: {name} was recorded by {} ({:?}); this is swivel {} \
                 {}-{} {} (fma {}, sources {}): bits may differ",
                outcome.info.producer,
                outcome.info.build,
                b.version,
                b.target_arch,
                b.target_os,
                b.profile,
                b.fma,
                b.sources
            ));
        }
        let (end, end_at_byte, end_reason) = end_fields(&recording.end);
        let seconds = |t: u64| t.saturating_sub(t0) as f64 * 1e-9;
        failed |= outcome.divergence.is_some() || end == "corrupt";
        say_outcome(&name, &outcome, &recording.end, &seconds, files.len() > 1);
        reports.push(FileReport {
            path: name,
            incarnation: *incarnation,
            clock: outcome.info.clock,
            producer: outcome.info.producer.clone(),
            build_matches: outcome.build_matches,
            start_tick: outcome.start_tick,
            start_s: seconds(outcome.start_ns),
            ticks: outcome.ticks,
            keyframes_matched: outcome.keyframes_matched,
            identical: outcome.divergence.is_none(),
            divergence: outcome.divergence.map(|d| DivergenceReport {
                time_s: seconds(d.release_ns),
                divergence: d,
            }),
            end,
            end_at_byte,
            end_reason,
            partial_tail: outcome.partial_tail,
        });
        if failed {
            break;
        }
    }
    let elapsed_s = started.elapsed().as_secs_f64();
    let ticks: u64 = reports.iter().map(|r| r.ticks).sum();
    let report = Report {
        run: args.run.display().to_string(),
        identical: !failed,
        ticks,
        elapsed_s,
        ticks_per_s: ticks as f64 / elapsed_s.max(1e-9),
        files: reports,
    };
    let mut out = std::io::stdout().lock();
    let written = if args.json {
        serde_json::to_string(&report)
            .map_err(|e| Failure::Runtime(e.to_string()))
            .and_then(|j| writeln!(out, "{j}").map_err(|e| Failure::Runtime(e.to_string())))
    } else if !failed {
        writeln!(out, "replayed {ticks} ticks: bit-identical")
            .map_err(|e| Failure::Runtime(e.to_string()))
    } else {
        Ok(())
    };
    written?;
    Ok(if failed {
        ExitCode::from(EXIT_RUNTIME)
    } else {
        ExitCode::SUCCESS
    })
}

/// Errors that say the input is not a replayable recording are bad input; an incomplete tick or a
/// malformed record in a recording that is one is a runtime failure.
fn classify(name: &str, e: ReplayError) -> Failure {
    let line = format!("{name}: {e}");
    match e {
        ReplayError::NoInfo
        | ReplayError::Info(_)
        | ReplayError::Config(_)
        | ReplayError::Node(_)
        | ReplayError::NoKeyframes
        | ReplayError::EndsBeforeFirstTick { .. } => Failure::BadInput(line),
        ReplayError::Snapshot { .. }
        | ReplayError::Malformed(_)
        | ReplayError::Incomplete { .. } => Failure::Runtime(line),
    }
}

/// The human-readable account of one file, on stderr (stdout carries the verdict or the JSON).
fn say_outcome(
    name: &str,
    o: &ReplayOutcome,
    end: &RecordingEnd,
    seconds: &dyn Fn(u64) -> f64,
    several: bool,
) {
    let from = format!("from tick {} ({:.3} s)", o.start_tick, seconds(o.start_ns));
    if let Some(d) = &o.divergence {
        say(&format!(
            "{name}: first divergence at tick {} ({:.3} s), replayed {} ticks {from}: {} {}: \
             recorded {}, replayed {}",
            d.tick,
            seconds(d.release_ns),
            o.ticks,
            d.topic,
            d.field,
            d.recorded,
            d.replayed
        ));
        return;
    }
    let verdict = format!("{name}: replayed {} ticks {from}: bit-identical", o.ticks);
    match end {
        RecordingEnd::Complete if several => say(&verdict),
        RecordingEnd::Complete => {}
        RecordingEnd::Truncated { at_byte } => say(&format!(
            "{verdict} up to its last complete tick; the recording is truncated at byte {at_byte}{}",
            if o.partial_tail {
                " (inside a tick, which was left out)"
            } else {
                ""
            }
        )),
        RecordingEnd::Corrupt { at_byte, reason } => say(&format!(
            "{verdict} up to the damage; the recording is corrupt at byte {at_byte} ({reason}): \
             nothing after it was checked"
        )),
    }
}
