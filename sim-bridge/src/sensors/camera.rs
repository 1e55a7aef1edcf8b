//! The RGB-D camera (reference §6, paper §IV-A): visual features with line of sight, and a fan of
//! depth rays across the horizontal field of view.
//!
//! # Features
//! A feature of the world's [`Texture`] is reported when all of these hold, checked in this order:
//! its depth (distance from the camera) is within [depth_min, depth_max]; its bearing from the
//! optical axis is within ±fov/2; its face points towards the camera and is seen within
//! `detection.max_incidence_deg` of its normal; a detection draw succeeds, with probability
//! p(depth)·cos(incidence)^`incidence_exponent` (p = `near_prob` up to `near_range`, falling
//! linearly to `far_prob` at depth_max); and the segment from the camera to it crosses no blocking
//! cell and no mover (exact ray casts; see below). Its bearing is that of the centre of the pixel
//! column it projects to (`width_px`, pinhole model), after Gaussian noise of `bearing_noise`
//! (applied in the image plane, which is the same to first order); its depth gets Gaussian noise
//! of σ = `depth_noise`·depth², kept within [depth_min, depth_max]. A frame with more detections
//! than the message holds keeps the strongest (largest response), then lists them by bearing.
//!
//! # Shared lines of sight
//! The detected features of one cell face share their casts: if the lines of sight to the two
//! outermost of them cross no blocking cell, none of the lines in between does either. (Those
//! lines fill a triangle narrower than the features' span on the face, 90 % of a cell, so a
//! blocking cell cannot lie inside it without crossing one of its two long sides; the third side
//! lies on the face, which no blocking cell crosses.) Movers are checked for each line. Where an
//! outermost line is blocked, each line is cast on its own. The result is the same as casting
//! every line, which a test checks.
//!
//! # Depth rays
//! `rays` rays from −fov/2 to +fov/2; each reads the distance along it to the first wall or mover
//! within [depth_min, depth_max] with the same depth noise, or +∞.

use glam::DVec2;
use model::angle::wrap;
use model::config::sensors::Camera as CameraConfig;
use publishers::Header;
use publishers::msg::camera::{CAMERA_MAX_FEATURES, CameraFrame};
use rand_chacha::ChaCha8Rng;

use crate::cast::Caster;
use crate::movers::Movers;
use crate::rng;
use crate::texture::{Feature, Texture};

/// Most detections one frame considers before keeping the strongest; more are dropped (and
/// counted) rather than allocated for.
pub const MAX_CANDIDATES: usize = 8192;

/// A detected feature waiting for its line of sight.
#[derive(Debug, Clone, Copy)]
struct Pending {
    feature: Feature,
    offset: DVec2,
    depth: f64,
    visible: bool,
}

/// The detections of one face: `pending[start..end]`.
#[derive(Debug, Clone, Copy)]
struct Run {
    start: usize,
    end: usize,
    /// The lines of sight to both ends are clear, so all of the run's are.
    shared: bool,
}

/// A detection before it is written into the frame.
#[derive(Debug, Clone, Copy)]
struct Detection {
    response: f32,
    word: u32,
    bearing: f64,
    depth: f64,
}

/// What a frame found, for the node's counters.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct FrameStats {
    /// Detections reported.
    pub features: u64,
    /// Detections beyond the message's capacity, dropped as the weakest.
    pub capped: u64,
    /// Detections beyond [`MAX_CANDIDATES`], dropped unseen.
    pub overflow: u64,
}

/// The camera's fixed parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Optics {
    half_fov: f64,
    depth_min: f64,
    depth_max: f64,
    ray_increment: f64,
    bearing_noise: f64,
    depth_noise: f64,
    /// Pinhole focal length and image width, px.
    focal_px: f64,
    width_px: f64,
    near_prob: f64,
    near_range: f64,
    far_prob: f64,
    incidence_exponent: f64,
    cos_max_incidence: f64,
}

impl Optics {
    pub fn new(config: &CameraConfig) -> Self {
        let fov = config.hfov_deg.to_radians();
        let d = &config.detection;
        Self {
            half_fov: 0.5 * fov,
            depth_min: config.depth_min,
            depth_max: config.depth_max,
            ray_increment: fov / (config.rays - 1) as f64,
            bearing_noise: config.bearing_noise,
            depth_noise: config.depth_noise,
            focal_px: 0.5 * config.width_px as f64 / (0.5 * fov).tan(),
            width_px: config.width_px as f64,
            near_prob: d.near_prob,
            near_range: d.near_range,
            far_prob: d.far_prob,
            incidence_exponent: d.incidence_exponent,
            cos_max_incidence: d.max_incidence_deg.to_radians().cos(),
        }
    }

