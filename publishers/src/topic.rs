//! Every topic of DESIGN §3: its name, its message type and how its shared-memory service is sized.
//!
//! This is the one place service capacities are decided. Whoever creates an iceoryx2 service first
//! fixes its capacity and later openers must ask for no more, so all three processes take their
//! sizing from here.

use std::marker::PhantomData;

use crate::message::Message;
use crate::msg::camera::CameraFrame;
use crate::msg::clock::{ClockReply, ClockTick};
use crate::msg::control::{ControlStatus, MotorCommand};
use crate::msg::diagnostics::Diagnostics;
use crate::msg::encoders::{CameraEncoder, WheelEncoders};
use crate::msg::ground_truth::GroundTruth;
use crate::msg::imu::Imu;
use crate::msg::localization::{IcpOdometry, LocFix};
use crate::msg::plan::{Headings, Obstacles, Plan};
use crate::msg::scan::Scan;
use crate::msg::state::State;

/// Capacities of one publish-subscribe service.
///
/// Each publisher preallocates `max_subscribers × (subscriber_buffer + subscriber_borrowed) +
/// history + publisher_loaned` samples (iceoryx2's worst case), so these numbers bound the shared
/// memory a run reserves and keep it small enough to `mlockall`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ServiceSizing {
    /// Publishers the service admits. 2, so a restarted process can publish before the dead one's
    /// port is cleaned up.
    pub max_publishers: usize,
    /// Subscribers the service admits: the consumer, a recorder or monitor, a probe.
    pub max_subscribers: usize,
    /// Samples a late subscriber receives on connecting (latched topics such as `plan`).
    pub history: usize,
    /// Samples queued per subscriber; with safe overflow the oldest is overwritten.
    pub subscriber_buffer: usize,
    /// Samples a subscriber may hold at once while reading in place.
    pub subscriber_borrowed: usize,
    /// Samples a publisher may hold loaned at once (loan → write → send).
    pub publisher_loaned: usize,
}

impl ServiceSizing {
    const fn stream(subscriber_buffer: usize) -> Self {
        ServiceSizing {
            max_publishers: 2,
            max_subscribers: 3,
            history: 0,
            subscriber_buffer,
            subscriber_borrowed: 1,
            publisher_loaned: 1,
        }
    }

    const fn latched(subscriber_buffer: usize) -> Self {
        ServiceSizing {
            history: 1,
            ..Self::stream(subscriber_buffer)
        }
    }

    /// Samples one publisher preallocates.
    pub const fn samples_per_publisher(&self) -> usize {
        self.max_subscribers * (self.subscriber_buffer + self.subscriber_borrowed)
            + self.history
            + self.publisher_loaned
    }

    /// Payload bytes one publisher's data segment holds, for a payload of `payload_size` bytes.
    pub const fn payload_bytes_per_publisher(&self, payload_size: usize) -> usize {
        self.samples_per_publisher() * payload_size
    }
}

/// A topic carrying messages of type `T`.
#[derive(Debug)]
pub struct Topic<T> {
    /// Name below the run prefix, e.g. `imu/base`.
    pub name: &'static str,
    /// Service capacities.
    pub sizing: ServiceSizing,
    /// Nominal publishing rate, Hz (0 for "on change").
    pub rate_hz: f64,
    _message: PhantomData<fn() -> T>,
}

impl<T> Clone for Topic<T> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<T> Copy for Topic<T> {}

impl<T: Message> Topic<T> {
    /// A topic named `name` (below the run prefix) at `rate_hz` with `sizing`. Every topic of the
    /// system is a constant below; this is public for tools and benchmarks with topics of their
    /// own.
    pub const fn new(name: &'static str, rate_hz: f64, sizing: ServiceSizing) -> Self {
        Topic {
            name,
            sizing,
            rate_hz,
            _message: PhantomData,
        }
    }

    /// Size, type and capacities, without the type parameter.
    pub fn info(&self) -> TopicInfo {
        TopicInfo {
            name: self.name,
            type_name: T::TYPE_NAME,
            payload_size: std::mem::size_of::<T>(),
            rate_hz: self.rate_hz,
            sizing: self.sizing,
        }
    }
}

/// A topic's description, for reports and for registering recorder channels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TopicInfo {
    pub name: &'static str,
    pub type_name: &'static str,
    pub payload_size: usize,
    pub rate_hz: f64,
    pub sizing: ServiceSizing,
}

impl TopicInfo {
    /// Shared memory one publisher of this topic reserves for payloads, bytes.
    pub fn payload_bytes_per_publisher(&self) -> usize {
        self.sizing.payload_bytes_per_publisher(self.payload_size)
    }
}

/// Base IMU, sim → rt-core, 150 Hz.
pub const IMU_BASE: Topic<Imu> = Topic::new("imu/base", 150.0, ServiceSizing::stream(8));
/// Camera IMU (turns with the camera), sim → rt-core, 150 Hz.
pub const IMU_CAMERA: Topic<Imu> = Topic::new("imu/camera", 150.0, ServiceSizing::stream(8));
/// Wheel encoders, sim → rt-core, 100 Hz.
pub const ENCODERS_WHEELS: Topic<WheelEncoders> =
    Topic::new("encoders/wheels", 100.0, ServiceSizing::stream(4));
