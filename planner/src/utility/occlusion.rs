//! A polar occlusion buffer: from one viewpoint, which cell centres are certainly visible, which
//! certainly hidden, and which need the exact ray cast ([`line_of_sight`](super::sight)).
//!
//! The rule being sped up is [`line_of_sight`](super::sight::line_of_sight): a centre is hidden
//! iff the ray caster touches an occupied cell other than the target and the viewer's own cell
//! before it. That is decided here only where it is clear by a margin; everything close to a
//! tie goes to the ray caster, so the answer is the same bit for bit.
//!
//! Bearings are handled as the pseudo-angle [`pseudo_angle`] (monotone in the bearing, no
//! `atan2`). Every occupied cell `O` within range (not the viewer's own) is an occluder with
//! - its pseudo-angle interval `[a₀, a₁]`, the bearings of the rays that touch its closed square
//!   (from its corners; under π wide, as the square does not hold the viewpoint);
//! - `r_min`, the distance to the nearest point of the square: no ray enters `O` sooner;
//! - `r_entry`, the largest distance to an end of an edge that faces the viewpoint: a ray that
//!   enters `O` does so through such an edge, and the distance along an edge is largest at an
//!   end, so every ray through `O` enters it by `r_entry`.
//!
//! The circle is cut into `n` equal pseudo-angle bins, several per cell at the far end of the
//! range. Per bin
//! the buffer keeps the smallest `r_min` of the occluders whose interval, widened by a margin,
//! meets the bin (`near`), and the smallest `r_entry` of those whose interval, narrowed by the
//! margin, holds the whole bin (`far`); with each, the cell that set it and the runner-up from
//! another cell, so that the target itself can be left out. For a target centre at distance `d`
//! in bin `k` (leaving the target out):
//! - `near[k] ≥ d + margin`: no occupied cell the ray comes near is reached before `d`, so the
//!   ray caster (which touches only cells within its snap, 10⁻⁹ cells, of the ray) finds none
//!   → **visible**;
//! - `far[k] < d − margin`: the ray passes through the inside of an occupied cell, well clear of
//!   its corners, and enters it before `d` → **hidden**;
//! - otherwise → ask the ray caster.
//!
//! If an occupied cell other than the own one comes within a hair of the viewpoint (the
//! viewpoint on its boundary) the buffer gives up: every cell goes to the ray caster.

/// What the buffer knows about a target centre.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Verdict {
    Visible,
    Hidden,
    /// Too close to call: use the ray caster.
    Unsure,
}

/// Bins per (resolution / range) of bearing, at the least: a cell at the far end of the range
/// spans this many or more.
const BINS_PER_FAR_CELL: f64 = 16.0;
/// Bounds on the bin count.
const MIN_BINS: usize = 64;
const MAX_BINS: usize = 1 << 16;
/// Distance and sideways margin, in cells: far above the ray caster's snap (10⁻⁹ cells) and
/// rounding.
const MARGIN_CELLS: f64 = 1e-6;
/// Added to the distance margin, m: above `line_of_sight`'s 10⁻⁹ m face snap at any resolution.
const MARGIN_M: f64 = 1e-8;
/// An occupied cell nearer than this to the viewpoint, in cells, disables the buffer.
const NEAR_CELLS: f64 = 1e-4;
/// Added to every angular margin: above the rounding of the pseudo-angle and of the bins.
const ANGLE_SLACK: f64 = 1e-9;

/// One bin's best value, the cell that set it, and the best value set by any other cell. In
/// `f32` (12 bytes a bin, so that the buffer stays in cache), rounded the safe way by the caller:
/// down for a lower bound, up for an upper bound.
#[derive(Debug, Clone, Copy)]
struct Best {
    value: f32,
    other: f32,
    cell: u32,
}

impl Best {
    const EMPTY: Self = Self {
        value: f32::INFINITY,
        other: f32::INFINITY,
        cell: u32::MAX,
    };

    fn offer(&mut self, value: f32, cell: u32) {
        if value < self.value {
            self.other = self.value;
            self.value = value;
            self.cell = cell;
        } else if value < self.other {
            self.other = value;
        }
    }

    /// The best value among cells other than `cell`.
    fn without(&self, cell: u32) -> f64 {
        f64::from(if self.cell == cell {
            self.other
        } else {
            self.value
        })
    }
}

/// The buffer; reused from viewpoint to viewpoint (it allocates only when the bin count changes).
#[derive(Debug, Clone, Default)]
pub(crate) struct Occlusion {
    near: Vec<Best>,
    far: Vec<Best>,
    /// Bins per unit of pseudo-angle.
    scale: f64,
    margin: f64,
    lateral: f64,
    near_limit: f64,
    /// An occupied cell touches the viewpoint: every verdict is [`Verdict::Unsure`].
    disabled: bool,
}

