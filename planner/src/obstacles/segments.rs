//! A scan split into segments at range discontinuities (adaptive breakpoints), each with the
//! shape facts that decide whether it may be a person: point count, diameter, whether both ends
//! are real discontinuities, and where the centre of a disc seen that way would be.

use publishers::msg::scan::SCAN_BEAMS;

use super::free_space::{Beam, RangeImage};

/// Two neighbouring returns belong to one surface unless they are farther apart than a surface
/// seen at this incidence would put them (Borges & Aldon's adaptive breakpoint, λ), rad. Below
/// 15° a wall breaks into pieces; those are flat, far apart and never "whole" objects in free
/// space for long, and a lower λ would merge a person into the wall 0.4 m behind them at 5 m.
const BREAK_INCIDENCE: f64 = 15.0 * std::f64::consts::PI / 180.0;
/// Added to the breakpoint distance, m: the simulator's walls are rasterised into 5 cm cells (a
/// slanted wall is a staircase), and real ones have texture.
pub(super) const SURFACE_STEP: f64 = 0.05;
/// Added to the breakpoint distance, in σ of the range noise.
pub(super) const NOISE_SIGMAS: f64 = 3.0;

/// One segment: consecutive returns of one surface, in beam order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Segment {
    /// Index of its first point in [`Segments::points`].
    pub first: usize,
    /// Number of points.
    pub len: usize,
    /// Largest distance between two of its points, m; +∞ once above the limit it was measured
    /// against (the exact value of a long wall is of no use and costs n²).
    pub diameter: f64,
    /// Both ends are real discontinuities: the beam beyond each end returned from farther away,
    /// or not at all. An end next to a nearer return is occluded, and the segment may be the
    /// visible part of something larger whose centroid slides as the occluder moves.
    pub whole: bool,
    /// This segment read as the visible side of a disc (a person).
    pub disc: DiscView,
}

/// A segment read as the visible side of a disc, seen from the laser.
///
/// The centre is placed at `near + radius` along `direction`: the nearest return of a disc is its
/// point facing the laser, whose range changes smoothly as the disc moves, while the centroid
/// jumps radially by ~R/n each time a beam starts or stops grazing its edge. The radius itself
/// is quantised by the beam count, so a track smooths it ([`tracker`](super::tracker)) before
/// using it for its measurement.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct DiscView {
    /// Where the laser was (odometry frame), m.
    pub sensor: [f64; 2],
    /// Unit vector from the laser to the points' centroid: the bearing of the centre, whose
    /// beams fall symmetrically about it.
    pub direction: [f64; 2],
    /// Shortest range of the segment, m.
    pub near: f64,
    /// Radius of a disc whose half-angle is half the segment's n beams: the edges lie half a
    /// beam beyond the end points on average, so n·Δφ and not (n − 1)·Δφ, m.
    pub radius: f64,
}

impl DiscView {
    /// Placeholder for unused slots.
    pub const EMPTY: DiscView = DiscView {
        sensor: [0.0; 2],
        direction: [1.0, 0.0],
        near: 0.0,
        radius: 0.0,
    };

    /// The centre of the disc of `radius` seen this way.
    pub fn centre(&self, radius: f64) -> [f64; 2] {
        let d = self.near + radius;
        [
            self.sensor[0] + d * self.direction[0],
            self.sensor[1] + d * self.direction[1],
        ]
    }
}

impl Segment {
    const EMPTY: Segment = Segment {
        first: 0,
        len: 0,
        diameter: 0.0,
        whole: false,
        disc: DiscView::EMPTY,
    };
}

/// A scan's returns in the odometry frame, grouped into segments.
#[derive(Debug, Clone)]
pub(super) struct Segments {
    /// The returns, segment after segment, each in beam order.
    points: [[f64; 2]; SCAN_BEAMS],
    /// The beam of each point.
    beams: [u16; SCAN_BEAMS],
    len: usize,
    segments: [Segment; SCAN_BEAMS],
    count: usize,
}

impl Segments {
    pub fn new() -> Self {
        Self {
            points: [[0.0; 2]; SCAN_BEAMS],
            beams: [0; SCAN_BEAMS],
            len: 0,
            segments: [Segment::EMPTY; SCAN_BEAMS],
            count: 0,
        }
    }