/// Camera-joint encoder, sim → rt-core, 100 Hz.
pub const ENCODERS_CAMERA: Topic<CameraEncoder> =
    Topic::new("encoders/camera", 100.0, ServiceSizing::stream(4));
/// Laser scan, sim → planner, 10 Hz.
pub const SCAN: Topic<Scan> = Topic::new("scan", 10.0, ServiceSizing::stream(4));
/// Camera features and depth rays, sim → planner, 15 Hz.
pub const CAMERA: Topic<CameraFrame> = Topic::new("camera", 15.0, ServiceSizing::stream(4));
/// Ground truth, sim → recorder/eval only, 100 Hz.
pub const GROUND_TRUTH: Topic<GroundTruth> =
    Topic::new("ground_truth", 100.0, ServiceSizing::stream(16));
/// Motor set-points, rt-core → sim, loop rate.
pub const CMD_MOTORS: Topic<MotorCommand> =
    Topic::new("cmd/motors", 100.0, ServiceSizing::stream(4));
/// State estimate, rt-core → planner, loop rate.
pub const STATE: Topic<State> = Topic::new("state", 100.0, ServiceSizing::stream(16));
/// Plan-following status, rt-core → planner, loop rate.
pub const CONTROL_STATUS: Topic<ControlStatus> =
    Topic::new("control/status", 100.0, ServiceSizing::stream(16));
/// Scan-matching odometry, planner → rt-core, per scan.
pub const ODOM_ICP: Topic<IcpOdometry> = Topic::new("odom/icp", 10.0, ServiceSizing::stream(4));
/// Loop-closure position fix, planner → rt-core, on closure.
pub const LOC_FIX: Topic<LocFix> = Topic::new("loc/fix", 0.0, ServiceSizing::stream(4));
/// Waypoint plan, planner → rt-core, on change; latched so a restarted controller gets it.
pub const PLAN: Topic<Plan> = Topic::new("plan", 0.0, ServiceSizing::latched(2));
/// Feature-based camera headings, planner → rt-core, 10 Hz; latched.
pub const HEADINGS: Topic<Headings> = Topic::new("headings", 10.0, ServiceSizing::latched(4));
/// Nearest obstacles, planner → rt-core, 10 Hz; latched.
pub const OBSTACLES: Topic<Obstacles> = Topic::new("obstacles", 10.0, ServiceSizing::latched(4));
/// Health counters, every node, 1 Hz.
pub const DIAGNOSTICS: Topic<Diagnostics> = Topic::new(
    "diagnostics",
    1.0,
    ServiceSizing {
        // rt-core and the planner both publish, and each may restart before its old port is
        // cleaned up.
        max_publishers: 4,
        ..ServiceSizing::stream(8)
    },
);

/// Lockstep clock: master → rt-core.
pub const CLOCK_TICK_CONTROL: Topic<ClockTick> =
    Topic::new("clock/control/tick", 0.0, ServiceSizing::stream(4));
/// Lockstep clock: rt-core → master.
pub const CLOCK_REPLY_CONTROL: Topic<ClockReply> =
    Topic::new("clock/control/reply", 0.0, ServiceSizing::stream(4));
/// Lockstep clock: master → planner.
pub const CLOCK_TICK_PLANNER: Topic<ClockTick> =
    Topic::new("clock/planner/tick", 0.0, ServiceSizing::stream(4));
/// Lockstep clock: planner → master.
pub const CLOCK_REPLY_PLANNER: Topic<ClockReply> =
    Topic::new("clock/planner/reply", 0.0, ServiceSizing::stream(4));

/// Every topic, in DESIGN §3 order.
pub fn all_topics() -> [TopicInfo; 16] {
    [
        IMU_BASE.info(),
        IMU_CAMERA.info(),
        ENCODERS_WHEELS.info(),
        ENCODERS_CAMERA.info(),
        SCAN.info(),
        CAMERA.info(),
        GROUND_TRUTH.info(),
        CMD_MOTORS.info(),
        STATE.info(),
        CONTROL_STATUS.info(),
        ODOM_ICP.info(),
        LOC_FIX.info(),
        PLAN.info(),
        HEADINGS.info(),
        OBSTACLES.info(),
        DIAGNOSTICS.info(),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn topic_names_are_unique() {
        let topics = all_topics();
        for (i, a) in topics.iter().enumerate() {
            for b in &topics[i + 1..] {
                assert_ne!(a.name, b.name);
            }
        }
    }

    #[test]
    fn samples_per_publisher_counts_every_queue_slot() {
        let s = ServiceSizing::stream(4);
        assert_eq!(s.samples_per_publisher(), 3 * (4 + 1) + 1);
        assert_eq!(
            ServiceSizing::latched(2).samples_per_publisher(),
            3 * 3 + 1 + 1
        );
    }
}
