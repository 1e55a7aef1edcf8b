//! `slam.tum`: the optimised keyframe trajectory in the TUM format, which evo reads and which
//! `ground_truth.tum` uses too (same line layout, so the two files compare line for line).

use std::io::{self, Write};

use super::keyframe::KeyframeInfo;

/// Writes one line `stamp_s x y z qx qy qz qw` per keyframe: the optimised camera pose, z = 0,
/// the yaw as a quaternion about z with qw ≥ 0 (the half-angle's sign is free; fixing it makes
/// equal yaws give equal lines). Stamps are seconds with nanosecond digits, exact from the
/// integer; the rest has nine decimals. No header line, as `ground_truth.tum`.
pub fn write_slam_tum(
    keyframes: impl Iterator<Item = KeyframeInfo>,
    out: &mut impl Write,
) -> io::Result<()> {
    for k in keyframes {
        let (qz, qw) = (0.5 * k.pose.theta).sin_cos();
        let (qz, qw) = if qw < 0.0 { (-qz, -qw) } else { (qz, qw) };
        writeln!(
            out,
            "{}.{:09} {:.9} {:.9} 0 0 0 {:.9} {:.9}",
            k.stamp_ns / 1_000_000_000,
            k.stamp_ns % 1_000_000_000,
            k.pose.x,
            k.pose.y,
            qz,
            qw
        )?;
    }
    Ok(())
}
