//! Deterministic replay of a control recording: rebuild the control node from the recording's own
//! configuration, restore it from a keyframe, feed it every recorded tick's inputs at the tick's
//! recorded time and under its recorded NMPC budget, and compare everything it publishes with
//! what was recorded, bit for bit. The first difference is reported with its tick, time, topic,
//! field and both values.
//!
//! Lockstep and real-time recordings replay the same way: the recording holds what the node
//! consumed at each tick (not what the sensors sent), the `now` it was handed, how many
//! interior-point iterations a deadline-cut solve ran (replayed as an iteration budget), and the
//! executive's counters that go into the diagnostics (see [`TickRecord`]). Same binary, same
//! recording ⇒ same bits; a different build may differ (floating-point code generation, libm), and
//! [`ReplayOutcome::build_matches`] says whether the builds agree.

pub mod fields;
pub mod recorded;

use thiserror::Error;

use model::config::Config;
use publishers::msg::control::{ControlStatus, MotorCommand};
use publishers::msg::diagnostics::Diagnostics;
use publishers::msg::state::State;
use publishers::recorder::RecordedMessage;
use publishers::topic;

use crate::executive::keyframe::{
    BuildId, INFO_TOPIC, InfoError, KEYFRAME_CAPACITY, KEYFRAME_TOPIC, RecordingInfo,
};
use crate::executive::published::{Published, publishable};
use crate::executive::tick_record::{TICK_TOPIC, TickRecord};
use crate::node::ControlNode;
use crate::node::snapshot::SnapshotError;
use fields::{FieldDiff, Fields, first_difference};
use recorded::{Item, RecordedTick, Ticks};

/// Why a recording could not be replayed at all (a divergence is an outcome, not an error).
#[derive(Debug, Error)]
pub enum ReplayError {
    #[error("not a replayable control recording: it has no rt/info record")]
    NoInfo,
    #[error(transparent)]
    Info(#[from] InfoError),
    #[error("the recorded configuration does not load: {0}")]
    Config(String),
    #[error("the control node cannot be built from the recorded configuration: {0}")]
    Node(String),
    #[error("the recording has no keyframe to start from")]
    NoKeyframes,
    /// A crash or a cut between a keyframe and the rest of its tick, before any tick completed.
    #[error("the recording ends inside tick {tick}, its first keyframe's: nothing to replay")]
    EndsBeforeFirstTick { tick: u64 },
    #[error("keyframe of tick {tick}: {source}")]
    Snapshot { tick: u64, source: SnapshotError },
    #[error("malformed recording: {0}")]
    Malformed(String),
    #[error("tick {tick} was not recorded completely ({what}): the recorder ring overflowed")]
    Incomplete { tick: u64, what: String },
}

/// Where to start.
#[derive(Debug, Clone, Copy, Default)]
pub struct ReplayOptions {
    /// Start at the last keyframe released at or before this time (ns, on the recording's clock);
    /// `None`, or a time before the first keyframe, starts at the first keyframe (tick 0).
    pub from_ns: Option<u64>,
}

/// The first output that came out different.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Divergence {
    pub tick: u64,
    /// The tick's release time, ns, on the recording's clock.
    pub release_ns: u64,
    /// The `now` the node was handed, ns.
    pub node_now_ns: u64,
    pub topic: String,
    pub field: String,
    pub recorded: String,
    pub replayed: String,
}

/// How a replay went.
#[derive(Debug, Clone)]
pub struct ReplayOutcome {
    pub info: RecordingInfo,
    /// The recording build's target, profile and features equal this one's.
    pub build_matches: bool,
    /// The tick of the keyframe the replay started from.
    pub start_tick: u64,
    /// That keyframe's release time, ns.
    pub start_ns: u64,
    /// The release time of the recording's first keyframe, ns.
    pub first_ns: u64,
    /// Ticks re-executed and compared (the diverging one included).
    pub ticks: u64,
    /// Keyframes after the start whose state the replayed node reproduced exactly.
    pub keyframes_matched: u64,
    pub divergence: Option<Divergence>,
    /// The recording ends inside a tick (a crash or truncation); that tick was not replayed.
    pub partial_tail: bool,
}

