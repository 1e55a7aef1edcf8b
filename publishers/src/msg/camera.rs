//! What the RGB-D camera gives the planner (`camera`): visual features and a planar depth profile.

use bytemuck::{Pod, Zeroable};
use iceoryx2::prelude::ZeroCopySend;

use crate::header::Header;
use crate::message::impl_message;
use crate::validate::{Invalid, count, in_range};

/// Feature capacity (the reference extracts at most 500).
pub const CAMERA_MAX_FEATURES: usize = 512;
/// Depth-ray capacity across the horizontal field of view.
pub const CAMERA_MAX_RAYS: usize = 256;
/// Farthest depth a camera frame may claim, m.
pub const MAX_CAMERA_DEPTH: f64 = 20.0;

/// One camera frame, in the camera frame (x along the optical axis, y left).
///
/// Features stand for keypoints with a quantised descriptor: `feature_word[i]` is the visual word,
/// `feature_bearing[i]` the horizontal bearing from the optical axis, `feature_depth[i]` the depth
/// along the ray. Depth rays sample the depth image's horizontal profile: ray i points at
/// `ray_angle_min + i·ray_angle_increment`; `+∞` means no return within `depth_max`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable, ZeroCopySend)]
#[type_name("swivel.CameraFrame")]
pub struct CameraFrame {
    pub header: Header,
    /// Horizontal field of view, rad (69.4° for the D435).
    pub fov: f64,
    /// Closest valid depth, m.
    pub depth_min: f64,
    /// Farthest valid depth, m.
    pub depth_max: f64,
    /// Bearing of ray 0, rad.
    pub ray_angle_min: f64,
    /// Bearing step between rays, rad.
    pub ray_angle_increment: f64,
    /// Features in use.
    pub feature_count: u32,
    /// Rays in use.
    pub ray_count: u32,
    /// Visual word of each feature.
    pub feature_word: [u32; CAMERA_MAX_FEATURES],
    /// Bearing of each feature from the optical axis, rad, within ±fov/2.
    pub feature_bearing: [f64; CAMERA_MAX_FEATURES],
    /// Depth of each feature, m, within [depth_min, depth_max].
    pub feature_depth: [f64; CAMERA_MAX_FEATURES],
    /// Depth of each ray, m.
    pub ray_depth: [f64; CAMERA_MAX_RAYS],
}

impl CameraFrame {
    fn check(&self) -> Result<(), Invalid> {
        let nf = count("feature_count", self.feature_count, CAMERA_MAX_FEATURES)?;
        let nr = count("ray_count", self.ray_count, CAMERA_MAX_RAYS)?;
        in_range("fov", &[self.fov], 1e-3, std::f64::consts::PI)?;
        in_range("depth_min", &[self.depth_min], 0.0, MAX_CAMERA_DEPTH)?;
        in_range(
            "depth_max",
            &[self.depth_max],
            self.depth_min,
            MAX_CAMERA_DEPTH,
        )?;
        let half = 0.5 * self.fov + 1e-9;
        in_range("ray_angle_min", &[self.ray_angle_min], -half, half)?;
        in_range(
            "ray_angle_increment",
            &[self.ray_angle_increment],
            0.0,
            self.fov,
        )?;
        in_range("feature_bearing", &self.feature_bearing[..nf], -half, half)?;
        in_range(
            "feature_depth",
            &self.feature_depth[..nf],
            self.depth_min,
            self.depth_max,
        )?;
        for &d in &self.ray_depth[..nr] {
            if d != f64::INFINITY {
                in_range("ray_depth", &[d], self.depth_min, self.depth_max)?;
            }
        }
        let last = self.ray_angle_min + nr.saturating_sub(1) as f64 * self.ray_angle_increment;
        in_range("ray_angle_increment", &[last], -half, half)
    }

    /// Features in use as (word, bearing, depth).
    pub fn features(&self) -> impl Iterator<Item = (u32, f64, f64)> + '_ {
        let n = (self.feature_count as usize).min(CAMERA_MAX_FEATURES);
        (0..n).map(|i| {
            (
                self.feature_word[i],
                self.feature_bearing[i],
                self.feature_depth[i],
            )
        })
    }

    /// Ray depths in use.
    pub fn rays(&self) -> &[f64] {
        &self.ray_depth[..(self.ray_count as usize).min(CAMERA_MAX_RAYS)]
    }
}
impl_message!(CameraFrame, "swivel.CameraFrame");