    /// The probability of detecting a feature in view, with line of sight, at `depth` m, seen at
    /// an incidence whose cosine is `cos_incidence`.
    pub fn detection_probability(&self, depth: f64, cos_incidence: f64) -> f64 {
        if cos_incidence < self.cos_max_incidence {
            return 0.0;
        }
        let by_depth = if depth <= self.near_range {
            self.near_prob
        } else {
            let t = ((depth - self.near_range) / (self.depth_max - self.near_range)).min(1.0);
            self.near_prob + (self.far_prob - self.near_prob) * t
        };
        // powf costs as much as the rest of the test; the usual exponents need none.
        let by_angle = match self.incidence_exponent {
            0.0 => 1.0,
            1.0 => cos_incidence,
            2.0 => cos_incidence * cos_incidence,
            e => cos_incidence.powf(e),
        };
        by_depth * by_angle
    }

    /// σ of the depth noise at `depth`, m.
    pub fn depth_sigma(&self, depth: f64) -> f64 {
        self.depth_noise * depth * depth
    }

    /// A measured depth: `depth` with noise, kept within the limits.
    fn noisy_depth(&self, rng: &mut ChaCha8Rng, depth: f64) -> f64 {
        let sigma = self.depth_sigma(depth);
        let noisy = if sigma > 0.0 {
            depth + sigma * rng::normal(rng)
        } else {
            depth
        };
        noisy.clamp(self.depth_min, self.depth_max)
    }

    /// The image column (0 at the left edge) that a point at camera-frame coordinates
    /// (`forward` > 0, `left`) falls in, with the bearing noise: Gaussian in the image plane with
    /// σ = `bearing_noise`·f·(1 + (left/forward)²) px, which is `bearing_noise` in angle to first
    /// order (the pinhole's dx/dθ), and no trigonometry.
    fn measured_column(&self, rng: &mut ChaCha8Rng, forward: f64, left: f64) -> usize {
        let t = left / forward;
        let mut x = 0.5 * self.width_px - self.focal_px * t;
        if self.bearing_noise > 0.0 {
            x += self.bearing_noise * self.focal_px * (1.0 + t * t) * rng::normal(rng);
        }
        // Truncation is the floor for x > 0, and x ≤ 0 is column 0 anyway.
        if x > 0.0 {
            (x as usize).min(self.width_px as usize - 1)
        } else {
            0
        }
    }

    /// The bearing of the centre of image column `column`, within the field of view.
    pub fn column_bearing(&self, column: usize) -> f64 {
        let x = 0.5 * self.width_px - (column as f64 + 0.5);
        (x / self.focal_px)
            .atan()
            .clamp(-self.half_fov, self.half_fov)
    }
}

/// Widest image whose column bearings are tabulated rather than computed per feature.
const MAX_TABULATED_COLUMNS: usize = 1 << 16;

/// The camera: its optics, its noise stream and a preallocated buffer of candidate detections.
#[derive(Debug, Clone)]
pub struct CameraModel {
    optics: Optics,
    /// The bearing of each image column's centre (empty for very wide images).
    column_bearings: Vec<f64>,
    ray_directions: Vec<DVec2>,
    /// This frame's ray directions in the world, and what each hit.
    ray_world: Vec<DVec2>,
    ray_hits: Vec<Option<f64>>,
    /// Cast every line of sight on its own (a test's reference; the output is the same).
    unshared: bool,
    pending: Vec<Pending>,
    runs: Vec<Run>,
    targets: Vec<DVec2>,
    clear: Vec<bool>,
    candidates: Vec<Detection>,
    rng: ChaCha8Rng,
    seq: u64,
}

impl CameraModel {
    pub fn new(config: &CameraConfig, rng: ChaCha8Rng) -> Self {
        let optics = Optics::new(config);
        let column_bearings = if config.width_px <= MAX_TABULATED_COLUMNS {
            (0..config.width_px)
                .map(|c| optics.column_bearing(c))
                .collect()
        } else {
            Vec::new()
        };
        Self {
            optics,
            column_bearings,
            ray_directions: (0..config.rays)
                .map(|i| DVec2::from_angle(-optics.half_fov + i as f64 * optics.ray_increment))
                .collect(),
            ray_world: vec![DVec2::X; config.rays],
            ray_hits: vec![None; config.rays],
            unshared: false,
            pending: Vec::with_capacity(MAX_CANDIDATES),
            runs: Vec::with_capacity(MAX_CANDIDATES),
            targets: Vec::with_capacity(MAX_CANDIDATES),
            clear: Vec::with_capacity(MAX_CANDIDATES),
            candidates: Vec::with_capacity(MAX_CANDIDATES),
            rng,
            seq: 0,
        }
    }