impl Occlusion {
    /// Empties the buffer for a new viewpoint on a map of `resolution` seen up to `range`.
    pub(crate) fn reset(&mut self, resolution: f64, range: f64) {
        // A pseudo-angle bin of 4/n spans at most 8/n rad (the pseudo-angle's slope is ½…1).
        let n = (8.0 * BINS_PER_FAR_CELL * range / resolution).ceil();
        let n = if n.is_finite() {
            (n as usize).clamp(MIN_BINS, MAX_BINS)
        } else {
            MAX_BINS
        };
        if self.near.len() != n {
            self.near = vec![Best::EMPTY; n];
            self.far = vec![Best::EMPTY; n];
        } else {
            self.near.fill(Best::EMPTY);
            self.far.fill(Best::EMPTY);
        }
        self.scale = n as f64 / 4.0;
        self.margin = MARGIN_CELLS * resolution + MARGIN_M;
        self.lateral = MARGIN_CELLS * resolution;
        self.near_limit = NEAR_CELLS * resolution;
        self.disabled = false;
    }

    /// The bin position of a pseudo-angle (any real, taken modulo 4): bin `k` covers
    /// `[k, k + 1)` modulo `n`.
    fn position(&self, angle: f64) -> f64 {
        angle * self.scale
    }

    /// Adds the occupied cell `cell` whose square, relative to the viewpoint, is
    /// `[x0, x1] × [y0, y1]`.
    pub(crate) fn add(&mut self, cell: usize, [x0, x1]: [f64; 2], [y0, y1]: [f64; 2]) {
        if self.disabled {
            return;
        }
        // Cells are named by u32 (u32::MAX: none); a larger map is not sped up.
        let Some(cell) = u32::try_from(cell).ok().filter(|&c| c != u32::MAX) else {
            self.disabled = true;
            return;
        };
        let gap = |lo: f64, hi: f64| {
            if lo > 0.0 {
                lo
            } else if hi < 0.0 {
                -hi
            } else {
                0.0
            }
        };
        let r_min = gap(x0, x1).hypot(gap(y0, y1));
        if r_min < self.near_limit {
            self.disabled = true;
            return;
        }
        // The interval from the corners, relative to the centre's pseudo-angle (the square
        // subtends less than π, i.e. less than 2 in pseudo-angle, so the relative angles do not
        // wrap).
        let centre = pseudo_angle(0.5 * (x0 + x1), 0.5 * (y0 + y1));
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for (x, y) in [(x0, y0), (x1, y0), (x0, y1), (x1, y1)] {
            let mut a = pseudo_angle(x, y) - centre;
            if a > 2.0 {
                a -= 4.0;
            } else if a < -2.0 {
                a += 4.0;
            }
            lo = lo.min(a);
            hi = hi.max(a);
        }
        let (a0, a1) = (centre + lo, centre + hi);
        // r_entry: the far ends of the edges facing the viewpoint (an edge on the viewpoint's
        // line counts too, which only makes the bound larger).
        let mut r_entry: f64 = 0.0;
        let mut edge = |faces: bool, ends: [(f64, f64); 2]| {
            if faces {
                for (x, y) in ends {
                    r_entry = r_entry.max(x.hypot(y));
                }
            }
        };
        edge(x0 >= 0.0, [(x0, y0), (x0, y1)]);
        edge(x1 <= 0.0, [(x1, y0), (x1, y1)]);
        edge(y0 >= 0.0, [(x0, y0), (x1, y0)]);
        edge(y1 <= 0.0, [(x0, y1), (x1, y1)]);
        // A sideways miss of `lateral` at distance ≥ r_min is at most this angle, rad, and the
        // pseudo-angle moves no faster than the bearing.
        let slack = self.lateral / r_min + ANGLE_SLACK;
        let (u0, u1) = (self.position(a0 - slack), self.position(a1 + slack));
        let (k0, k1) = (u0.floor() as i64, u1.floor() as i64 + 1);
        offer(&mut self.near, k0, k1, down(r_min), cell);
        let (u0, u1) = (self.position(a0 + slack), self.position(a1 - slack));
        // Bins [k, k + 1] inside [u0, u1].
        let (k0, k1) = (u0.ceil() as i64, u1.floor() as i64);
        offer(&mut self.far, k0, k1, up(r_entry), cell);
    }

