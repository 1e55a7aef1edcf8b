//! A control recording read back as ticks: its [`RecordingInfo`], its keyframes, and for each
//! tick the inputs the node consumed, the messages it published and its [`TickRecord`], grouped
//! the way [`TickRecorder`](crate::executive::TickRecorder) pushed them (keyframe, inputs,
//! outputs, then the record that closes the tick).

use bytemuck::Pod;

use publishers::msg::control::{ControlStatus, MotorCommand};
use publishers::msg::diagnostics::Diagnostics;
use publishers::msg::encoders::{CameraEncoder, WheelEncoders};
use publishers::msg::imu::Imu;
use publishers::msg::localization::{IcpOdometry, LocFix};
use publishers::msg::plan::{Headings, Obstacles, Plan};
use publishers::msg::state::State;
use publishers::recorder::RecordedMessage;
use publishers::topic;

use crate::executive::keyframe::{INFO_TOPIC, InfoRecord, KEYFRAME_TOPIC, Keyframe};
use crate::executive::latency::{INPUTS, Input};
use crate::executive::tick_record::{TICK_TOPIC, TickRecord};
use crate::node::ControlInputs;

use super::ReplayError;

/// What one recorded tick consumed, owned.
#[derive(Debug, Clone, Default)]
pub struct TickInputs {
    pub imu_base: Vec<Imu>,
    pub imu_camera: Vec<Imu>,
    pub wheel_encoders: Vec<WheelEncoders>,
    pub camera_encoder: Vec<CameraEncoder>,
    pub icp_odometry: Vec<IcpOdometry>,
    pub loc_fix: Vec<LocFix>,
    pub plan: Option<Plan>,
    pub headings: Option<Headings>,
    pub obstacles: Option<Obstacles>,
}

impl TickInputs {
    /// As the node takes them.
    pub fn as_inputs(&self) -> ControlInputs<'_> {
        ControlInputs {
            imu_base: &self.imu_base,
            imu_camera: &self.imu_camera,
            wheel_encoders: &self.wheel_encoders,
            camera_encoder: &self.camera_encoder,
            icp_odometry: &self.icp_odometry,
            loc_fix: &self.loc_fix,
            plan: self.plan.as_ref(),
            headings: self.headings.as_ref(),
            obstacles: self.obstacles.as_ref(),
        }
    }

    /// Messages recorded for `input`.
    fn count(&self, input: Input) -> usize {
        match input {
            Input::ImuBase => self.imu_base.len(),
            Input::ImuCamera => self.imu_camera.len(),
            Input::WheelEncoders => self.wheel_encoders.len(),
            Input::CameraEncoder => self.camera_encoder.len(),
            Input::IcpOdometry => self.icp_odometry.len(),
            Input::LocFix => self.loc_fix.len(),
            Input::Plan => usize::from(self.plan.is_some()),
            Input::Headings => usize::from(self.headings.is_some()),
            Input::Obstacles => usize::from(self.obstacles.is_some()),
        }
    }
}

/// What one recorded tick published.
#[derive(Debug, Clone, Default)]
pub struct TickOutputs {
    pub command: Option<MotorCommand>,
    pub state: Option<State>,
    pub status: Option<ControlStatus>,
    pub diagnostics: Option<Diagnostics>,
}

/// One recorded tick.
#[derive(Debug, Clone)]
pub struct RecordedTick {
    pub record: TickRecord,
    pub inputs: TickInputs,
    pub outputs: TickOutputs,
    /// The keyframe taken before this tick, if one was.
    pub keyframe: Option<Box<Keyframe>>,
}

/// One item of a recording, in order.
#[derive(Debug)]
pub enum Item {
    Info(Box<InfoRecord>),
    Tick(Box<RecordedTick>),
}

/// Walks a recording's messages and yields its info and its ticks. Messages after the last tick
/// record (a tick cut short by a crash or truncation) are counted in [`Ticks::partial_tail`], not
/// yielded.
pub struct Ticks<'a> {
    messages: std::slice::Iter<'a, RecordedMessage>,
    /// Index of the next message (for error reports).
    index: usize,
    pending: Option<Box<RecordedTick>>,
}

fn decode<T: Pod>(m: &RecordedMessage) -> Result<T, ReplayError> {
    if m.payload.len() == std::mem::size_of::<T>() {
        Ok(bytemuck::pod_read_unaligned(&m.payload))
    } else {
        Err(ReplayError::Malformed(format!(
            "{} message {} has {} bytes, expected {}",
            m.topic,
            m.seq,
            m.payload.len(),
            std::mem::size_of::<T>()
        )))
    }
}

fn empty_tick() -> Box<RecordedTick> {
    Box::new(RecordedTick {
        record: bytemuck::Zeroable::zeroed(),
        inputs: TickInputs::default(),
        outputs: TickOutputs::default(),
        keyframe: None,
    })
}