    pub fn optics(&self) -> &Optics {
        &self.optics
    }

    /// Casts every line of sight on its own instead of sharing them per face: slower, the same
    /// frames (for the test that says so).
    pub fn set_unshared_lines_of_sight(&mut self, unshared: bool) {
        self.unshared = unshared;
    }

    /// A frame at `now_ns` from a camera at `position` looking along world yaw `heading`.
    #[allow(clippy::too_many_arguments)]
    pub fn frame(
        &mut self,
        out: &mut CameraFrame,
        now_ns: u64,
        caster: &Caster,
        movers: &Movers,
        texture: &Texture,
        position: DVec2,
        heading: f64,
    ) -> FrameStats {
        let o = self.optics;
        out.header = Header {
            stamp_ns: now_ns,
            seq: self.seq,
        };
        self.seq += 1;
        out.fov = 2.0 * o.half_fov;
        out.depth_min = o.depth_min;
        out.depth_max = o.depth_max;
        out.ray_angle_min = -o.half_fov;
        out.ray_angle_increment = o.ray_increment;
        let stats = self.features(out, caster, movers, texture, position, heading);
        self.rays(out, caster, movers, position, heading);
        stats
    }

    fn features(
        &mut self,
        out: &mut CameraFrame,
        caster: &Caster,
        movers: &Movers,
        texture: &Texture,
        position: DVec2,
        heading: f64,
    ) -> FrameStats {
        let o = self.optics;
        let Self {
            candidates,
            pending,
            runs,
            targets,
            clear,
            rng,
            unshared,
            column_bearings,
            ..
        } = self;
        candidates.clear();
        pending.clear();
        runs.clear();
        let mut overflow = 0;
        let axis = DVec2::from_angle(heading);
        let (min2, max2) = (o.depth_min * o.depth_min, o.depth_max * o.depth_max);
        let cos_half = o.half_fov.cos();
        let (lo, hi) = view_box(position, heading, o.half_fov, o.depth_max);
        let keep =
            |a: DVec2, b: DVec2| sector_meets_box(position, heading, o.half_fov, o.depth_max, a, b);
        // 1. Every detection in view, grouped in runs of one face each.
        let mut face = u32::MAX;
        texture.for_each_in_buckets(lo, hi, keep, Some(position), |f: &Feature| {
            let offset = f.position - position;
            let d2 = offset.length_squared();
            if d2 < min2 || d2 > max2 {
                return;
            }
            let depth = d2.sqrt();
            if offset.dot(axis) < depth * cos_half {
                return;
            }
            // The face must look back at the camera: cos(incidence) = n · (camera − feature) / d.
            let cos_incidence = -f.normal.dot(offset) / depth;
            if cos_incidence < o.cos_max_incidence {
                return;
            }
            if rng::uniform(rng) >= o.detection_probability(depth, cos_incidence) {
                return;
            }
            if pending.len() == pending.capacity() {
                overflow += 1;
                return;
            }
            if f.face != face {
                runs.push(Run {
                    start: pending.len(),
                    end: pending.len(),
                    shared: false,
                });
                face = f.face;
            }
            if let Some(run) = runs.last_mut() {
                run.end += 1;
            }
            pending.push(Pending {
                feature: *f,
                offset,
                depth,
                visible: false,
            });
        });
        // 2. One line of sight to each end of a face's run; where both are clear, all of the
        //    run's are (see the module doc).
        targets.clear();
        if !*unshared {
            for run in runs.iter() {
                if run.end - run.start >= 2 {
                    let (first, last) = outermost(&pending[run.start..run.end]);
                    targets.push(pending[run.start + first].feature.position);
                    targets.push(pending[run.start + last].feature.position);
                }
            }
            clear.clear();
            clear.resize(targets.len(), false);
            caster.grid_lines_of_sight(position, targets, clear);
            let mut k = 0;
            for run in runs.iter_mut() {
                if run.end - run.start >= 2 {
                    run.shared = clear[k] && clear[k + 1];
                    k += 2;
                }
            }
        }
        // 3. Every other line of sight on its own.
        targets.clear();
        for run in runs.iter() {
            if !run.shared {
                targets.extend(
                    pending[run.start..run.end]
                        .iter()
                        .map(|p| p.feature.position),
                );
            }
        }
        clear.clear();
        clear.resize(targets.len(), false);
        caster.grid_lines_of_sight(position, targets, clear);
        let mut k = 0;
        for run in runs.iter() {
            for p in &mut pending[run.start..run.end] {
                p.visible = if run.shared {
                    true
                } else {
                    k += 1;
                    clear[k - 1]
                };
            }
        }
        // 4. Movers, then the measurements, in the order the features were met.
        let left = axis.perp();
        for p in pending.iter() {
            let target = p.feature.position;
            if !p.visible || movers.blocks_segment(position, target) {
                continue;
            }
            if candidates.len() == candidates.capacity() {
                overflow += 1;
                continue;
            }
            let column = o.measured_column(rng, p.offset.dot(axis), p.offset.dot(left));
            let bearing = match column_bearings.get(column) {
                Some(&b) => b,
                None => o.column_bearing(column),
            };
            candidates.push(Detection {
                response: p.feature.response,
                word: p.feature.word,
                bearing,
                depth: o.noisy_depth(rng, p.depth),
            });
        }
        let mut capped = 0;
        let kept = if candidates.len() > CAMERA_MAX_FEATURES {
            capped = (candidates.len() - CAMERA_MAX_FEATURES) as u64;
            candidates.select_nth_unstable_by(CAMERA_MAX_FEATURES - 1, |a, b| {
                b.response.total_cmp(&a.response)
            });
            &mut candidates[..CAMERA_MAX_FEATURES]
        } else {
            &mut candidates[..]
        };
        kept.sort_unstable_by(|a, b| {
            a.bearing
                .total_cmp(&b.bearing)
                .then(a.word.cmp(&b.word))
                .then(a.depth.total_cmp(&b.depth))
        });
        let n = kept.len();
        for (i, c) in kept.iter().enumerate() {
            out.feature_word[i] = c.word;
            out.feature_bearing[i] = c.bearing;
            out.feature_depth[i] = c.depth;
        }
        out.feature_word[n..].fill(0);
        out.feature_bearing[n..].fill(0.0);
        out.feature_depth[n..].fill(0.0);
        out.feature_count = n as u32;
        FrameStats {
            features: n as u64,
            capped,
            overflow,
        }
    }