/// The recording's info, from its first messages.
pub fn recording_info(messages: &[RecordedMessage]) -> Result<RecordingInfo, ReplayError> {
    // The recorder pushes the info before anything else.
    let first = messages.first().filter(|m| m.topic == INFO_TOPIC);
    match first.map(|m| Ticks::new(std::slice::from_ref(m)).next()) {
        Some(Some(Ok(Item::Info(info)))) => Ok(info.decode()?),
        Some(Some(Err(e))) => Err(e),
        _ => Err(ReplayError::NoInfo),
    }
}

/// The release time of the recording's first keyframe (its tick 0), ns.
pub fn first_keyframe_ns(messages: &[RecordedMessage]) -> Option<u64> {
    messages
        .iter()
        .find(|m| m.topic == KEYFRAME_TOPIC)
        .map(|m| m.stamp_ns)
}

/// Replays `messages` (a control recording's, in order) from the keyframe `options` chooses.
pub fn replay(
    messages: &[RecordedMessage],
    options: ReplayOptions,
) -> Result<ReplayOutcome, ReplayError> {
    let info = recording_info(messages)?;
    let config = Config::from_resolved_toml("the recording's rt/info", &info.config_toml)
        .map_err(|e| ReplayError::Config(e.to_string()))?;
    let mut node = ControlNode::new(&config, info.initial_pose, info.initial_camera_angle)
        .map_err(|e| ReplayError::Node(e.to_string()))?;

    // Keyframes are stamped with their tick's release time and numbered by the tick.
    let keyframes: Vec<(u64, u64)> = messages
        .iter()
        .filter(|m| m.topic == KEYFRAME_TOPIC)
        .map(|m| (m.seq, m.stamp_ns))
        .collect();
    let &first = keyframes.first().ok_or(ReplayError::NoKeyframes)?;
    let (start_tick, start_ns) = match options.from_ns {
        None => first,
        Some(from_ns) => keyframes
            .iter()
            .rev()
            .find(|(_, t)| *t <= from_ns)
            .copied()
            .unwrap_or(first),
    };

    let mut outcome = ReplayOutcome {
        build_matches: info.build == BuildId::current(),
        info,
        start_tick,
        start_ns,
        first_ns: first.1,
        ticks: 0,
        keyframes_matched: 0,
        divergence: None,
        partial_tail: false,
    };
    let mut held = [0.0; 4];
    let mut started = false;
    let mut state_buf = vec![0u8; KEYFRAME_CAPACITY];
    let mut ticks = Ticks::new(messages);
    for item in ticks.by_ref() {
        let Item::Tick(tick) = item? else {
            continue;
        };
        let at = tick.record.tick;
        if let Some(k) = &tick.keyframe {
            let bytes = k.state_bytes().ok_or_else(|| {
                ReplayError::Malformed(format!("keyframe of tick {at} claims {} bytes", k.len))
            })?;
            if !started && at == start_tick {
                node.restore_state(bytes)
                    .map_err(|source| ReplayError::Snapshot { tick: at, source })?;
                held = k.held;
                started = true;
            } else if started {
                let len = node
                    .save_state(&mut state_buf)
                    .map_err(|source| ReplayError::Snapshot { tick: at, source })?;
                if let Some(d) = keyframe_difference(bytes, &state_buf[..len], &k.held, &held) {
                    outcome.divergence = Some(divergence(&tick, KEYFRAME_TOPIC, d));
                    break;
                }
                outcome.keyframes_matched += 1;
            }
        }
        if !started {
            continue;
        }
        outcome.ticks += 1;
        if let Some(d) = replay_tick(&mut node, &mut held, &tick) {
            outcome.divergence = Some(divergence(&tick, d.0, d.1));
            break;
        }
    }
    if outcome.divergence.is_none() {
        outcome.partial_tail = ticks.partial_tail();
    }
    if !started && outcome.partial_tail {
        return Err(ReplayError::EndsBeforeFirstTick { tick: start_tick });
    }
    if !started {
        return Err(ReplayError::Malformed(format!(
            "the keyframe of tick {start_tick} is not followed by its tick"
        )));
    }
    Ok(outcome)
}