impl<'a> Ticks<'a> {
    pub fn new(messages: &'a [RecordedMessage]) -> Self {
        Self {
            messages: messages.iter(),
            index: 0,
            pending: None,
        }
    }

    /// Messages of a tick that has no record (the recording ends inside it).
    pub fn partial_tail(&self) -> bool {
        self.pending.is_some()
    }

    fn take(&mut self, m: &RecordedMessage) -> Result<Option<Item>, ReplayError> {
        if m.topic == INFO_TOPIC {
            let mut info: Box<InfoRecord> = bytemuck::zeroed_box();
            if m.payload.len() != std::mem::size_of::<InfoRecord>() {
                return Err(ReplayError::Malformed("rt/info has the wrong size".into()));
            }
            bytemuck::bytes_of_mut(&mut *info).copy_from_slice(&m.payload);
            return Ok(Some(Item::Info(info)));
        }
        let tick = self.pending.get_or_insert_with(empty_tick);
        let t = m.topic.as_str();
        let i = &mut tick.inputs;
        let o = &mut tick.outputs;
        if t == KEYFRAME_TOPIC {
            if m.payload.len() != std::mem::size_of::<Keyframe>() {
                return Err(ReplayError::Malformed(
                    "rt/keyframe has the wrong size".into(),
                ));
            }
            let mut k: Box<Keyframe> = bytemuck::zeroed_box();
            bytemuck::bytes_of_mut(&mut *k).copy_from_slice(&m.payload);
            tick.keyframe = Some(k);
        } else if t == topic::IMU_BASE.name {
            i.imu_base.push(decode(m)?);
        } else if t == topic::IMU_CAMERA.name {
            i.imu_camera.push(decode(m)?);
        } else if t == topic::ENCODERS_WHEELS.name {
            i.wheel_encoders.push(decode(m)?);
        } else if t == topic::ENCODERS_CAMERA.name {
            i.camera_encoder.push(decode(m)?);
        } else if t == topic::ODOM_ICP.name {
            i.icp_odometry.push(decode(m)?);
        } else if t == topic::LOC_FIX.name {
            i.loc_fix.push(decode(m)?);
        } else if t == topic::PLAN.name {
            i.plan = Some(decode(m)?);
        } else if t == topic::HEADINGS.name {
            i.headings = Some(decode(m)?);
        } else if t == topic::OBSTACLES.name {
            i.obstacles = Some(decode(m)?);
        } else if t == topic::CMD_MOTORS.name {
            o.command = Some(decode(m)?);
        } else if t == topic::STATE.name {
            o.state = Some(decode(m)?);
        } else if t == topic::CONTROL_STATUS.name {
            o.status = Some(decode(m)?);
        } else if t == topic::DIAGNOSTICS.name {
            o.diagnostics = Some(decode(m)?);
        } else if t == TICK_TOPIC {
            tick.record = decode(m)?;
            let done = self.pending.take().expect("inserted above");
            check_complete(&done)?;
            return Ok(Some(Item::Tick(done)));
        } else {
            return Err(ReplayError::Malformed(format!(
                "message {} is on topic `{t}`, which a control recording does not have",
                self.index
            )));
        }
        Ok(None)
    }
}

/// A tick's record says how many messages it took and sent; fewer recorded means the recorder
/// ring overflowed (real time) and the tick cannot be re-executed.
fn check_complete(tick: &RecordedTick) -> Result<(), ReplayError> {
    let r = &tick.record;
    for input in INPUTS {
        let taken = r.taken[input as usize] as usize;
        let recorded = tick.inputs.count(input);
        // A latched topic records only the newest of what it took.
        let expected = match input {
            Input::Plan | Input::Headings | Input::Obstacles => usize::from(taken > 0),
            _ => taken,
        };
        if recorded != expected {
            return Err(ReplayError::Incomplete {
                tick: r.tick,
                what: format!(
                    "{} has {recorded} messages recorded, the tick took {expected}",
                    input.topic()
                ),
            });
        }
    }
    // Every tick records cmd/motors, state and control/status (diagnostics once a second,
    // compared with the replay's), whether or not sending them succeeded.
    let o = &tick.outputs;
    let missing = [
        (o.command.is_none(), topic::CMD_MOTORS.name),
        (o.state.is_none(), topic::STATE.name),
        (o.status.is_none(), topic::CONTROL_STATUS.name),
    ];
    match missing.iter().find(|(absent, _)| *absent) {
        Some((_, name)) => Err(ReplayError::Incomplete {
            tick: r.tick,
            what: format!("its {name} output is not recorded"),
        }),
        None => Ok(()),
    }
}

impl Iterator for Ticks<'_> {
    type Item = Result<Item, ReplayError>;

    fn next(&mut self) -> Option<Self::Item> {
        while let Some(m) = self.messages.next() {
            self.index += 1;
            match self.take(m) {
                Ok(None) => {}
                Ok(Some(item)) => return Some(Ok(item)),
                Err(e) => return Some(Err(e)),
            }
        }
        None
    }
}
