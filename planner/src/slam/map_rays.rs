//! The depth rays of a camera frame as the map uses them: cut at the grid's range and thinned to
//! the grid's resolution.
//!
//! Why thin: the map is re-assembled from every keyframe's rays after a loop closure, so its cost
//! is rays × cells per ray × keyframes. The camera's 256 rays over 69.4° are 0.27° apart, 1.9 cm
//! at 4 m: two to three rays cross each 5 cm cell even at the far end, and more nearer. Keeping
//! every `stride`-th ray, with the stride the largest that keeps neighbouring rays at most one
//! cell apart at `range_max`, still sweeps every cell of the view cone up to `range_max` and
//! halves the cost of every insertion and re-assembly. A frame updates each cell once whichever
//! rays cross it ([`crate::mapping::LogOddsGrid::insert_frame`]), so the thinned frame changes
//! the map only where the skipped ray alone hit a different cell.

use publishers::msg::camera::CameraFrame;

use crate::mapping::DepthRays;

/// The rays of `frame` for a grid of `cell_size` cut at `range_max`: rays beyond the cut return
/// nothing (`+∞`, clearing up to the cut), and every `stride`-th ray is kept (see the module).
pub fn map_rays(frame: &CameraFrame, cell_size: f64, range_max: f64) -> DepthRays {
    let max_range = frame.depth_max.min(range_max);
    let step = frame.ray_angle_increment;
    let stride = stride(step, cell_size, max_range);
    let depths = frame
        .rays()
        .iter()
        .step_by(stride)
        .map(|&d| if d > max_range { f64::INFINITY } else { d })
        .collect();
    DepthRays {
        angle_min: frame.ray_angle_min,
        angle_increment: step * stride as f64,
        max_range,
        depths,
    }
}

/// The largest ray stride whose neighbouring rays stay within one cell at `range`; 1 when the
/// inputs give no sensible answer (they are validated by the mapper afterwards).
pub fn stride(angle_increment: f64, cell_size: f64, range: f64) -> usize {
    let spacing = angle_increment * range;
    let k = (cell_size / spacing).floor();
    if k.is_finite() && k >= 1.0 {
        // At most the ray count: any larger stride keeps the first ray only either way.
        (k as usize).min(publishers::msg::camera::CAMERA_MAX_RAYS)
    } else {
        1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_camera_at_4_m_and_5_cm_keeps_every_second_ray() {
        let step = 69.4f64.to_radians() / 255.0;
        // 1.9 cm apart at 4 m: two rays fit in a 5 cm cell, three do not.
        assert_eq!(stride(step, 0.05, 4.0), 2);
        assert_eq!(stride(step, 0.01, 4.0), 1);
        assert_eq!(stride(0.0, 0.05, 4.0), 1);
        assert_eq!(stride(f64::NAN, 0.05, 4.0), 1);
    }
}