    /// Splits `image` into segments; diameters above `max_diameter` are reported as +∞. `noise`
    /// is the σ of the range noise, m.
    pub fn split(&mut self, image: &RangeImage, noise: f64, max_diameter: f64) {
        self.len = 0;
        self.count = 0;
        let n = image.len().min(SCAN_BEAMS);
        if n == 0 {
            return;
        }
        let inc = image.increment();
        let gain = inc.sin() / (BREAK_INCIDENCE - inc).sin().max(1e-6);
        let slack = SURFACE_STEP + NOISE_SIGMAS * noise;
        let full = image.full_circle();
        let connected = |i: usize, j: usize| -> bool {
            match (image.beam(i), image.beam(j), image.point(i), image.point(j)) {
                (Beam::Hit(ri), Beam::Hit(rj), Some(p), Some(q)) => {
                    let d = (p[0] - q[0]).hypot(p[1] - q[1]);
                    d <= ri.min(rj) * gain + slack
                }
                _ => false,
            }
        };
        // Start at a segment's first beam, so that a segment across the seam of a full circle is
        // not cut in two. A full ring with no break at all is one segment with no ends.
        let start = if full {
            (0..n)
                .find(|&i| matches!(image.beam(i), Beam::Hit(_)) && !connected((i + n - 1) % n, i))
        } else {
            Some(0)
        };
        let ring = start.is_none();
        let start = start.unwrap_or(0);
        let mut open = false;
        let mut prev = 0;
        for k in 0..n {
            let i = (start + k) % n;
            let Some(p) = image.point(i) else {
                open = false;
                continue;
            };
            if !(open && connected(prev, i)) {
                self.segments[self.count] = Segment {
                    first: self.len,
                    ..Segment::EMPTY
                };
                self.count += 1;
                open = true;
            }
            self.points[self.len] = p;
            self.beams[self.len] = i as u16;
            self.len += 1;
            self.segments[self.count - 1].len += 1;
            prev = i;
        }
        for s in 0..self.count {
            let seg = self.segments[s];
            let pts = &self.points[seg.first..seg.first + seg.len];
            let (a, b) = (
                self.beams[seg.first] as usize,
                self.beams[seg.first + seg.len - 1] as usize,
            );
            let whole = !ring
                && end_is_free(image, a, before(a, n, full))
                && end_is_free(image, b, after(b, n, full));
            self.segments[s].diameter = diameter(pts, max_diameter);
            self.segments[s].whole = whole;
            self.segments[s].disc = disc_view(pts, [image.pose[0], image.pose[1]], inc);
        }
    }

    /// The segments, in beam order from a break.
    pub fn segments(&self) -> &[Segment] {
        &self.segments[..self.count]
    }

    /// The points of `segment`.
    pub fn points_of(&self, segment: &Segment) -> &[[f64; 2]] {
        &self.points[segment.first..segment.first + segment.len]
    }

    /// All points, segment after segment.
    pub fn points(&self) -> &[[f64; 2]] {
        &self.points[..self.len]
    }

    /// The beam of each point, as [`points`](Self::points).
    pub fn beams(&self) -> &[u16] {
        &self.beams[..self.len]
    }
}

/// The beam before `i`, if the scan has one there.
fn before(i: usize, n: usize, full: bool) -> Option<usize> {
    match i {
        0 if full => Some(n - 1),
        0 => None,
        _ => Some(i - 1),
    }
}

/// The beam after `i`, if the scan has one there.
fn after(i: usize, n: usize, full: bool) -> Option<usize> {
    match i + 1 {
        j if j < n => Some(j),
        _ if full => Some(0),
        _ => None,
    }
}

/// Whether the segment end at beam `end` is a real discontinuity: the beam beyond it saw
/// nothing or something farther. Beyond the scan's coverage nothing is known: false.
fn end_is_free(image: &RangeImage, end: usize, beyond: Option<usize>) -> bool {
    let Beam::Hit(r_end) = image.beam(end) else {
        return false;
    };
    match beyond.map(|j| image.beam(j)) {
        Some(Beam::NoReturn) => true,
        Some(Beam::Hit(r)) => r > r_end,
        Some(Beam::Invalid) | None => false,
    }
}

/// The largest distance between two of `pts`, or +∞ as soon as one pair exceeds `limit`: a long
/// wall is rejected after a few pairs, and only compact segments pay the full n².
fn diameter(pts: &[[f64; 2]], limit: f64) -> f64 {
    let limit2 = limit * limit;
    let mut best = 0.0f64;
    for (i, p) in pts.iter().enumerate() {
        for q in &pts[i + 1..] {
            let d2 = (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2);
            if d2 > limit2 {
                return f64::INFINITY;
            }
            best = best.max(d2);
        }
    }
    best.sqrt()
}

