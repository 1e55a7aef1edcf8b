//! The differential IMU: the base and camera IMU streams paired by stamp, giving the joint's rate
//! γ̇ = ω_cam,z − ω_base,z (the joint axis is vertical; nothing else about the two IMUs'
//! alignment is assumed).
//!
//! A camera sample pairs with the nearest base sample within the tolerance, each base sample
//! with at most one camera sample, ties to the earlier base sample. A camera sample is decided
//! only once the base stream has moved past its window (a base stamp > its stamp + tolerance),
//! when every base sample that could be its partner is known; camera samples are decided in
//! stamp order. The pairs therefore depend only on the two streams, not on how their samples are
//! split across calls, as long as neither stream runs more than [`CAPACITY`] samples ahead of the
//! other. A base sample no camera sample can reach any more, a camera sample decided without a
//! partner, and a sample evicted from a full ring are counted as unpaired.

use publishers::msg::imu::{Imu, MAX_GYRO};

use super::ekf::seconds_to_ns;
use super::ring::Ring;

/// Samples buffered per stream, and decided pairs awaiting `pop_pair` (≈ 0.2 s at 150 Hz).
pub const CAPACITY: usize = 32;

#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
struct BaseSample {
    stamp_ns: u64,
    rate: f64,
    paired: bool,
}

#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
struct CameraSample {
    stamp_ns: u64,
    rate: f64,
}

/// Pairs the two IMU streams.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DifferentialImu {
    tolerance_ns: u64,
    base: Ring<BaseSample, CAPACITY>,
    camera: Ring<CameraSample, CAPACITY>,
    pairs: Ring<(u64, f64), CAPACITY>,
    newest_base_ns: Option<u64>,
    newest_camera_ns: Option<u64>,
    unpaired: u64,
    invalid: u64,
    dropped_pairs: u64,
}

const NO_BASE: BaseSample = BaseSample {
    stamp_ns: 0,
    rate: 0.0,
    paired: false,
};
const NO_CAMERA: CameraSample = CameraSample {
    stamp_ns: 0,
    rate: 0.0,
};

impl DifferentialImu {
    /// Pairs samples whose stamps differ by at most `tolerance_ns`.
    pub fn new(tolerance_ns: u64) -> Self {
        Self {
            tolerance_ns,
            base: Ring::new(NO_BASE),
            camera: Ring::new(NO_CAMERA),
            pairs: Ring::new((0, 0.0)),
            newest_base_ns: None,
            newest_camera_ns: None,
            unpaired: 0,
            invalid: 0,
            dropped_pairs: 0,
        }
    }

    /// With the camera EKF's `imu_pairing_tolerance` (s).
    pub fn from_config(cfg: &model::config::estimation::CameraEkf) -> Self {
        Self::new(seconds_to_ns(cfg.imu_pairing_tolerance))
    }

    /// Adds a base IMU sample. A non-finite or out-of-range yaw rate, or a stamp before the
    /// stream's previous one, is counted invalid and ignored.
    pub fn push_base(&mut self, imu: &Imu) {
        let Some((stamp_ns, rate)) = accept(imu, self.newest_base_ns) else {
            self.invalid += 1;
            return;
        };
        self.newest_base_ns = Some(stamp_ns);
        if let Some(old) = self.base.push(BaseSample {
            stamp_ns,
            rate,
            paired: false,
        }) && !old.paired
        {
            self.unpaired += 1;
        }
        self.decide();
    }

    /// Adds a camera IMU sample; invalid ones as in [`DifferentialImu::push_base`].
    pub fn push_camera(&mut self, imu: &Imu) {
        let Some((stamp_ns, rate)) = accept(imu, self.newest_camera_ns) else {
            self.invalid += 1;
            return;
        };
        self.newest_camera_ns = Some(stamp_ns);
        if self.camera.push(CameraSample { stamp_ns, rate }).is_some() {
            self.unpaired += 1;
        }
        self.decide();
    }

    /// The oldest decided pair: (camera sample's stamp, ω_cam,z − ω_base,z). Pairs come out in
    /// stamp order.
    pub fn pop_pair(&mut self) -> Option<(u64, f64)> {
        self.pairs.pop()
    }

    /// Samples of either stream that never found a partner.
    pub fn unpaired(&self) -> u64 {
        self.unpaired
    }

    /// Samples ignored as invalid (non-finite or out-of-range rate, stamp going backwards).
    pub fn invalid(&self) -> u64 {
        self.invalid
    }

    /// Decided pairs overwritten because `pop_pair` was not called for [`CAPACITY`] of them.
    pub fn dropped_pairs(&self) -> u64 {
        self.dropped_pairs
    }

    /// Ends both streams: decides every waiting camera sample with the base samples at hand and
    /// counts every base sample left unpaired. Later samples continue the streams (their stamps
    /// still may not go backwards).
    pub fn flush(&mut self) {
        while let Some(c) = self.camera.pop() {
            self.decide_one(c);
        }
        while let Some(b) = self.base.pop() {
            if !b.paired {
                self.unpaired += 1;
            }
        }
    }

    /// Decides the camera samples whose window the base stream has passed, then retires the
    /// base samples no undecided or future camera sample can reach.
    fn decide(&mut self) {
        while let (Some(c), Some(newest_base)) = (self.camera.front().copied(), self.newest_base_ns)
        {
            if newest_base <= c.stamp_ns.saturating_add(self.tolerance_ns) {
                break;
            }
            self.camera.pop();
            self.decide_one(c);
        }
        // Camera stamps never decrease, so none to come is older than this.
        let earliest_camera = match self.camera.front() {
            Some(c) => Some(c.stamp_ns),
            None => self.newest_camera_ns,
        };
        let Some(earliest_camera) = earliest_camera else {
            return;
        };
        while let Some(b) = self.base.front().copied() {
            if b.stamp_ns.saturating_add(self.tolerance_ns) >= earliest_camera {
                break;
            }
            self.base.pop();
            if !b.paired {
                self.unpaired += 1;
            }
        }
    }

    /// Pairs camera sample `c` with its nearest unpaired base sample in the window, if any.
    fn decide_one(&mut self, c: CameraSample) {
        let mut best: Option<(usize, u64)> = None;
        for i in 0..self.base.len() {
            let Some(b) = self.base.get(i) else { break };
            let gap = b.stamp_ns.abs_diff(c.stamp_ns);
            if b.paired || gap > self.tolerance_ns {
                continue;
            }
            // Strictly nearer only: ties keep the earlier sample.
            if best.is_none_or(|(_, g)| gap < g) {
                best = Some((i, gap));
            }
        }
        let Some(b) = best.and_then(|(i, _)| self.base.get_mut(i)) else {
            self.unpaired += 1;
            return;
        };
        b.paired = true;
        let difference = c.rate - b.rate;
        if self.pairs.push((c.stamp_ns, difference)).is_some() {
            self.dropped_pairs += 1;
        }
    }
}

/// The stamp and yaw rate of an acceptable sample: finite, within the gyro range, not before the
/// stream's previous stamp.
fn accept(imu: &Imu, previous_ns: Option<u64>) -> Option<(u64, f64)> {
    let (stamp_ns, rate) = (imu.header.stamp_ns, imu.gyro[2]);
    let in_range = rate.is_finite() && rate.abs() <= MAX_GYRO;
    let in_order = previous_ns.is_none_or(|p| stamp_ns >= p);
    (in_range && in_order).then_some((stamp_ns, rate))
}
