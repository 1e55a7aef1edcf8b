//! The control node's ports on a [`Transport`]: a subscriber per input topic and a publisher per
//! output topic (DESIGN §3), so the same loop runs over iceoryx2 and in process.

use publishers::msg::control::{ControlStatus, MotorCommand};
use publishers::msg::diagnostics::Diagnostics;
use publishers::msg::encoders::{CameraEncoder, WheelEncoders};
use publishers::msg::imu::Imu;
use publishers::msg::localization::{IcpOdometry, LocFix};
use publishers::msg::plan::{Headings, Obstacles, Plan};
use publishers::msg::state::State;
use publishers::topic;
use publishers::transport::{Publisher, Subscriber, SubscriberStats, Transport, TransportError};

use super::clock::TickTime;
use super::inbox::Inbox;
use super::latency::{Input, LatencyBook};

/// What the subscribers counted since they were created, summed over the inputs.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct TransportCounters {
    /// Lost to overflow before they were read (sequence gaps).
    pub dropped: u64,
    /// Refused by the subscribers' admission (invalid, stamp backwards or jumping).
    pub rejected: u64,
    /// Publisher restarts seen (sequence numbers going down).
    pub publisher_restarts: u64,
}

impl TransportCounters {
    fn add(&mut self, s: &SubscriberStats) {
        self.dropped += s.dropped;
        self.rejected += s.rejected_total();
        self.publisher_restarts += s.publisher_restarts;
    }
}

/// Every port of the control node.
pub struct ControlPorts<Tr: Transport> {
    imu_base: Tr::Subscriber<Imu>,
    imu_camera: Tr::Subscriber<Imu>,
    wheel_encoders: Tr::Subscriber<WheelEncoders>,
    camera_encoder: Tr::Subscriber<CameraEncoder>,
    icp_odometry: Tr::Subscriber<IcpOdometry>,
    loc_fix: Tr::Subscriber<LocFix>,
    plan: Tr::Subscriber<Plan>,
    headings: Tr::Subscriber<Headings>,
    obstacles: Tr::Subscriber<Obstacles>,
    pub(super) cmd_motors: Tr::Publisher<MotorCommand>,
    pub(super) state: Tr::Publisher<State>,
    pub(super) control_status: Tr::Publisher<ControlStatus>,
    pub(super) diagnostics: Tr::Publisher<Diagnostics>,
}

impl<Tr: Transport> ControlPorts<Tr> {
    /// Opens (or creates) every service and creates the ports.
    pub fn open(tr: &Tr) -> Result<Self, TransportError> {
        Ok(Self {
            imu_base: tr.subscriber(topic::IMU_BASE)?,
            imu_camera: tr.subscriber(topic::IMU_CAMERA)?,
            wheel_encoders: tr.subscriber(topic::ENCODERS_WHEELS)?,
            camera_encoder: tr.subscriber(topic::ENCODERS_CAMERA)?,
            icp_odometry: tr.subscriber(topic::ODOM_ICP)?,
            loc_fix: tr.subscriber(topic::LOC_FIX)?,
            plan: tr.subscriber(topic::PLAN)?,
            headings: tr.subscriber(topic::HEADINGS)?,
            obstacles: tr.subscriber(topic::OBSTACLES)?,
            cmd_motors: tr.publisher(topic::CMD_MOTORS)?,
            state: tr.publisher(topic::STATE)?,
            control_status: tr.publisher(topic::CONTROL_STATUS)?,
            diagnostics: tr.publisher(topic::DIAGNOSTICS)?,
        })
    }

    /// Drains every subscriber without blocking into `inbox`, recording each input's age at receipt
    /// by `time`; returns how many subscribers failed to receive (each keeps what it delivered
    /// before the failure).
    pub fn drain(&mut self, inbox: &mut Inbox, book: &mut LatencyBook, time: TickTime) -> u32 {
        let t = &mut inbox.taken;
        let results = [
            Inbox::drain_stream(
                &mut inbox.imu_base,
                &mut t[Input::ImuBase as usize],
                &mut self.imu_base,
                Input::ImuBase,
                book,
                time,
            ),
            Inbox::drain_stream(
                &mut inbox.imu_camera,
                &mut t[Input::ImuCamera as usize],
                &mut self.imu_camera,
                Input::ImuCamera,
                book,
                time,
            ),
            Inbox::drain_stream(
                &mut inbox.wheel_encoders,
                &mut t[Input::WheelEncoders as usize],
                &mut self.wheel_encoders,
                Input::WheelEncoders,
                book,
                time,
            ),
            Inbox::drain_stream(
                &mut inbox.camera_encoder,
                &mut t[Input::CameraEncoder as usize],
                &mut self.camera_encoder,
                Input::CameraEncoder,
                book,
                time,
            ),
            Inbox::drain_stream(
                &mut inbox.icp_odometry,
                &mut t[Input::IcpOdometry as usize],
                &mut self.icp_odometry,
                Input::IcpOdometry,
                book,
                time,
            ),
            Inbox::drain_stream(
                &mut inbox.loc_fix,
                &mut t[Input::LocFix as usize],
                &mut self.loc_fix,
                Input::LocFix,
                book,
                time,
            ),
            Inbox::drain_latched(
                &mut inbox.plan,
                &mut t[Input::Plan as usize],
                &mut self.plan,
                Input::Plan,
                book,
                time,
            ),
            Inbox::drain_latched(
                &mut inbox.headings,
                &mut t[Input::Headings as usize],
                &mut self.headings,
                Input::Headings,
                book,
                time,
            ),
            Inbox::drain_latched(
                &mut inbox.obstacles,
                &mut t[Input::Obstacles as usize],
                &mut self.obstacles,
                Input::Obstacles,
                book,
                time,
            ),
        ];
        results.iter().filter(|r| r.is_err()).count() as u32
    }

    /// Connects subscribers that appeared since the last tick (iceoryx2 has no background thread);
    /// returns how many publishers failed to.
    pub fn update_connections(&mut self) -> u32 {
        [
            self.cmd_motors.update_connections(),
            self.state.update_connections(),
            self.control_status.update_connections(),
            self.diagnostics.update_connections(),
        ]
        .iter()
        .filter(|r| r.is_err())
        .count() as u32
    }

    /// The subscribers' counters, summed.
    pub fn counters(&self) -> TransportCounters {
        let mut c = TransportCounters::default();
        c.add(self.imu_base.stats());
        c.add(self.imu_camera.stats());
        c.add(self.wheel_encoders.stats());
        c.add(self.camera_encoder.stats());
        c.add(self.icp_odometry.stats());
        c.add(self.loc_fix.stats());
        c.add(self.plan.stats());
        c.add(self.headings.stats());
        c.add(self.obstacles.stats());
        c
    }
}