    /// The verdict on the centre of `cell` at pseudo-angle `angle` (from [`pseudo_angle`]) and
    /// distance `d`.
    pub(crate) fn verdict(&self, cell: usize, angle: f64, d: f64) -> Verdict {
        let Some(cell) = u32::try_from(cell).ok().filter(|_| !self.disabled) else {
            return Verdict::Unsure;
        };
        // A pseudo-angle in [0, 4] is a position in [0, n]; n is bin 0 again.
        let b = self.position(angle) as usize;
        let b = if b >= self.near.len() { 0 } else { b };
        if self.near[b].without(cell) >= d + self.margin {
            Verdict::Visible
        } else if self.far[b].without(cell) < d - self.margin {
            Verdict::Hidden
        } else {
            Verdict::Unsure
        }
    }
}

/// Offers `value` from `cell` to the bins `k0..k1` (taken modulo the bin count; fewer than it).
fn offer(bins: &mut [Best], k0: i64, k1: i64, value: f32, cell: u32) {
    if k1 <= k0 {
        return;
    }
    let n = bins.len();
    let start = k0.rem_euclid(n as i64) as usize;
    let count = ((k1 - k0) as usize).min(n);
    let head = count.min(n - start);
    for b in &mut bins[start..start + head] {
        b.offer(value, cell);
    }
    for b in &mut bins[..count - head] {
        b.offer(value, cell);
    }
}

/// The largest `f32` ≤ `v`.
fn down(v: f64) -> f32 {
    let f = v as f32;
    if f64::from(f) > v { f.next_down() } else { f }
}

/// The smallest `f32` ≥ `v`.
fn up(v: f64) -> f32 {
    let f = v as f32;
    if f64::from(f) < v { f.next_up() } else { f }
}

/// A monotone stand-in for the bearing of `(x, y)` ≠ 0: 0 along +x, 1 along +y, 2 along −x, 3
/// along −y, in [0, 4] (4 only as the limit from below +x). Its slope is 1/(|cos θ| + |sin θ|)²,
/// between ½ and 1 per radian, and `pseudo_angle(−x, −y) = pseudo_angle(x, y) ± 2`.
pub(crate) fn pseudo_angle(x: f64, y: f64) -> f64 {
    if y >= 0.0 {
        if x >= 0.0 {
            y / (x + y)
        } else {
            1.0 - x / (y - x)
        }
    } else if x < 0.0 {
        2.0 - y / (-x - y)
    } else {
        3.0 + x / (x - y)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_pseudo_angle_rises_with_the_bearing_no_faster_than_it() {
        assert_eq!(pseudo_angle(1.0, 0.0), 0.0);
        assert_eq!(pseudo_angle(0.0, 2.0), 1.0);
        assert_eq!(pseudo_angle(-3.0, 0.0), 2.0);
        assert_eq!(pseudo_angle(0.0, -0.5), 3.0);
        assert_eq!(pseudo_angle(1.0, -1.0), 3.5);
        let n = 100_000;
        let mut last = pseudo_angle(1.0, 0.0);
        for k in 1..n {
            let (t0, t1) = (
                std::f64::consts::TAU * (k - 1) as f64 / n as f64,
                std::f64::consts::TAU * k as f64 / n as f64,
            );
            let p = pseudo_angle(2.5 * t1.cos(), 2.5 * t1.sin());
            assert!(p > last, "{k}");
            assert!(p - last <= (t1 - t0) * (1.0 + 1e-9), "{k}");
            assert!(p - last >= 0.5 * (t1 - t0) * (1.0 - 1e-6), "{k}");
            // Opposite directions are 2 apart.
            let q = pseudo_angle(-2.5 * t1.cos(), -2.5 * t1.sin());
            assert!(((q - p).rem_euclid(4.0) - 2.0).abs() < 1e-12, "{k}");
            last = p;
        }
    }

    #[test]
    fn a_cell_in_front_hides_what_is_behind_it_and_not_what_is_beside_it() {
        let mut o = Occlusion::default();
        o.reset(0.1, 4.0);
        // The square [1, 1.1] × [−0.05, 0.05], straight ahead.
        o.add(7, [1.0, 1.1], [-0.05, 0.05]);
        let v = |o: &Occlusion, x: f64, y: f64| o.verdict(0, pseudo_angle(x, y), x.hypot(y));
        assert_eq!(v(&o, 2.0, 0.0), Verdict::Hidden);
        assert_eq!(v(&o, 0.9, 0.0), Verdict::Visible);
        assert_eq!(v(&o, 2.0, 0.5), Verdict::Visible);
        // Through the square's corner: the ray caster decides.
        assert_eq!(v(&o, 2.0, 0.1), Verdict::Unsure);
        // The cell itself is not its own occluder.
        let d = 1.05f64;
        assert_eq!(o.verdict(7, pseudo_angle(d, 0.0), d), Verdict::Visible);
        // A cell touching the viewpoint: nothing is certain.
        o.add(8, [0.0, 0.1], [0.0, 0.1]);
        assert_eq!(v(&o, 0.9, 0.0), Verdict::Unsure);
    }
}
