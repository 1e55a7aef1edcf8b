use publishers::msg::camera::CameraFrame;
use publishers::msg::control::MotorCommand;
use publishers::msg::encoders::{CameraEncoder, WheelEncoders};
use publishers::msg::ground_truth::GroundTruth;
use publishers::msg::imu::Imu;
use publishers::msg::scan::Scan;
use publishers::recorder::RecordedMessage;
use publishers::{Header, Message};

use super::*;

fn recorded<T: Message>(topic: SimTopic, mut msg: T, stamp_ns: u64, seq: u64) -> RecordedMessage {
    *msg.header_mut() = Header { stamp_ns, seq };
    RecordedMessage {
        topic: topic.name().to_owned(),
        type_name: T::TYPE_NAME.to_owned(),
        stamp_ns,
        seq,
        payload: msg.as_bytes().to_vec(),
    }
}

fn imu(topic: SimTopic, stamp_ns: u64, seq: u64, gyro_z: f64) -> RecordedMessage {
    let mut m: Imu = bytemuck::Zeroable::zeroed();
    m.gyro[2] = gyro_z;
    recorded(topic, m, stamp_ns, seq)
}

fn zeroed<T: Message>(topic: SimTopic, stamp_ns: u64, seq: u64) -> RecordedMessage {
    recorded(topic, <T as bytemuck::Zeroable>::zeroed(), stamp_ns, seq)
}

fn scan(stamp_ns: u64, seq: u64) -> RecordedMessage {
    let mut m: Scan = bytemuck::Zeroable::zeroed();
    m.angle_increment = 0.01;
    recorded(SimTopic::Scan, m, stamp_ns, seq)
}

fn camera(stamp_ns: u64, seq: u64) -> RecordedMessage {
    let mut m: CameraFrame = bytemuck::Zeroable::zeroed();
    m.fov = 1.2;
    recorded(SimTopic::Camera, m, stamp_ns, seq)
}

/// One message of every required topic at `t` ms, the IMUs with their timestamp jitter.
fn step(t_ms: u64, seq: u64, jitter_ns: [i64; 2]) -> Vec<RecordedMessage> {
    let t = t_ms * 1_000_000;
    let jittered = jitter_ns.map(|j| t.checked_add_signed(j).unwrap());
    vec![
        imu(SimTopic::ImuBase, jittered[0], seq, 0.1 * seq as f64),
        imu(SimTopic::ImuCamera, jittered[1], seq, -0.2 * seq as f64),
        zeroed::<WheelEncoders>(SimTopic::EncodersWheels, t, seq),
        zeroed::<CameraEncoder>(SimTopic::EncodersCamera, t, seq),
        scan(t, seq),
        camera(t, seq),
    ]
}

fn all_topics() -> Vec<RecordedMessage> {
    // Recorded seqs start anywhere (a restarted sim, the ground truth's count from 1).
    let mut m = step(7, 40, [300_000, 123]);
    m.push(zeroed::<MotorCommand>(SimTopic::CmdMotors, 7_500_000, 3));
    m.push(zeroed::<GroundTruth>(SimTopic::GroundTruth, 10_000_000, 1));
    m.extend(step(13, 41, [400_000, -400_000]));
    m.push(zeroed::<GroundTruth>(SimTopic::GroundTruth, 20_000_000, 2));
    m
}

#[test]
fn messages_keep_their_order_and_offsets_on_the_new_base_with_seq_renumbered() {
    let input = all_topics();
    let schedule = Schedule::new(input.clone()).unwrap();
    // cmd/motors is not played.
    let played: Vec<&RecordedMessage> = input.iter().filter(|m| m.topic != "cmd/motors").collect();
    assert_eq!(schedule.len(), played.len());
    assert_eq!(schedule.count(SimTopic::ImuBase), 2);
    assert_eq!(schedule.count(SimTopic::GroundTruth), 2);
    assert_eq!(schedule.count(SimTopic::CmdMotors), 0);

    let base = 5_000_000_000_123;
    let due: Vec<Due> = schedule.play(0, base).collect();
    let origin = played[0].stamp_ns;
    let mut per_topic = std::collections::BTreeMap::new();
    for (d, m) in due.iter().zip(&played) {
        assert_eq!(d.topic.name(), m.topic, "order kept");
        // Exact offsets from the first message.
        assert_eq!(
            i128::from(d.header.stamp_ns) - i128::from(base),
            i128::from(m.stamp_ns) - i128::from(origin)
        );
        let next = per_topic.entry(d.topic).or_insert(0u64);
        assert_eq!(d.header.seq, *next, "{:?} renumbered from 0", d.topic);
        *next += 1;
        // Everything but the header is the recorded message.
        let bytes = match d.topic {
            SimTopic::ImuBase | SimTopic::ImuCamera => d.message::<Imu>().as_bytes().to_vec(),
            SimTopic::EncodersWheels => d.message::<WheelEncoders>().as_bytes().to_vec(),
            SimTopic::EncodersCamera => d.message::<CameraEncoder>().as_bytes().to_vec(),
            SimTopic::Scan => d.message::<Scan>().as_bytes().to_vec(),
            SimTopic::Camera => d.message::<CameraFrame>().as_bytes().to_vec(),
            SimTopic::GroundTruth => d.message::<GroundTruth>().as_bytes().to_vec(),
            SimTopic::CmdMotors => unreachable!("not played"),
        };
        assert_eq!(bytes[16..], m.payload[16..]);
        assert_eq!(bytes[..8], d.header.stamp_ns.to_le_bytes());
        assert_eq!(bytes[8..16], d.header.seq.to_le_bytes());
    }
    // Due times never go back, and a message stamped before its predecessor (the second step's
    // camera IMU, 0.8 ms before its base IMU) is due right after it, not before.
    assert!(due.windows(2).all(|w| w[0].due_ns <= w[1].due_ns));
    assert!(due.iter().all(|d| d.due_ns >= d.header.stamp_ns));
    let [base_imu, camera_imu] = [SimTopic::ImuBase, SimTopic::ImuCamera]
        .map(|t| due.iter().filter(|d| d.topic == t).nth(1).unwrap());
    assert_eq!(
        camera_imu.header.stamp_ns + 800_000,
        base_imu.header.stamp_ns
    );
    assert_eq!(camera_imu.due_ns, base_imu.due_ns);
    assert_eq!(due[0].due_ns, base);
}