fn divergence(tick: &RecordedTick, topic: &str, d: FieldDiff) -> Divergence {
    Divergence {
        tick: tick.record.tick,
        release_ns: tick.record.release_ns,
        node_now_ns: tick.record.node_now_ns,
        topic: topic.to_owned(),
        field: d.field,
        recorded: d.recorded,
        replayed: d.replayed,
    }
}

/// Re-executes one tick; the first difference from the recording, if any.
fn replay_tick(
    node: &mut ControlNode,
    held: &mut [f64; 4],
    tick: &RecordedTick,
) -> Option<(&'static str, FieldDiff)> {
    let r = &tick.record;
    node.estimate(r.node_now_ns, &tick.inputs.as_inputs());
    let out = *node.control(r.node_now_ns, &r.replay_budget());
    let Published {
        command,
        state,
        status,
        diagnostics,
    } = publishable(
        &out,
        r.mode(),
        held,
        &r.counts,
        tick.inputs.as_inputs().newest_sensor_stamp_ns(),
    );
    let o = &tick.outputs;
    compare::<MotorCommand>(topic::CMD_MOTORS.name, o.command.as_ref(), Some(&command))
        .or_else(|| compare::<State>(topic::STATE.name, o.state.as_ref(), Some(&state)))
        .or_else(|| {
            compare::<ControlStatus>(topic::CONTROL_STATUS.name, o.status.as_ref(), Some(&status))
        })
        .or_else(|| {
            compare::<Diagnostics>(
                topic::DIAGNOSTICS.name,
                o.diagnostics.as_ref(),
                diagnostics.as_ref(),
            )
        })
        .or_else(|| solve_difference(r, &out).map(|d| (TICK_TOPIC, d)))
}

fn compare<T: Fields>(
    topic: &'static str,
    recorded: Option<&T>,
    replayed: Option<&T>,
) -> Option<(&'static str, FieldDiff)> {
    let shown = |m: Option<&T>| {
        if m.is_some() {
            "published"
        } else {
            "not published"
        }
    };
    match (recorded, replayed) {
        (Some(a), Some(b)) => first_difference(a, b).map(|d| (topic, d)),
        (None, None) => None,
        (a, b) => Some((
            topic,
            FieldDiff {
                field: "(message)".into(),
                recorded: shown(a).into(),
                replayed: shown(b).into(),
            },
        )),
    }
}

/// The NMPC's iteration counts and how it ended, as the tick record has them.
fn solve_difference(r: &TickRecord, out: &crate::node::ControlOutputs) -> Option<FieldDiff> {
    let mut replayed: TickRecord = bytemuck::Zeroable::zeroed();
    replayed.set_solve(out.solve.as_ref());
    let checks = [
        ("solve_status", r.solve_status, replayed.solve_status),
        ("sqp_iterations", r.sqp_iterations, replayed.sqp_iterations),
        ("ipm_iterations", r.ipm_iterations, replayed.ipm_iterations),
        ("deadline_cut", r.deadline_cut, replayed.deadline_cut),
    ];
    checks
        .iter()
        .find(|(_, a, b)| a != b)
        .map(|(name, a, b)| FieldDiff {
            field: (*name).to_owned(),
            recorded: a.to_string(),
            replayed: b.to_string(),
        })
}

fn keyframe_difference(
    recorded: &[u8],
    replayed: &[u8],
    recorded_held: &[f64; 4],
    replayed_held: &[f64; 4],
) -> Option<FieldDiff> {
    if let Some(i) = (0..4).find(|&i| recorded_held[i].to_bits() != replayed_held[i].to_bits()) {
        return Some(FieldDiff {
            field: format!("held[{i}]"),
            recorded: format!("{:?}", recorded_held[i]),
            replayed: format!("{:?}", replayed_held[i]),
        });
    }
    if recorded == replayed {
        return None;
    }
    let at = recorded
        .iter()
        .zip(replayed)
        .position(|(a, b)| a != b)
        .unwrap_or(recorded.len().min(replayed.len()));
    Some(FieldDiff {
        field: format!(
            "state byte {at} (of {} recorded, {} replayed)",
            recorded.len(),
            replayed.len()
        ),
        recorded: recorded
            .get(at)
            .map_or("end".into(), |b| format!("0x{b:02x}")),
        replayed: replayed
            .get(at)
            .map_or("end".into(), |b| format!("0x{b:02x}")),
    })
}
