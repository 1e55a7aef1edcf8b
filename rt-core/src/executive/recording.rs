//! The tick's record into the recorder ring: the inputs the node consumed, the outputs it
//! published and the [`TickRecord`], in that order, so that a replay can collect a tick's inputs
//! until its record arrives. A recording starts with the [`RecordingInfo`] and holds a
//! [`Keyframe`] every [`KEYFRAME_INTERVAL_TICKS`](super::keyframe::KEYFRAME_INTERVAL_TICKS) ticks
//! (see [`keyframe`](super::keyframe)). Pushing copies bytes into a lock-free ring and never
//! blocks; a full ring drops (and counts) the message.

use std::io::{Seek, Write};
use std::path::Path;

use publishers::Message;
use publishers::msg::control::{ControlStatus, MotorCommand};
use publishers::msg::diagnostics::Diagnostics;
use publishers::msg::state::State;
use publishers::recorder::{
    Recorder, RecorderHandle, RecorderProducer, RecordingError, RecordingWriter, TopicId,
};
use publishers::topic;

use super::inbox::Inbox;
use super::keyframe::{
    INFO_TOPIC, INFO_TYPE_NAME, InfoError, InfoRecord, KEYFRAME_TOPIC, KEYFRAME_TYPE_NAME,
    Keyframe, RecordingInfo,
};
use super::latency::{INPUT_COUNT, INPUTS, Input};
use super::tick_record::{TICK_TOPIC, TICK_TYPE_NAME, TickRecord};
use crate::node::ControlNode;

/// Default recorder ring, bytes: at 100 Hz a tick takes a few KiB, so this holds seconds of
/// ticks while the writer thread (polling every millisecond) is slow.
pub const DEFAULT_RING_BYTES: usize = 4 << 20;

/// The recording's topics.
#[derive(Debug, Clone, Copy)]
pub struct RecorderTopics {
    inputs: [TopicId; INPUT_COUNT],
    cmd_motors: TopicId,
    state: TopicId,
    control_status: TopicId,
    diagnostics: TopicId,
    tick: TopicId,
    keyframe: TopicId,
    info: TopicId,
}

