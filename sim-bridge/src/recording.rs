//! What the simulator records into `sim.mcap`: every topic it publishes and the commands it takes,
//! each switchable, in one order shared by the sim-bridge process, the sensor player and the
//! in-process lockstep run, so that equal runs give equal bytes.
//!
//! Per step the recording holds the command taken at that step (if one arrived), then the step's
//! samples in publishing order: `imu/base`, `imu/camera`, `encoders/wheels`, `encoders/camera`,
//! `scan`, `camera`, `ground_truth`.

use std::path::{Path, PathBuf};

use publishers::Message;
use publishers::msg::camera::CameraFrame;
use publishers::msg::control::MotorCommand;
use publishers::msg::encoders::{CameraEncoder, WheelEncoders};
use publishers::msg::ground_truth::GroundTruth;
use publishers::msg::imu::Imu;
use publishers::msg::scan::Scan;
use publishers::recorder::{
    Recorder, RecorderHandle, RecorderProducer, RecorderStats, RecordingError, RecordingOptions,
    RecordingWriter, TopicId,
};
use publishers::topic;
use thiserror::Error;

use crate::SimTick;
use crate::replay::Due;

/// A topic the simulator records.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum SimTopic {
    CmdMotors,
    ImuBase,
    ImuCamera,
    EncodersWheels,
    EncodersCamera,
    Scan,
    Camera,
    GroundTruth,
}

impl SimTopic {
    /// Every recorded topic, in the order of the recording's channels.
    pub const ALL: [SimTopic; 8] = [
        SimTopic::CmdMotors,
        SimTopic::ImuBase,
        SimTopic::ImuCamera,
        SimTopic::EncodersWheels,
        SimTopic::EncodersCamera,
        SimTopic::Scan,
        SimTopic::Camera,
        SimTopic::GroundTruth,
    ];

    /// The topic's name on the wire and in the recording.
    pub fn name(self) -> &'static str {
        match self {
            SimTopic::CmdMotors => topic::CMD_MOTORS.name,
            SimTopic::ImuBase => topic::IMU_BASE.name,
            SimTopic::ImuCamera => topic::IMU_CAMERA.name,
            SimTopic::EncodersWheels => topic::ENCODERS_WHEELS.name,
            SimTopic::EncodersCamera => topic::ENCODERS_CAMERA.name,
            SimTopic::Scan => topic::SCAN.name,
            SimTopic::Camera => topic::CAMERA.name,
            SimTopic::GroundTruth => topic::GROUND_TRUTH.name,
        }
    }

    /// The topic called `name`, if the simulator records one.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|t| t.name() == name)
    }

    fn index(self) -> usize {
        self as usize
    }
}

/// `--no-record-topics` named a topic the simulator does not record.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error(
    "--no-record-topics: unknown topic {name:?} (the simulator records {})",
    known_names()
)]
pub struct UnknownTopic {
    pub name: String,
}

fn known_names() -> String {
    SimTopic::ALL.map(SimTopic::name).join(", ")
}

/// Which topics a recording holds: all by default, some switched off with `--no-record-topics`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SimTopics {
    on: [bool; SimTopic::ALL.len()],
}

impl Default for SimTopics {
    fn default() -> Self {
        Self::ALL
    }
}

impl SimTopics {
    /// Every topic.
    pub const ALL: SimTopics = SimTopics {
        on: [true; SimTopic::ALL.len()],
    };

    /// Every topic but those named in `list` (comma-separated, as `--no-record-topics` takes it;
    /// empty items are ignored).
    pub fn without_list(list: &str) -> Result<Self, UnknownTopic> {
        let mut topics = Self::ALL;
        for name in split_list(list) {
            let t = SimTopic::from_name(name).ok_or_else(|| UnknownTopic {
                name: name.to_owned(),
            })?;
            topics = topics.without(t);
        }
        Ok(topics)
    }

    /// These topics but `topic`.
    #[must_use]
    pub fn without(mut self, topic: SimTopic) -> Self {
        self.on[topic.index()] = false;
        self
    }

    /// Whether `topic` is recorded.
    pub fn records(&self, topic: SimTopic) -> bool {
        self.on[topic.index()]
    }
}

/// The items of a comma-separated topic list, trimmed, without empty ones.
pub fn split_list(list: &str) -> impl Iterator<Item = &str> {
    list.split(',').map(str::trim).filter(|s| !s.is_empty())
}

/// A small chunk, so a killed sim loses little of its trajectory (and a restart resumes close to
/// where it stopped).
pub const CHUNK_BYTES: u64 = 16 * 1024;
/// The recorder ring: about four seconds of every topic (the camera is 185 KB/s of it), so the
/// writer thread may stall that long in real time before a message is dropped.
pub const RING_BYTES: usize = 1 << 20;

/// The simulator's recording, written by a recorder thread fed through a lock-free ring.
pub struct SimRecorder {
    producer: RecorderProducer,
    handle: RecorderHandle,
    ids: [Option<TopicId>; SimTopic::ALL.len()],
    path: PathBuf,
}