#[test]
fn playing_from_a_position_stamps_it_at_the_base_and_keeps_the_seqs() {
    let schedule = Schedule::new(all_topics()).unwrap();
    let at = schedule.position(SimTopic::ImuBase, 1).unwrap();
    assert_eq!(schedule.entries()[at].topic, SimTopic::ImuBase);
    assert_eq!(schedule.position(SimTopic::ImuBase, 2), None);
    let due: Vec<Due> = schedule.play(at, 77_000_000_000).collect();
    assert_eq!(due.len(), schedule.len() - at);
    assert_eq!(
        due[0].header,
        Header {
            stamp_ns: 77_000_000_000,
            seq: 1
        }
    );
    assert_eq!(
        schedule.span_from_ns(at),
        schedule.entries().last().unwrap().stamp_ns - schedule.entries()[at].stamp_ns
    );
    assert_eq!(schedule.play(schedule.len(), 1).count(), 0);
}

#[test]
fn a_recording_without_sensor_topics_names_what_is_missing() {
    let without: Vec<RecordedMessage> = all_topics()
        .into_iter()
        .filter(|m| m.topic != "scan" && m.topic != "camera")
        .collect();
    let err = Schedule::new(without).unwrap_err();
    assert_eq!(
        err,
        ScheduleError::Missing {
            missing: vec!["scan", "camera"]
        }
    );
    let line = err.to_string();
    assert!(
        line.starts_with("the recording has no scan, camera messages"),
        "{line}"
    );
    // What an older sim-bridge recorded: ground truth, encoders, commands.
    let old: Vec<RecordedMessage> = all_topics()
        .into_iter()
        .filter(|m| m.topic.starts_with("encoders") || m.topic == "ground_truth")
        .collect();
    assert_eq!(
        Schedule::new(old).unwrap_err(),
        ScheduleError::Missing {
            missing: vec!["imu/base", "imu/camera", "scan", "camera"]
        }
    );
    assert!(matches!(
        Schedule::new(Vec::new()),
        Err(ScheduleError::Missing { missing }) if missing.len() == 6
    ));
}

#[test]
fn an_invalid_or_misshapen_message_is_refused_with_its_place() {
    let mut bad = all_topics();
    bad.push(imu(SimTopic::ImuBase, 30_000_000, 42, f64::NAN));
    let err = Schedule::new(bad).unwrap_err();
    assert!(
        matches!(
            &err,
            ScheduleError::Invalid {
                topic: "imu/base",
                index: 2,
                ..
            }
        ),
        "{err}"
    );
    assert!(err.to_string().contains("gyro is not finite"), "{err}");

    let mut short = all_topics();
    short[2].payload.pop();
    let err = Schedule::new(short).unwrap_err();
    assert!(
        err.to_string().contains("39 bytes, the type has 40"),
        "{err}"
    );
}

#[test]
fn a_message_stamped_before_its_topics_previous_is_left_out() {
    let mut m = all_topics();
    // An overlapping later incarnation: its first ground truth is older than the last one.
    m.push(zeroed::<GroundTruth>(SimTopic::GroundTruth, 15_000_000, 1));
    m.push(zeroed::<GroundTruth>(SimTopic::GroundTruth, 30_000_000, 2));
    let s = Schedule::new(m).unwrap();
    assert_eq!(s.backwards(), 1);
    let stamps: Vec<u64> = s
        .entries()
        .iter()
        .filter(|e| e.topic == SimTopic::GroundTruth)
        .map(|e| e.stamp_ns)
        .collect();
    assert_eq!(stamps, [10_000_000, 20_000_000, 30_000_000]);
    assert_eq!(s.first(SimTopic::GroundTruth).unwrap().stamp_ns, 10_000_000);
}