/// Why a control recording could not be started.
#[derive(Debug, thiserror::Error)]
pub enum StartError {
    #[error(transparent)]
    Recording(#[from] RecordingError),
    #[error(transparent)]
    Info(#[from] InfoError),
}

impl RecorderTopics {
    /// Registers the input and output topics, `rt/tick`, `rt/keyframe` and `rt/info` on `writer`.
    pub fn register<W: Write + Seek>(w: &mut RecordingWriter<W>) -> Result<Self, RecordingError> {
        let mut inputs = Vec::with_capacity(INPUT_COUNT);
        for input in INPUTS {
            inputs.push(match input {
                Input::ImuBase => w.add_message_topic(&topic::IMU_BASE)?,
                Input::ImuCamera => w.add_message_topic(&topic::IMU_CAMERA)?,
                Input::WheelEncoders => w.add_message_topic(&topic::ENCODERS_WHEELS)?,
                Input::CameraEncoder => w.add_message_topic(&topic::ENCODERS_CAMERA)?,
                Input::IcpOdometry => w.add_message_topic(&topic::ODOM_ICP)?,
                Input::LocFix => w.add_message_topic(&topic::LOC_FIX)?,
                Input::Plan => w.add_message_topic(&topic::PLAN)?,
                Input::Headings => w.add_message_topic(&topic::HEADINGS)?,
                Input::Obstacles => w.add_message_topic(&topic::OBSTACLES)?,
            });
        }
        Ok(Self {
            inputs: inputs.try_into().expect("one topic per input"),
            cmd_motors: w.add_message_topic(&topic::CMD_MOTORS)?,
            state: w.add_message_topic(&topic::STATE)?,
            control_status: w.add_message_topic(&topic::CONTROL_STATUS)?,
            diagnostics: w.add_message_topic(&topic::DIAGNOSTICS)?,
            tick: w.add_topic(
                TICK_TOPIC,
                TICK_TYPE_NAME,
                std::mem::size_of::<TickRecord>(),
            )?,
            keyframe: w.add_topic(
                KEYFRAME_TOPIC,
                KEYFRAME_TYPE_NAME,
                std::mem::size_of::<Keyframe>(),
            )?,
            info: w.add_topic(
                INFO_TOPIC,
                INFO_TYPE_NAME,
                std::mem::size_of::<InfoRecord>(),
            )?,
        })
    }
}

/// The real-time side of a recording.
pub struct TickRecorder {
    producer: RecorderProducer,
    topics: RecorderTopics,
    /// Filled in place for each keyframe, so taking one allocates nothing.
    keyframe: Box<Keyframe>,
    /// Keyframes that could not be taken (the state outgrew the record).
    keyframe_failures: u64,
}

impl TickRecorder {
    /// Pushes into `producer`, whose writer registered `topics`, starting with `info`.
    pub fn new(
        producer: RecorderProducer,
        topics: RecorderTopics,
        info: &RecordingInfo,
    ) -> Result<Self, InfoError> {
        let record = InfoRecord::encode(info)?;
        let mut recorder = Self {
            producer,
            topics,
            keyframe: bytemuck::zeroed_box(),
            keyframe_failures: 0,
        };
        recorder
            .producer
            .push(topics.info, 0, 0, bytemuck::bytes_of(&*record));
        Ok(recorder)
    }

    /// Creates the MCAP file at `path`, registers the topics, starts the writer thread with a
    /// ring of `ring_bytes` and records `info`. Call it before the real-time setup, so the writer
    /// thread does not inherit SCHED_FIFO.
    pub fn start(
        path: &Path,
        ring_bytes: usize,
        info: &RecordingInfo,
    ) -> Result<(TickRecorder, RecorderHandle), StartError> {
        let mut writer = RecordingWriter::create(path)?;
        let topics = RecorderTopics::register(&mut writer)?;
        let (producer, handle) = Recorder::spawn(writer, ring_bytes)?;
        Ok((Self::new(producer, topics, info)?, handle))
    }

    /// Pushes a keyframe of `node` (and the executive's `held` command) before tick `tick`.
    pub fn push_keyframe(
        &mut self,
        tick: u64,
        release_ns: u64,
        held: [f64; 4],
        node: &ControlNode,
    ) {
        match self.keyframe.capture(tick, release_ns, held, node) {
            Ok(()) => {
                self.producer.push(
                    self.topics.keyframe,
                    release_ns,
                    tick,
                    bytemuck::bytes_of(&*self.keyframe),
                );
            }
            Err(_) => self.keyframe_failures += 1,
        }
    }

    /// Keyframes that could not be taken.
    pub fn keyframe_failures(&self) -> u64 {
        self.keyframe_failures
    }

    /// Waits for room instead of dropping when the ring is full (lockstep executives only).
    pub fn set_lossless(&mut self, lossless: bool) {
        self.producer.set_lossless(lossless);
    }

    /// Pushes what the node consumed this tick.
    pub fn push_inputs(&mut self, inbox: &Inbox) {
        let t = &self.topics.inputs;
        let p = &mut self.producer;
        let inputs = inbox.inputs();
        push_all(p, t[Input::ImuBase as usize], inputs.imu_base);
        push_all(p, t[Input::ImuCamera as usize], inputs.imu_camera);
        push_all(p, t[Input::WheelEncoders as usize], inputs.wheel_encoders);
        push_all(p, t[Input::CameraEncoder as usize], inputs.camera_encoder);
        push_all(p, t[Input::IcpOdometry as usize], inputs.icp_odometry);
        push_all(p, t[Input::LocFix as usize], inputs.loc_fix);
        push_all(
            p,
            t[Input::Plan as usize],
            inputs.plan.map_or(&[], std::slice::from_ref),
        );
        push_all(
            p,
            t[Input::Headings as usize],
            inputs.headings.map_or(&[], std::slice::from_ref),
        );
        push_all(
            p,
            t[Input::Obstacles as usize],
            inputs.obstacles.map_or(&[], std::slice::from_ref),
        );
    }

    /// Pushes what the tick published.
    pub fn push_outputs(
        &mut self,
        command: &MotorCommand,
        state: &State,
        status: &ControlStatus,
        diagnostics: Option<&Diagnostics>,
    ) {
        let t = self.topics;
        let p = &mut self.producer;
        p.push_message(t.cmd_motors, command);
        p.push_message(t.state, state);
        p.push_message(t.control_status, status);
        if let Some(d) = diagnostics {
            p.push_message(t.diagnostics, d);
        }
    }

    /// Pushes the tick's record, stamped with its release time, numbered by its tick.
    pub fn push_tick(&mut self, record: &TickRecord) {
        self.producer.push(
            self.topics.tick,
            record.release_ns,
            record.tick,
            bytemuck::bytes_of(record),
        );
    }

    /// Messages lost so far because the ring was full.
    pub fn dropped(&self) -> u64 {
        self.producer.dropped()
    }
}

fn push_all<T: Message>(p: &mut RecorderProducer, id: TopicId, msgs: &[T]) {
    for m in msgs {
        p.push_message(id, m);
    }
}