impl SimRecorder {
    /// Creates the recording at `path` with `topics`. `lossless`: a full ring makes the pushing
    /// thread wait rather than drop (lockstep, where nobody has a deadline).
    pub fn create(path: &Path, topics: SimTopics, lossless: bool) -> Result<Self, RecordingError> {
        let file =
            model::regular_file::create_regular(path).map_err(|source| RecordingError::Create {
                path: path.to_path_buf(),
                source,
            })?;
        let mut writer = RecordingWriter::with_options(
            std::io::BufWriter::new(file),
            RecordingOptions::with_chunk_size(CHUNK_BYTES),
        )?;
        let mut ids = [None; SimTopic::ALL.len()];
        for t in SimTopic::ALL.into_iter().filter(|&t| topics.records(t)) {
            ids[t.index()] = Some(match t {
                SimTopic::CmdMotors => writer.add_message_topic(&topic::CMD_MOTORS)?,
                SimTopic::ImuBase => writer.add_message_topic(&topic::IMU_BASE)?,
                SimTopic::ImuCamera => writer.add_message_topic(&topic::IMU_CAMERA)?,
                SimTopic::EncodersWheels => writer.add_message_topic(&topic::ENCODERS_WHEELS)?,
                SimTopic::EncodersCamera => writer.add_message_topic(&topic::ENCODERS_CAMERA)?,
                SimTopic::Scan => writer.add_message_topic(&topic::SCAN)?,
                SimTopic::Camera => writer.add_message_topic(&topic::CAMERA)?,
                SimTopic::GroundTruth => writer.add_message_topic(&topic::GROUND_TRUTH)?,
            });
        }
        let (mut producer, handle) = Recorder::spawn(writer, RING_BYTES)?;
        producer.set_lossless(lossless);
        Ok(Self {
            producer,
            handle,
            ids,
            path: path.to_path_buf(),
        })
    }

    /// The recording's file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Records `msg` on `topic` with its own header, if that topic is recorded.
    pub fn record<T: Message>(&mut self, topic: SimTopic, msg: &T) {
        if let Some(id) = self.ids[topic.index()] {
            self.producer.push_message(id, msg);
        }
    }

    /// Records the command taken at a step.
    pub fn record_command(&mut self, command: &MotorCommand) {
        self.record(SimTopic::CmdMotors, command);
    }

    /// Records what a step published, in publishing order.
    pub fn record_tick(&mut self, tick: &SimTick<'_>) {
        if let Some(m) = tick.imu_base {
            self.record(SimTopic::ImuBase, m);
        }
        if let Some(m) = tick.imu_camera {
            self.record(SimTopic::ImuCamera, m);
        }
        if let Some(m) = tick.wheel_encoders {
            self.record(SimTopic::EncodersWheels, m);
        }
        if let Some(m) = tick.camera_encoder {
            self.record(SimTopic::EncodersCamera, m);
        }
        if let Some(m) = tick.scan {
            self.record(SimTopic::Scan, m);
        }
        if let Some(m) = tick.camera {
            self.record(SimTopic::Camera, m);
        }
        if let Some(m) = tick.ground_truth {
            self.record(SimTopic::GroundTruth, m);
        }
    }

    /// Records a message the sensor player published, with the header it was published with.
    pub fn record_due(&mut self, due: &Due<'_>) {
        let t = due.topic;
        match t {
            SimTopic::ImuBase | SimTopic::ImuCamera => self.record(t, &due.message::<Imu>()),
            SimTopic::EncodersWheels => self.record(t, &due.message::<WheelEncoders>()),
            SimTopic::EncodersCamera => self.record(t, &due.message::<CameraEncoder>()),
            SimTopic::Scan => self.record(t, &due.message::<Scan>()),
            SimTopic::Camera => self.record(t, &due.message::<CameraFrame>()),
            SimTopic::GroundTruth => self.record(t, &due.message::<GroundTruth>()),
            // Never scheduled: commands are recorded as they are taken.
            SimTopic::CmdMotors => {}
        }
    }

    /// Messages lost so far because the ring was full (never in lossless mode).
    pub fn dropped(&self) -> u64 {
        self.producer.dropped()
    }

    /// Writes everything recorded, finishes the file and stops the writer thread.
    pub fn finish(self) -> Result<RecorderStats, RecordingError> {
        drop(self.producer);
        self.handle.finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_follow_the_wire() {
        for t in SimTopic::ALL {
            assert_eq!(SimTopic::from_name(t.name()), Some(t));
        }
        assert_eq!(SimTopic::Scan.name(), "scan");
        assert_eq!(SimTopic::from_name("state"), None);
    }

    #[test]
    fn the_switch_turns_off_exactly_the_named_topics() {
        let t = SimTopics::without_list(" scan, camera ,").unwrap();
        for topic in SimTopic::ALL {
            let off = matches!(topic, SimTopic::Scan | SimTopic::Camera);
            assert_eq!(t.records(topic), !off, "{topic:?}");
        }
        assert_eq!(SimTopics::without_list("").unwrap(), SimTopics::ALL);
    }

    #[test]
    fn an_unknown_topic_is_named_with_the_known_ones() {
        let err = SimTopics::without_list("scan,lidar").unwrap_err();
        assert_eq!(err.name, "lidar");
        let line = err.to_string();
        assert!(line.contains("\"lidar\""), "{line}");
        assert!(
            line.contains("imu/base") && line.contains("ground_truth"),
            "{line}"
        );
    }
}