    fn rays(
        &mut self,
        out: &mut CameraFrame,
        caster: &Caster,
        movers: &Movers,
        position: DVec2,
        heading: f64,
    ) {
        let o = self.optics;
        let axis = DVec2::from_angle(heading);
        let n = self.ray_directions.len();
        for (world, ray) in self.ray_world.iter_mut().zip(&self.ray_directions) {
            *world = axis.rotate(*ray);
        }
        caster.hits(
            movers,
            position,
            &self.ray_world,
            o.depth_max,
            &mut self.ray_hits,
        );
        for (depth, hit) in out.ray_depth.iter_mut().zip(&self.ray_hits) {
            *depth = match *hit {
                Some(d) if d >= o.depth_min => o.noisy_depth(&mut self.rng, d),
                _ => f64::INFINITY,
            };
        }
        out.ray_depth[n..].fill(0.0);
        out.ray_count = n as u32;
    }
}

/// The indices of the two features of a face's run that lie outermost along the face.
fn outermost(run: &[Pending]) -> (usize, usize) {
    let normal = run[0].feature.normal;
    let along = |p: &Pending| p.feature.position.perp_dot(normal);
    let (mut first, mut last) = (0, 0);
    for (i, p) in run.iter().enumerate() {
        if along(p) < along(&run[first]) {
            first = i;
        }
        if along(p) > along(&run[last]) {
            last = i;
        }
    }
    (first, last)
}

