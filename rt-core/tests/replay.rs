//! Replay of control recordings: a real-time recording (wall clock, NMPC solves cut by their
//! deadline, stalls that push the loop into hold and safe stop) replays bit-identical, from its
//! first tick and from any keyframe; a changed input or output, a flipped byte, a cut file and a
//! lost message are each reported, never passed as identical; a snapshot restores the node
//! exactly.

mod executive_support;

use std::sync::atomic::AtomicBool;
use std::time::Duration;

use executive_support::{Driver, PlantFeed, start_pose, temp_dir};
use model::config::Config;
use publishers::msg::imu::Imu;
use publishers::msg::state::State;
use publishers::recorder::{RecordedMessage, RecordingEnd, read_recording, write_messages};
use publishers::topic;
use publishers::transport::RunId;
use publishers::transport::local::LocalTransport;
use rt_core::executive::keyframe::KEYFRAME_TOPIC;
use rt_core::executive::tick_record::TICK_TOPIC;
use rt_core::executive::{
    ControlLoop, DEFAULT_RING_BYTES, Mode, RecordedClock, RecordingInfo, RunLimit, TickRecord,
    TickRecorder,
};
use rt_core::node::ControlNode;
use rt_core::node::snapshot::SnapshotError;
use rt_core::replay::{ReplayError, ReplayOptions, replay};

const TICKS: u64 = 600;
const KEYFRAME_EVERY: u64 = 100;
/// The NMPC's wall budget: short enough that most solves are cut on any machine (at 1 ms a faster
/// machine cut only 17 of 600), long enough that the robot moves.
const DEADLINE_S: f64 = 0.0003;

/// A real-time run of `TICKS` ticks in process with a 0.3 ms NMPC deadline (most solves are cut)
/// and ticks 200–211 stalled past their deadline (hold after three misses, safe stop after ten).
/// Returns the recording's bytes and the loop's tick records.
fn record_realtime() -> (Vec<u8>, Vec<TickRecord>) {
    let mut config = Config::default();
    config.nmpc.solve_deadline = DEADLINE_S;
    let transport = LocalTransport::new(&RunId::new("replay").unwrap());
    let node = ControlNode::new(&config, start_pose(), 0.0).unwrap();
    let dir = temp_dir("replay");
    let path = dir.join("control.mcap");
    let info = RecordingInfo::new(&config, RecordedClock::Wall, start_pose(), 0.0, 0);
    let (recorder, handle) = TickRecorder::start(&path, DEFAULT_RING_BYTES, &info).unwrap();
    let mut control = ControlLoop::new(&config, node, &transport, Some(recorder)).unwrap();
    control.set_keyframe_interval(KEYFRAME_EVERY);
    let feed = PlantFeed::new(&config, &transport);
    let mut driver = Driver::new(Some(feed), TICKS as usize);
    driver.stalls = (200..212).map(|t| (t, Duration::from_millis(12))).collect();
    control.run(
        RunLimit {
            duration_ns: None,
            max_ticks: Some(TICKS),
        },
        &AtomicBool::new(false),
        &mut driver,
    );
    drop(control);
    let stats = handle.finish().unwrap();
    assert_eq!(stats.dropped, 0, "the recorder ring overflowed");
    let bytes = std::fs::read(&path).unwrap();
    std::fs::remove_dir_all(&dir).ok();
    (bytes, driver.records)
}

/// One recording shared by the tests of this file (a real-time run takes seconds).
fn recording() -> &'static (Vec<u8>, Vec<TickRecord>) {
    static RECORDING: std::sync::OnceLock<(Vec<u8>, Vec<TickRecord>)> = std::sync::OnceLock::new();
    RECORDING.get_or_init(record_realtime)
}

fn messages() -> Vec<RecordedMessage> {
    let r = read_recording(&recording().0);
    assert_eq!(r.end, RecordingEnd::Complete);
    r.messages
}

/// The recording with `edit` applied to each message, written anew (valid checksums).
fn rewritten(edit: impl Fn(usize, &mut RecordedMessage)) -> Vec<RecordedMessage> {
    let mut messages = messages();
    for (i, m) in messages.iter_mut().enumerate() {
        edit(i, m);
    }
    let bytes = write_messages(&messages).unwrap();
    let r = read_recording(&bytes);
    assert_eq!(r.end, RecordingEnd::Complete);
    r.messages
}