/// `pts` (in beam order, `increment` apart) read as the visible side of a disc seen from `sensor`
/// (see [`DiscView`]).
fn disc_view(pts: &[[f64; 2]], sensor: [f64; 2], increment: f64) -> DiscView {
    let n = pts.len().max(1) as f64;
    let (sx, sy) = pts
        .iter()
        .fold((0.0, 0.0), |(x, y), p| (x + p[0], y + p[1]));
    let (dx, dy) = (sx / n - sensor[0], sy / n - sensor[1]);
    let d = dx.hypot(dy);
    let direction = if d > 0.0 && d.is_finite() {
        [dx / d, dy / d]
    } else {
        [1.0, 0.0]
    };
    let near = pts
        .iter()
        .map(|p| (p[0] - sensor[0]).hypot(p[1] - sensor[1]))
        .fold(f64::INFINITY, f64::min);
    // R = (near + R)·sin(half-angle).
    let s = (0.5 * n * increment).min(std::f64::consts::FRAC_PI_2).sin();
    let radius = if s < 1.0 && near.is_finite() {
        near * s / (1.0 - s)
    } else {
        0.0
    };
    DiscView {
        sensor,
        direction,
        near: if near.is_finite() { near } else { 0.0 },
        radius,
    }
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;
    use bytemuck::Zeroable;
    use publishers::msg::scan::Scan;
    use std::f64::consts::{PI, TAU};

    /// A full 360-beam scan of `ranges(bearing)` from the origin facing +x (the pieces' tests use
    /// it too).
    pub(in crate::obstacles) fn image(ranges: impl Fn(f64) -> f64) -> RangeImage {
        let mut s = Scan::zeroed();
        s.angle_min = -PI;
        s.angle_increment = TAU / SCAN_BEAMS as f64;
        s.range_min = 0.1;
        s.range_max = 50.0;
        s.count = SCAN_BEAMS as u32;
        for i in 0..SCAN_BEAMS {
            s.ranges[i] = ranges(s.bearing(i));
        }
        RangeImage::new(&s, [0.0; 3])
    }

    #[test]
    fn segments_a_disc_in_front_of_a_ring_is_whole_compact_and_centred() {
        // A 0.25 m disc at (2, 0) in front of a 4 m ring.
        let (c, r) = (2.0f64, 0.25f64);
        let im = image(|b| {
            // |t·u − (c, 0)| = r along the unit bearing u: t² − 2ct·cos b + c² − r² = 0.
            let k = b.cos();
            let disc = (c * k).powi(2) - (c * c - r * r);
            if k > 0.0 && disc >= 0.0 {
                c * k - disc.sqrt()
            } else {
                4.0
            }
        });
        let mut segs = Segments::new();
        segs.split(&im, 0.01, 0.8);
        // The ring (one segment across the seam at ±π, the disc cuts it at two breaks) and the
        // disc.
        assert_eq!(segs.segments().len(), 2, "{:?}", segs.segments());
        let disc = segs.segments().iter().find(|s| s.len < 30).unwrap();
        assert!(disc.whole);
        assert!((disc.diameter - 0.5).abs() < 0.05, "{disc:?}");
        let v = disc.disc;
        assert!((v.radius - 0.25).abs() < 0.03, "{v:?}");
        let c = v.centre(0.25);
        assert!((c[0] - 2.0).abs() < 0.01 && c[1].abs() < 1e-9, "{v:?}");
        let ring = segs.segments().iter().find(|s| s.len > 30).unwrap();
        assert!(!ring.whole, "the ring's ends are occluded by the disc");
        assert_eq!(ring.diameter, f64::INFINITY);
        assert_eq!(segs.beams().len(), SCAN_BEAMS);
        // A plain ring has no ends at all.
        let mut plain = Segments::new();
        plain.split(&image(|_| 4.0), 0.01, 0.8);
        assert_eq!(plain.segments().len(), 1);
        assert!(!plain.segments()[0].whole);
    }

    #[test]
    fn segments_no_return_beams_split_and_count_as_free_ends() {
        // Returns only between −10° and +10°, at 3 m: one whole segment of 21 points... which is
        // 1.05 m across, so not compact.
        let im = image(|b| {
            if b.abs() <= 10.5f64.to_radians() {
                3.0
            } else {
                f64::INFINITY
            }
        });
        let mut segs = Segments::new();
        segs.split(&im, 0.01, 0.8);
        assert_eq!(segs.segments().len(), 1);
        let s = segs.segments()[0];
        assert_eq!(s.len, 21);
        assert!(s.whole);
        assert_eq!(s.diameter, f64::INFINITY);
        assert!(
            (diameter(segs.points_of(&s), 2.0) - 2.0 * 3.0 * 10f64.to_radians().sin()).abs() < 1e-9
        );
    }
}
