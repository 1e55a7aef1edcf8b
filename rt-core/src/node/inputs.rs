//! What the control node consumes in one tick: the messages the executive drained, per topic, in
//! arrival order; and the merge that feeds them to the estimators in stamp order.

use publishers::msg::encoders::{CameraEncoder, WheelEncoders};
use publishers::msg::imu::Imu;
use publishers::msg::localization::{IcpOdometry, LocFix};
use publishers::msg::plan::{Headings, Obstacles, Plan};

/// One tick's inputs. Slices hold what each subscriber delivered since the last tick, oldest first;
/// latched topics hand over at most their newest message.
#[derive(Debug, Clone, Copy, Default)]
pub struct ControlInputs<'a> {
    pub imu_base: &'a [Imu],
    pub imu_camera: &'a [Imu],
    pub wheel_encoders: &'a [WheelEncoders],
    pub camera_encoder: &'a [CameraEncoder],
    pub icp_odometry: &'a [IcpOdometry],
    pub loc_fix: &'a [LocFix],
    pub plan: Option<&'a Plan>,
    pub headings: Option<&'a Headings>,
    pub obstacles: Option<&'a Obstacles>,
}

impl ControlInputs<'_> {
    /// The newest stamp among the IMU and encoder samples (0 if none): the sensor sample a
    /// command answers, for latency measurement downstream.
    pub fn newest_sensor_stamp_ns(&self) -> u64 {
        fn newest<T: publishers::Message>(batch: &[T]) -> u64 {
            batch.iter().map(|m| m.header().stamp_ns).max().unwrap_or(0)
        }
        newest(self.imu_base)
            .max(newest(self.imu_camera))
            .max(newest(self.wheel_encoders))
            .max(newest(self.camera_encoder))
    }
}

/// A measurement stream; the order is the tie-break between equal stamps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Stream {
    WheelEncoders = 0,
    CameraEncoder = 1,
    ImuBase = 2,
    ImuCamera = 3,
    IcpOdometry = 4,
    LocFix = 5,
}

/// Number of [`Stream`]s.
pub const STREAMS: usize = 6;

/// One measurement, borrowed from the inputs.
#[derive(Debug, Clone, Copy)]
pub enum Measurement<'a> {
    WheelEncoders(&'a WheelEncoders),
    CameraEncoder(&'a CameraEncoder),
    ImuBase(&'a Imu),
    ImuCamera(&'a Imu),
    IcpOdometry(&'a IcpOdometry),
    LocFix(&'a LocFix),
}

impl Measurement<'_> {
    pub fn stream(&self) -> Stream {
        match self {
            Measurement::WheelEncoders(_) => Stream::WheelEncoders,
            Measurement::CameraEncoder(_) => Stream::CameraEncoder,
            Measurement::ImuBase(_) => Stream::ImuBase,
            Measurement::ImuCamera(_) => Stream::ImuCamera,
            Measurement::IcpOdometry(_) => Stream::IcpOdometry,
            Measurement::LocFix(_) => Stream::LocFix,
        }
    }

    pub fn stamp_ns(&self) -> u64 {
        match self {
            Measurement::WheelEncoders(m) => m.header.stamp_ns,
            Measurement::CameraEncoder(m) => m.header.stamp_ns,
            Measurement::ImuBase(m) | Measurement::ImuCamera(m) => m.header.stamp_ns,
            Measurement::IcpOdometry(m) => m.header.stamp_ns,
            Measurement::LocFix(m) => m.header.stamp_ns,
        }
    }
}

/// Walks the six measurement streams of a tick merged by stamp (equal stamps in [`Stream`] order,
/// then arrival order), without allocating. Each stream is taken in its own order even if its
/// stamps are not sorted: the node rejects a stamp that goes backwards within a stream.
pub struct StampMerge<'a> {
    inputs: ControlInputs<'a>,
    cursor: [usize; STREAMS],
}

impl<'a> StampMerge<'a> {
    pub fn new(inputs: ControlInputs<'a>) -> Self {
        Self {
            inputs,
            cursor: [0; STREAMS],
        }
    }

    fn peek(&self, s: usize) -> Option<Measurement<'a>> {
        let i = self.cursor[s];
        let x = &self.inputs;
        match s {
            0 => x.wheel_encoders.get(i).map(Measurement::WheelEncoders),
            1 => x.camera_encoder.get(i).map(Measurement::CameraEncoder),
            2 => x.imu_base.get(i).map(Measurement::ImuBase),
            3 => x.imu_camera.get(i).map(Measurement::ImuCamera),
            4 => x.icp_odometry.get(i).map(Measurement::IcpOdometry),
            _ => x.loc_fix.get(i).map(Measurement::LocFix),
        }
    }
}

impl<'a> Iterator for StampMerge<'a> {
    type Item = Measurement<'a>;

    fn next(&mut self) -> Option<Measurement<'a>> {
        let mut best: Option<(usize, Measurement<'a>)> = None;
        for s in 0..STREAMS {
            if let Some(m) = self.peek(s)
                && best.is_none_or(|(_, b)| m.stamp_ns() < b.stamp_ns())
            {
                best = Some((s, m));
            }
        }
        let (s, m) = best?;
        self.cursor[s] += 1;
        Some(m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use bytemuck::Zeroable;

    #[test]
    fn streams_merge_by_stamp_with_a_fixed_tie_order() {
        let mut imu = [Imu::zeroed(); 3];
        for (k, s) in [5u64, 10, 20].iter().enumerate() {
            imu[k].header.stamp_ns = *s;
        }
        let mut wheels = [WheelEncoders::zeroed(); 2];
        wheels[0].header.stamp_ns = 10;
        wheels[1].header.stamp_ns = 15;
        let inputs = ControlInputs {
            imu_base: &imu,
            wheel_encoders: &wheels,
            ..Default::default()
        };
        let order: Vec<(Stream, u64)> = StampMerge::new(inputs)
            .map(|m| (m.stream(), m.stamp_ns()))
            .collect();
        assert_eq!(
            order,
            vec![
                (Stream::ImuBase, 5),
                (Stream::WheelEncoders, 10),
                (Stream::ImuBase, 10),
                (Stream::WheelEncoders, 15),
                (Stream::ImuBase, 20),
            ]
        );
    }
}
