//! Where one tick's drained messages wait for the node: a fixed-capacity batch per measurement
//! stream and the newest message of each latched topic, allocated once, so draining never
//! allocates; and the drain itself, bounded so that a flood cannot stretch a tick.

use publishers::Message;
use publishers::msg::encoders::{CameraEncoder, WheelEncoders};
use publishers::msg::imu::Imu;
use publishers::msg::localization::{IcpOdometry, LocFix};
use publishers::msg::plan::{Headings, Obstacles, Plan};
use publishers::transport::{Subscriber, TransportError};

use super::clock::TickTime;
use super::latency::{INPUT_COUNT, Input, LatencyBook};
use crate::node::ControlInputs;

/// Most messages taken from one subscriber in one tick. Each subscriber queues at most 16
/// (publishers::topic), so this drains all of them; more wait for the next tick.
pub const DRAIN_CAPACITY: usize = 32;

/// Up to `N` messages of one stream, oldest first.
pub struct Batch<T, const N: usize> {
    items: [T; N],
    len: usize,
}

impl<T: Message, const N: usize> Batch<T, N> {
    fn new() -> Self {
        Self {
            items: [T::zeroed(); N],
            len: 0,
        }
    }

    pub fn as_slice(&self) -> &[T] {
        &self.items[..self.len]
    }

    /// Replaces the batch by what `sub` holds (at most `N`), recording each message's age at
    /// receipt; returns how many it took, and the receive error that ended the drain early, if
    /// any.
    fn drain_from<S: Subscriber<T>>(
        &mut self,
        sub: &mut S,
        input: Input,
        book: &mut LatencyBook,
        time: TickTime,
    ) -> (usize, Option<TransportError>) {
        self.len = 0;
        let (items, len) = (&mut self.items, &mut self.len);
        let error = drain(sub, N, |m| {
            book.record_age(input, time.now_ns(), m.header().stamp_ns);
            items[*len] = *m;
            *len += 1;
        });
        (self.len, error)
    }
}

/// Hands up to `max` waiting messages to `read`; stops at the first receive error and returns it.
fn drain<T: Message, S: Subscriber<T>>(
    sub: &mut S,
    max: usize,
    mut read: impl FnMut(&T),
) -> Option<TransportError> {
    for _ in 0..max {
        match sub.recv_with(&mut read) {
            Ok(Some(())) => {}
            Ok(None) => return None,
            Err(e) => return Some(e),
        }
    }
    None
}

/// The newest message of a latched topic taken this tick, if any.
pub struct Latest<T> {
    msg: T,
    fresh: bool,
}

impl<T: Message> Latest<T> {
    fn new() -> Self {
        Self {
            msg: T::zeroed(),
            fresh: false,
        }
    }

    pub fn get(&self) -> Option<&T> {
        self.fresh.then_some(&self.msg)
    }

    /// Takes up to `max` waiting messages and keeps the newest; only that one is used, so only
    /// its age is recorded. Returns how many it took and the error that ended the drain, if any.
    fn drain_from<S: Subscriber<T>>(
        &mut self,
        sub: &mut S,
        input: Input,
        max: usize,
        book: &mut LatencyBook,
        time: TickTime,
    ) -> (usize, Option<TransportError>) {
        self.fresh = false;
        let mut received_ns = 0;
        let mut n = 0;
        let msg = &mut self.msg;
        let error = drain(sub, max, |m| {
            received_ns = time.now_ns();
            *msg = *m;
            n += 1;
        });
        self.fresh = n > 0;
        if self.fresh {
            book.record_age(input, received_ns, self.msg.header().stamp_ns);
        }
        (n, error)
    }
}

/// One tick's inputs.
pub struct Inbox {
    pub imu_base: Batch<Imu, DRAIN_CAPACITY>,
    pub imu_camera: Batch<Imu, DRAIN_CAPACITY>,
    pub wheel_encoders: Batch<WheelEncoders, DRAIN_CAPACITY>,
    pub camera_encoder: Batch<CameraEncoder, DRAIN_CAPACITY>,
    pub icp_odometry: Batch<IcpOdometry, DRAIN_CAPACITY>,
    pub loc_fix: Batch<LocFix, DRAIN_CAPACITY>,
    pub plan: Latest<Plan>,
    pub headings: Latest<Headings>,
    pub obstacles: Latest<Obstacles>,
    /// Messages taken this tick per input, in [`Input`] order (latched: drained, of which the
    /// newest is used).
    pub taken: [u32; INPUT_COUNT],
}

impl Default for Inbox {
    fn default() -> Self {
        Self::new()
    }
}

impl Inbox {
    pub fn new() -> Self {
        Self {
            imu_base: Batch::new(),
            imu_camera: Batch::new(),
            wheel_encoders: Batch::new(),
            camera_encoder: Batch::new(),
            icp_odometry: Batch::new(),
            loc_fix: Batch::new(),
            plan: Latest::new(),
            headings: Latest::new(),
            obstacles: Latest::new(),
            taken: [0; INPUT_COUNT],
        }
    }

    /// What the node consumes this tick.
    pub fn inputs(&self) -> ControlInputs<'_> {
        ControlInputs {
            imu_base: self.imu_base.as_slice(),
            imu_camera: self.imu_camera.as_slice(),
            wheel_encoders: self.wheel_encoders.as_slice(),
            camera_encoder: self.camera_encoder.as_slice(),
            icp_odometry: self.icp_odometry.as_slice(),
            loc_fix: self.loc_fix.as_slice(),
            plan: self.plan.get(),
            headings: self.headings.get(),
            obstacles: self.obstacles.get(),
        }
    }

    /// Stamp of the newest sensor sample (IMU or encoder) taken this tick, 0 if none: what the
    /// tick's command answers (`MotorCommand::source_stamp_ns`, for end-to-end latency).
    pub fn newest_sensor_stamp_ns(&self) -> u64 {
        fn newest<T: Message>(batch: &[T]) -> u64 {
            batch.iter().map(|m| m.header().stamp_ns).max().unwrap_or(0)
        }
        newest(self.imu_base.as_slice())
            .max(newest(self.imu_camera.as_slice()))
            .max(newest(self.wheel_encoders.as_slice()))
            .max(newest(self.camera_encoder.as_slice()))
    }

    /// Drains one stream subscriber into its batch. A receive error ends that subscriber's drain
    /// for this tick and is returned; what was taken before it stays.
    pub fn drain_stream<T: Message, S: Subscriber<T>>(
        batch: &mut Batch<T, DRAIN_CAPACITY>,
        taken: &mut u32,
        sub: &mut S,
        input: Input,
        book: &mut LatencyBook,
        time: TickTime,
    ) -> Result<(), TransportError> {
        let (n, error) = batch.drain_from(sub, input, book, time);
        *taken = n as u32;
        error.map_or(Ok(()), Err)
    }

    /// Drains one latched subscriber, keeping its newest message.
    pub fn drain_latched<T: Message, S: Subscriber<T>>(
        latest: &mut Latest<T>,
        taken: &mut u32,
        sub: &mut S,
        input: Input,
        book: &mut LatencyBook,
        time: TickTime,
    ) -> Result<(), TransportError> {
        let (n, error) = latest.drain_from(sub, input, DRAIN_CAPACITY, book, time);
        *taken = n as u32;
        error.map_or(Ok(()), Err)
    }
}