/// Whether the box `lo`–`hi` may meet the sector of half-angle `half_fov` (< π/2) around
/// `heading` and radius `range` from `apex`: false only when the box is certainly outside it
/// (beyond the range, or wholly beyond one of the sector's straight edges).
pub fn sector_meets_box(
    apex: DVec2,
    heading: f64,
    half_fov: f64,
    range: f64,
    lo: DVec2,
    hi: DVec2,
) -> bool {
    let nearest = apex.clamp(lo, hi);
    if nearest.distance_squared(apex) > range * range {
        return false;
    }
    let corners = [lo, DVec2::new(hi.x, lo.y), hi, DVec2::new(lo.x, hi.y)];
    // Outward normals of the two edges: the left edge at heading + half_fov, the right one at
    // heading − half_fov.
    let left = DVec2::from_angle(heading + half_fov).perp();
    let right = -DVec2::from_angle(heading - half_fov).perp();
    for normal in [left, right] {
        if corners.iter().all(|c| (*c - apex).dot(normal) > 0.0) {
            return false;
        }
    }
    true
}

/// The bounding box of the circular sector a camera at `position` sees: half-angle `half_fov`
/// around `heading`, radius `range`.
pub fn view_box(position: DVec2, heading: f64, half_fov: f64, range: f64) -> (DVec2, DVec2) {
    let mut lo = position;
    let mut hi = position;
    let mut include = |angle: f64| {
        let p = position + DVec2::from_angle(angle) * range;
        lo = lo.min(p);
        hi = hi.max(p);
    };
    include(heading - half_fov);
    include(heading + half_fov);
    // The arc's extreme points along ±x and ±y, where they lie within the sector.
    for k in 0..4 {
        let axis = f64::from(k) * std::f64::consts::FRAC_PI_2;
        if wrap(axis - heading).abs() <= half_fov {
            include(axis);
        }
    }
    (lo, hi)
}

#[cfg(test)]
mod tests {
    use super::*;
    use model::config::Config;

    #[test]
    fn the_view_box_holds_the_sector() {
        let p = DVec2::new(1.0, 2.0);
        let (lo, hi) = view_box(p, 0.0, 0.6, 4.0);
        assert!((hi.x - 5.0).abs() < 1e-12, "{hi}");
        assert!((lo.x - 1.0).abs() < 1e-12);
        assert!((hi.y - (2.0 + 4.0 * 0.6f64.sin())).abs() < 1e-12);
        let (lo, _) = view_box(p, 3.0, 0.6, 4.0);
        assert!((lo.x + 3.0).abs() < 1e-12, "{lo}");
    }

    #[test]
    fn boxes_beyond_the_sector_are_culled() {
        let apex = DVec2::ZERO;
        let meets = |lo: [f64; 2], hi: [f64; 2]| {
            sector_meets_box(apex, 0.0, 0.6, 4.0, DVec2::from(lo), DVec2::from(hi))
        };
        assert!(meets([1.0, -0.5], [2.0, 0.5]));
        assert!(meets([-0.5, -0.5], [0.5, 0.5]));
        assert!(!meets([4.5, -0.5], [5.5, 0.5]), "beyond the range");
        assert!(!meets([1.0, 2.0], [2.0, 3.0]), "left of the left edge");
        assert!(!meets([1.0, -3.0], [2.0, -2.0]), "right of the right edge");
        assert!(!meets([-2.0, -0.5], [-1.0, 0.5]), "behind");
        // Straddling an edge stays.
        assert!(meets([2.0, 1.0], [3.0, 2.0]));
    }

    #[test]
    fn bearings_are_quantised_to_pixel_columns() {
        let config = Config::default().sensors.camera;
        let mut rng = crate::rng::stream(1, crate::rng::Stream::Camera);
        let mut optics = Optics::new(&config);
        optics.bearing_noise = 0.0;
        let f = optics.focal_px;
        assert!((f - 424.0 / 34.7f64.to_radians().tan()).abs() < 1e-9);
        // A bearing maps to the centre of its column, within half a pixel of itself, and the
        // centre to itself.
        for b in [-0.6f64, -0.1, 0.0, 1e-4, 0.3, 0.6] {
            let column = optics.measured_column(&mut rng, b.cos(), b.sin());
            let q = optics.column_bearing(column);
            assert!((q - b).abs() <= 0.5 / f + 1e-12, "{b} → {q}");
            assert_eq!(optics.measured_column(&mut rng, q.cos(), q.sin()), column);
        }
        assert_eq!(optics.measured_column(&mut rng, 1.0, 5.0), 0);
        assert_eq!(optics.measured_column(&mut rng, 1.0, -5.0), 847);
        assert!(optics.column_bearing(0) <= optics.half_fov);
        // The left edge is positive (counter-clockwise) bearing.
        assert!(optics.column_bearing(0) > 0.6 && optics.column_bearing(847) < -0.6);
    }
}
