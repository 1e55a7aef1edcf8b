//! Ground-truth trajectories in the TUM format (`timestamp x y z qx qy qz qw` per line), which evo
//! and the TUM tools read.
//!
//! A [`GroundTruth`] sample gives either the base pose or the camera pose. In the 2-D world the
//! camera sits on the joint axis through the base centre, so both share x, y; the camera's yaw is
//! the base yaw plus the joint angle (θ + γ). The paper evaluates the camera frame in its merged
//! runs, so [`TumFrame::Camera`] is what a run's `ground_truth.tum` holds. z is 0 and the
//! rotation is about z only: q = (0, 0, sin(ψ/2), cos(ψ/2)). Timestamps are seconds with
//! nanosecond digits.

use std::io::{self, Write};

use publishers::msg::ground_truth::GroundTruth;

/// Which frame's pose a TUM line gives.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TumFrame {
    /// The camera: the base position with yaw θ + γ.
    #[default]
    Camera,
    /// The base: position and yaw θ.
    Base,
}

/// One TUM line (without its newline) for `sample` in `frame`.
pub fn tum_line(sample: &GroundTruth, frame: TumFrame) -> String {
    let [x, y, theta] = sample.pose;
    let yaw = match frame {
        TumFrame::Camera => theta + sample.camera_angle,
        TumFrame::Base => theta,
    };
    let (qz, qw) = (0.5 * yaw).sin_cos();
    // The half-angle's sign is free; keep qw ≥ 0 so that equal yaws give equal lines.
    let (qz, qw) = if qw < 0.0 { (-qz, -qw) } else { (qz, qw) };
    let secs = sample.header.stamp_ns / 1_000_000_000;
    let nanos = sample.header.stamp_ns % 1_000_000_000;
    format!("{secs}.{nanos:09} {x:.9} {y:.9} 0 0 0 {qz:.9} {qw:.9}")
}

/// Writes every sample of `samples` as a TUM line in `frame`.
pub fn write_tum<'a, W, I>(out: &mut W, samples: I, frame: TumFrame) -> io::Result<()>
where
    W: Write,
    I: IntoIterator<Item = &'a GroundTruth>,
{
    for sample in samples {
        writeln!(out, "{}", tum_line(sample, frame))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use bytemuck::Zeroable;

    #[test]
    fn lines_are_tum() {
        let mut gt = GroundTruth::zeroed();
        gt.header.stamp_ns = 12_000_500_000;
        gt.pose = [1.5, -2.0, std::f64::consts::FRAC_PI_2];
        gt.camera_angle = std::f64::consts::FRAC_PI_2;
        assert_eq!(
            tum_line(&gt, TumFrame::Base),
            "12.000500000 1.500000000 -2.000000000 0 0 0 0.707106781 0.707106781"
        );
        assert_eq!(
            tum_line(&gt, TumFrame::Camera),
            "12.000500000 1.500000000 -2.000000000 0 0 0 1.000000000 0.000000000"
        );
        let mut out = Vec::new();
        write_tum(&mut out, [&gt, &gt], TumFrame::Base).unwrap();
        assert_eq!(String::from_utf8(out).unwrap().lines().count(), 2);
    }
}