#[test]
fn a_real_time_recording_with_deadline_cuts_and_stalls_replays_bit_identical() {
    let (_, records) = recording();
    // The paths that make real-time replay hard must have been taken.
    let cut = records.iter().filter(|r| r.deadline_cut != 0).count();
    assert!(cut > 50, "only {cut} solves were cut by the deadline");
    assert!(
        records.iter().any(|r| r.mode() == Mode::Hold),
        "no hold tick"
    );
    assert!(
        records.iter().any(|r| r.mode() == Mode::SafeStop),
        "no safe-stop tick"
    );
    assert!(records.iter().any(|r| r.missed != 0));

    let outcome = replay(&messages(), ReplayOptions::default()).unwrap();
    assert_eq!(outcome.divergence, None);
    assert_eq!(outcome.ticks, records.len() as u64);
    assert_eq!(outcome.start_tick, 0);
    assert_eq!(outcome.keyframes_matched, (TICKS - 1) / KEYFRAME_EVERY);
    assert!(outcome.build_matches);
    assert!(!outcome.partial_tail);
    assert_eq!(outcome.info.clock, RecordedClock::Wall);
}

#[test]
fn replay_from_a_keyframe_agrees_with_the_full_replay() {
    let messages = messages();
    let keyframes: Vec<(u64, u64)> = messages
        .iter()
        .filter(|m| m.topic == KEYFRAME_TOPIC)
        .map(|m| (m.seq, m.stamp_ns))
        .collect();
    assert_eq!(keyframes.len() as u64, TICKS / KEYFRAME_EVERY);
    let (tick, stamp) = keyframes[3];
    // Any time from that keyframe up to the next starts there.
    for from_ns in [stamp, stamp + 5_000_000] {
        let o = replay(
            &messages,
            ReplayOptions {
                from_ns: Some(from_ns),
            },
        )
        .unwrap();
        assert_eq!(o.start_tick, tick);
        assert_eq!(o.start_ns, stamp);
        assert_eq!(o.divergence, None);
        assert_eq!(o.ticks, TICKS - tick);
        assert_eq!(o.keyframes_matched, keyframes.len() as u64 - 4);
    }
    // Before the first keyframe: from the start.
    let o = replay(&messages, ReplayOptions { from_ns: Some(0) }).unwrap();
    assert_eq!((o.start_tick, o.ticks), (0, TICKS));
}

/// Index of the `n`-th message on `topic` recorded after tick `after`'s record.
fn index_after_tick(messages: &[RecordedMessage], after: u64, topic: &str) -> usize {
    let tick_end = messages
        .iter()
        .position(|m| m.topic == TICK_TOPIC && m.seq == after)
        .unwrap();
    tick_end
        + 1
        + messages[tick_end + 1..]
            .iter()
            .position(|m| m.topic == topic)
            .unwrap()
}

#[test]
fn a_changed_output_is_the_first_divergence_with_its_field_and_values() {
    let target = index_after_tick(&messages(), 299, topic::STATE.name);
    let edited = rewritten(|i, m| {
        if i == target {
            let mut s: State = bytemuck::pod_read_unaligned(&m.payload);
            s.robot_pose[1] += 1e-9;
            m.payload = bytemuck::bytes_of(&s).to_vec();
        }
    });
    let tampered: State = bytemuck::pod_read_unaligned(&edited[target].payload);
    let o = replay(&edited, ReplayOptions::default()).unwrap();
    let d = o.divergence.expect("a changed state must diverge");
    assert_eq!(d.tick, 300);
    assert_eq!(d.topic, "state");
    assert_eq!(d.field, "robot_pose[1]");
    assert!(
        d.recorded
            .starts_with(&format!("{:?}", tampered.robot_pose[1])),
        "{}",
        d.recorded
    );
    assert_ne!(d.recorded, d.replayed);
    assert_eq!(o.ticks, 301);
}

#[test]
fn a_changed_input_makes_the_outputs_diverge() {
    let target = index_after_tick(&messages(), 349, topic::IMU_BASE.name);
    let edited = rewritten(|i, m| {
        if i == target {
            let mut imu: Imu = bytemuck::pod_read_unaligned(&m.payload);
            imu.gyro[2] += 0.01;
            m.payload = bytemuck::bytes_of(&imu).to_vec();
        }
    });
    let o = replay(&edited, ReplayOptions::default()).unwrap();
    let d = o
        .divergence
        .expect("a changed input must show in the outputs");
    assert_eq!(d.tick, 350, "the tick that consumed it diverges");
    assert_eq!(d.topic, "state");
}

