//! The simulation node with its ports on a [`Transport`]: each step takes the newest motor command,
//! advances the node by 1 ms and publishes what its sensors produce (and records both, with a
//! [`SimRecorder`]), so the same code runs in the in-process lockstep executive and in the
//! sim-bridge process.

use publishers::msg::camera::CameraFrame;
use publishers::msg::control::MotorCommand;
use publishers::msg::encoders::{CameraEncoder, WheelEncoders};
use publishers::msg::ground_truth::GroundTruth;
use publishers::msg::imu::Imu;
use publishers::msg::scan::Scan;
use publishers::topic;
use publishers::transport::{Publisher, Subscriber, Transport, TransportError};
use thiserror::Error;

use crate::command_latency::CommandLatencyLog;
use crate::recording::{SimRecorder, SimTopic};
use crate::replay::Due;
use crate::{SimNode, StepError};

/// A step that could not be taken or published.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SimProcessError {
    #[error(transparent)]
    Step(#[from] StepError),
    #[error(transparent)]
    Transport(#[from] TransportError),
}

/// Every port of the simulation node.
pub struct SimPorts<Tr: Transport> {
    imu_base: Tr::Publisher<Imu>,
    imu_camera: Tr::Publisher<Imu>,
    wheel_encoders: Tr::Publisher<WheelEncoders>,
    camera_encoder: Tr::Publisher<CameraEncoder>,
    scan: Tr::Publisher<Scan>,
    camera: Tr::Publisher<CameraFrame>,
    ground_truth: Tr::Publisher<GroundTruth>,
    commands: Tr::Subscriber<MotorCommand>,
}

impl<Tr: Transport> SimPorts<Tr> {
    /// Opens (or creates) every service and creates the ports.
    pub fn open(tr: &Tr) -> Result<Self, TransportError> {
        Ok(Self {
            imu_base: tr.publisher(topic::IMU_BASE)?,
            imu_camera: tr.publisher(topic::IMU_CAMERA)?,
            wheel_encoders: tr.publisher(topic::ENCODERS_WHEELS)?,
            camera_encoder: tr.publisher(topic::ENCODERS_CAMERA)?,
            scan: tr.publisher(topic::SCAN)?,
            camera: tr.publisher(topic::CAMERA)?,
            ground_truth: tr.publisher(topic::GROUND_TRUTH)?,
            commands: tr.subscriber(topic::CMD_MOTORS)?,
        })
    }

    /// Publishes a scheduled message on its topic, as the step that produced it did (the sensor
    /// player). `cmd/motors` is the sim's input and is never published here.
    pub fn publish(&mut self, due: &Due<'_>) -> Result<(), TransportError> {
        match due.topic {
            SimTopic::ImuBase => self.imu_base.send_with(|m| due.write_into(m)),
            SimTopic::ImuCamera => self.imu_camera.send_with(|m| due.write_into(m)),
            SimTopic::EncodersWheels => self.wheel_encoders.send_with(|m| due.write_into(m)),
            SimTopic::EncodersCamera => self.camera_encoder.send_with(|m| due.write_into(m)),
            SimTopic::Scan => self.scan.send_with(|m| due.write_into(m)),
            SimTopic::Camera => self.camera.send_with(|m| due.write_into(m)),
            SimTopic::GroundTruth => self.ground_truth.send_with(|m| due.write_into(m)),
            SimTopic::CmdMotors => Ok(()),
        }
    }

    /// Hands each motor command received since the last call (at most `max`) to `take`; returns
    /// how many.
    pub fn drain_commands(
        &mut self,
        max: usize,
        take: impl FnMut(&MotorCommand),
    ) -> Result<usize, TransportError> {
        self.commands.drain(max, take)
    }
}

/// The small messages a step published that a caller may record (the big ones stay in the
/// node).
#[derive(Debug, Clone, Copy, Default)]
pub struct Published {
    pub ground_truth: Option<GroundTruth>,
    pub wheel_encoders: Option<WheelEncoders>,
    pub camera_encoder: Option<CameraEncoder>,
}

/// The node and its ports.
pub struct SimProcess<Tr: Transport> {
    node: SimNode,
    ports: SimPorts<Tr>,
    /// The command taken at the last step, if one arrived.
    command: Option<MotorCommand>,
    recorder: Option<SimRecorder>,
    /// When and which commands arrived (real time only: it reads the clock).
    command_log: Option<CommandLatencyLog>,
}

impl<Tr: Transport> SimProcess<Tr> {
    pub fn new(node: SimNode, transport: &Tr) -> Result<Self, TransportError> {
        Ok(Self {
            node,
            ports: SimPorts::open(transport)?,
            command: None,
            recorder: None,
            command_log: None,
        })
    }

    /// Records every step from now on: the command taken, then what was published.
    pub fn record_to(&mut self, recorder: SimRecorder) {
        self.recorder = Some(recorder);
    }

    /// The recorder, if recording.
    pub fn recorder(&self) -> Option<&SimRecorder> {
        self.recorder.as_ref()
    }

    /// Stops recording and hands the recorder back, to be finished.
    pub fn take_recorder(&mut self) -> Option<SimRecorder> {
        self.recorder.take()
    }

    /// Logs every command from now on with the `CLOCK_MONOTONIC` time it was taken, room for
    /// `rows` preallocated. For real-time runs, whose stamps are on that clock.
    pub fn log_command_latency(&mut self, rows: usize) {
        self.command_log = Some(CommandLatencyLog::with_capacity(rows));
    }

    /// The command log, if [`log_command_latency`](Self::log_command_latency) started one.
    pub fn command_latency(&self) -> Option<&CommandLatencyLog> {
        self.command_log.as_ref()
    }

    pub fn node(&self) -> &SimNode {
        &self.node
    }

    /// The command that arrived for the last step, if any.
    pub fn last_command(&self) -> Option<&MotorCommand> {
        self.command.as_ref()
    }

    /// Takes the newest command, steps the node to `now_ns` and publishes its samples; returns
    /// copies of the small ones.
    pub fn step(&mut self, now_ns: u64) -> Result<Published, SimProcessError> {
        self.command = self.ports.commands.latest()?;
        if let (Some(log), Some(c)) = (&mut self.command_log, &self.command) {
            log.push(publishers::process::monotonic_ns(), c);
        }
        let tick = self.node.step(now_ns, self.command.as_ref())?;
        if let Some(r) = &mut self.recorder {
            if let Some(c) = &self.command {
                r.record_command(c);
            }
            r.record_tick(&tick);
        }
        let p = &mut self.ports;
        if let Some(m) = tick.imu_base {
            p.imu_base.send(m)?;
        }
        if let Some(m) = tick.imu_camera {
            p.imu_camera.send(m)?;
        }
        if let Some(m) = tick.wheel_encoders {
            p.wheel_encoders.send(m)?;
        }
        if let Some(m) = tick.camera_encoder {
            p.camera_encoder.send(m)?;
        }
        if let Some(m) = tick.scan {
            p.scan.send(m)?;
        }
        if let Some(m) = tick.camera {
            p.camera.send(m)?;
        }
        if let Some(m) = tick.ground_truth {
            p.ground_truth.send(m)?;
        }
        Ok(Published {
            ground_truth: tick.ground_truth.copied(),
            wheel_encoders: tick.wheel_encoders.copied(),
            camera_encoder: tick.camera_encoder.copied(),
        })
    }
}
