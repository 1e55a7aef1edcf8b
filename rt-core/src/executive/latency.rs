//! The loop's latency book: one hdrhistogram per metric, created with fixed bounds before the
//! loop so that recording never allocates (reference §3.1), values in ns.
//!
//! Metrics: wake-up latency against the schedule (actual wake − release; a skipped release is
//! recorded too, as the time from its release to the wake-up of the tick that ran instead, so a
//! stall is not hidden by coordinated omission, reference §3.2), estimation time, NMPC time (the
//! node's `control` half), total tick time (wake-up to the end of the tick's work), and the age of
//! each subscribed input at use (receive time − the message's stamp).

use hdrhistogram::Histogram;

/// Significant figures of every histogram (0.1 % resolution).
pub const SIGFIG: u8 = 3;
/// Largest time recorded exactly, ns (10 s); longer ones saturate there.
pub const MAX_TIME_NS: u64 = 10_000_000_000;
/// Largest input age recorded exactly, ns (1 h: a latched plan can be old); older ones saturate.
pub const MAX_AGE_NS: u64 = 3_600_000_000_000;

/// An input topic of the control node, in [`INPUTS`] order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(usize)]
pub enum Input {
    ImuBase = 0,
    ImuCamera = 1,
    WheelEncoders = 2,
    CameraEncoder = 3,
    IcpOdometry = 4,
    LocFix = 5,
    Plan = 6,
    Headings = 7,
    Obstacles = 8,
}

/// Number of [`Input`]s.
pub const INPUT_COUNT: usize = 9;

/// The input topics, in [`Input`] order.
pub const INPUTS: [Input; INPUT_COUNT] = [
    Input::ImuBase,
    Input::ImuCamera,
    Input::WheelEncoders,
    Input::CameraEncoder,
    Input::IcpOdometry,
    Input::LocFix,
    Input::Plan,
    Input::Headings,
    Input::Obstacles,
];

impl Input {
    /// The topic's name (DESIGN §3).
    pub fn topic(self) -> &'static str {
        use publishers::topic as t;
        match self {
            Input::ImuBase => t::IMU_BASE.name,
            Input::ImuCamera => t::IMU_CAMERA.name,
            Input::WheelEncoders => t::ENCODERS_WHEELS.name,
            Input::CameraEncoder => t::ENCODERS_CAMERA.name,
            Input::IcpOdometry => t::ODOM_ICP.name,
            Input::LocFix => t::LOC_FIX.name,
            Input::Plan => t::PLAN.name,
            Input::Headings => t::HEADINGS.name,
            Input::Obstacles => t::OBSTACLES.name,
        }
    }

    /// The age metric's name, `age/<topic>`.
    pub fn metric(self) -> &'static str {
        match self {
            Input::ImuBase => "age/imu/base",
            Input::ImuCamera => "age/imu/camera",
            Input::WheelEncoders => "age/encoders/wheels",
            Input::CameraEncoder => "age/encoders/camera",
            Input::IcpOdometry => "age/odom/icp",
            Input::LocFix => "age/loc/fix",
            Input::Plan => "age/plan",
            Input::Headings => "age/headings",
            Input::Obstacles => "age/obstacles",
        }
    }
}

/// Every histogram of a run.
pub struct LatencyBook {
    /// Actual wake − release, per release (executed or skipped).
    pub wake: Histogram<u64>,
    /// The node's `estimate`.
    pub estimation: Histogram<u64>,
    /// The node's `control` (the NMPC half).
    pub nmpc: Histogram<u64>,
    /// Wake-up to the end of the tick (drain, step, publish, record).
    pub tick: Histogram<u64>,
    /// Receive time − stamp of each message taken, per input.
    pub ages: [Histogram<u64>; INPUT_COUNT],
    /// Messages per input whose stamp was later than their receive time (not recorded as ages:
    /// the publisher's clock is not this one).
    pub future_stamps: [u64; INPUT_COUNT],
}

impl Default for LatencyBook {
    fn default() -> Self {
        Self::new()
    }
}

impl LatencyBook {
    /// Empty histograms with their full counter arrays allocated now.
    pub fn new() -> Self {
        let time =
            || Histogram::new_with_bounds(1, MAX_TIME_NS, SIGFIG).expect("constant, valid bounds");
        let age =
            || Histogram::new_with_bounds(1, MAX_AGE_NS, SIGFIG).expect("constant, valid bounds");
        Self {
            wake: time(),
            estimation: time(),
            nmpc: time(),
            tick: time(),
            ages: std::array::from_fn(|_| age()),
            future_stamps: [0; INPUT_COUNT],
        }
    }

    /// The age of one message of `input` received at `received_ns`.
    pub fn record_age(&mut self, input: Input, received_ns: u64, stamp_ns: u64) {
        let i = input as usize;
        match received_ns.checked_sub(stamp_ns) {
            Some(age) => self.ages[i].saturating_record(age),
            None => self.future_stamps[i] += 1,
        }
    }

    /// Every histogram with its metric name: `wake`, `estimation`, `nmpc`, `tick`, then
    /// `age/<topic>` per input.
    pub fn metrics(&self) -> impl Iterator<Item = (&'static str, &Histogram<u64>)> {
        [
            ("wake", &self.wake),
            ("estimation", &self.estimation),
            ("nmpc", &self.nmpc),
            ("tick", &self.tick),
        ]
        .into_iter()
        .chain(INPUTS.iter().map(|&i| (i.metric(), &self.ages[i as usize])))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ages_from_the_future_are_counted_not_recorded() {
        let mut b = LatencyBook::new();
        b.record_age(Input::Plan, 100, 40);
        b.record_age(Input::Plan, 100, 140);
        assert_eq!(b.ages[Input::Plan as usize].len(), 1);
        assert_eq!(b.ages[Input::Plan as usize].max(), 60);
        assert_eq!(b.future_stamps[Input::Plan as usize], 1);
        assert_eq!(b.metrics().count(), 4 + INPUT_COUNT);
        for (k, i) in INPUTS.iter().enumerate() {
            assert_eq!(*i as usize, k);
            assert_eq!(i.metric(), format!("age/{}", i.topic()));
        }
    }

    #[test]
    fn out_of_range_values_saturate() {
        let mut b = LatencyBook::new();
        b.wake.saturating_record(u64::MAX);
        assert!(b.wake.max() >= MAX_TIME_NS);
        assert_eq!(b.wake.len(), 1);
    }
}