#[test]
fn a_flipped_byte_is_a_corrupt_chunk_and_the_ticks_before_it_still_replay() {
    let bytes = &recording().0;
    for offset in [bytes.len() / 3, bytes.len() / 2, 2 * bytes.len() / 3] {
        let mut damaged = bytes.clone();
        damaged[offset] ^= 0x20;
        let r = read_recording(&damaged);
        let RecordingEnd::Corrupt { at_byte, .. } = r.end else {
            panic!("a flipped byte at {offset} was not detected: {:?}", r.end);
        };
        assert!(at_byte <= offset as u64);
        let o = replay(&r.messages, ReplayOptions::default()).unwrap();
        assert_eq!(o.divergence, None);
        assert!(o.ticks < TICKS, "{} ticks", o.ticks);
    }
}

#[test]
fn a_truncated_recording_replays_up_to_its_last_complete_tick() {
    let bytes = &recording().0;
    let mut last = 0;
    for k in 1..=12 {
        let cut = bytes.len() * k / 13;
        let r = read_recording(&bytes[..cut]);
        assert!(
            matches!(r.end, RecordingEnd::Truncated { .. }),
            "{:?}",
            r.end
        );
        let recorded_ticks = r.messages.iter().filter(|m| m.topic == TICK_TOPIC).count() as u64;
        match replay(&r.messages, ReplayOptions::default()) {
            Ok(o) => {
                assert_eq!(o.divergence, None);
                assert_eq!(o.ticks, recorded_ticks);
                assert!(o.ticks >= last);
                last = o.ticks;
            }
            // Cut before the first chunk closed: nothing to replay, and it says so.
            Err(
                ReplayError::NoInfo
                | ReplayError::NoKeyframes
                | ReplayError::EndsBeforeFirstTick { .. },
            ) => assert_eq!(recorded_ticks, 0),
            Err(e) => panic!("cut at {cut}: {e}"),
        }
    }
    assert!(last > TICKS / 2);
}

#[test]
fn a_lost_input_message_is_reported_as_an_incomplete_tick() {
    let messages = messages();
    let target = index_after_tick(&messages, 399, topic::IMU_CAMERA.name);
    let mut lost = messages.clone();
    lost.remove(target);
    match replay(&lost, ReplayOptions::default()) {
        Err(ReplayError::Incomplete { tick, what }) => {
            assert_eq!(tick, 400);
            assert!(what.contains("imu/camera"), "{what}");
        }
        other => panic!("expected an incomplete tick, got {other:?}"),
    }
}

#[test]
fn a_recording_without_info_is_not_replayable() {
    let messages: Vec<RecordedMessage> = messages()
        .into_iter()
        .filter(|m| m.topic != "rt/info")
        .collect();
    assert!(matches!(
        replay(&messages, ReplayOptions::default()),
        Err(ReplayError::NoInfo)
    ));
}

#[test]
fn a_snapshot_restores_the_node_exactly_and_bad_bytes_change_nothing() {
    let messages = messages();
    let keyframe = messages
        .iter()
        .filter(|m| m.topic == KEYFRAME_TOPIC)
        .nth(2)
        .unwrap();
    // Keyframe layout: tick, release, held[4], version, len, then the state.
    let len = u32::from_le_bytes(keyframe.payload[52..56].try_into().unwrap()) as usize;
    let state = &keyframe.payload[56..56 + len];

    let mut config = Config::default();
    config.nmpc.solve_deadline = DEADLINE_S;
    let mut node = ControlNode::new(&config, start_pose(), 0.0).unwrap();
    let mut fresh = vec![0u8; 64 * 1024];
    let fresh_len = node.save_state(&mut fresh).unwrap();
    assert_ne!(
        &fresh[..fresh_len],
        state,
        "tick 200's state equals a new node's"
    );

    node.restore_state(state).unwrap();
    let mut again = vec![0u8; 64 * 1024];
    let n = node.save_state(&mut again).unwrap();
    assert_eq!(&again[..n], state);

    assert!(matches!(
        node.restore_state(&state[..state.len() / 2]),
        Err(SnapshotError::Decode(_))
    ));
    let n = node.save_state(&mut again).unwrap();
    assert_eq!(&again[..n], state, "a failed restore changed the node");
    assert_eq!(
        node.save_state(&mut again[..64]),
        Err(SnapshotError::TooLarge { capacity: 64 })
    );

    let mut other = config.clone();
    other.nmpc.horizon += 5;
    let mut longer = ControlNode::new(&other, start_pose(), 0.0).unwrap();
    assert_eq!(longer.restore_state(state), Err(SnapshotError::Horizon));
}

#[test]
fn the_recorded_info_names_the_configuration() {
    let info = rt_core::replay::recording_info(&messages()).unwrap();
    let config = Config::from_resolved_toml("info", &info.config_toml).unwrap();
    assert_eq!(config.nmpc.solve_deadline, DEADLINE_S);
    assert_eq!(info.initial_pose, start_pose());
    assert_eq!(messages()[0].topic, "rt/info", "the info comes first");
}
