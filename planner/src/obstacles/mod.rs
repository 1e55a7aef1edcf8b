//! The obstacles message for the NMPC (`obstacles`): one point per obstacle surface around the
//! robot from the latest scan, in the odometry frame, with the velocity of the moving ones (a
//! person walking) from a tracker.
//!
//! [`ObstacleTracker::offer_scan`] splits each scan into [`segments`] at range discontinuities,
//! turns the compact, unoccluded ones (a disc like a person: ≥ 3 points, ≤ 0.8 m across, both ends
//! real discontinuities) into candidates and follows them with a constant-velocity [`tracker`]. A
//! track becomes moving after 5 associations in a row with speed ≥ 0.15 m/s *and* evidence from
//! [`free_space`]: its segment stands where a scan 0.4 s older saw through, or where it stood
//! then the newest scan sees through. A wall's visible part sliding as the robot drives by, or a
//! static object whose sampled side changes with the view, never gives that evidence. It also
//! splits every segment into straight [`pieces`] (Douglas–Peucker, tolerance one 5 cm map cell
//! plus 3σ of the range noise): a wall is one piece, a corner or a door jamb two or more.
//!
//! [`ObstacleTracker::obstacles`] follows original-implementation.md §2.2 `computeObsPos`, which
//! keeps the nearest point of each costmap_converter polygon, moving obstacles first, then the
//! static ones by distance: the 2 points of each moving segment nearest to the robot, at most 4
//! in all, moved along the track's velocity from the scan's stamp to the message's, with
//! `tracked` = 1; then, static, the nearest point of each piece together with the pieces' end
//! points, nearest first, a point within one map cell of one already listed (two pieces meeting
//! at a corner) listed once. Nearest raw points would all land on the nearest surface and drop
//! the jamb or the corner on the other side. The reference takes each polygon's nearest point
//! anew from every predicted stage; this list is made once per message, so two stand-ins cover
//! the stages ahead: the end points (from a stage ahead the nearest point is often a polygon
//! corner, a jamb's far edge), and each piece's nearest point to the positions
//! [`LOOKAHEAD_M`] ahead of the robot along its planned path (a wall's stretch ahead, a step in
//! it), ranked by its distance to that position. Slots left over go to the nearest other points at least
//! [`FILL_SPACING`] from every listed one, so that a long wall beside the path keeps points
//! along it.
//! The control node inflates, filters and re-sorts them (`rt-core` `obstacle_select`).
//!
//! Pure and deterministic (DESIGN §2): time comes from the scan stamps and the caller's `now_ns`,
//! buffers have fixed capacity (no allocation per scan), ties go by beam order, and nothing
//! iterates a hash map.

mod free_space;
mod pieces;
mod segments;
mod tracker;

use model::config::Config;
use publishers::Header;
use publishers::Message;
use publishers::msg::ground_truth::MAX_COORD;
use publishers::msg::plan::{MAX_OBSTACLE_SPEED, MAX_OBSTACLES, Obstacle, Obstacles};
use publishers::msg::scan::{SCAN_BEAMS, Scan};
use thiserror::Error;

use free_space::{FREE_MARGIN, History, RangeImage};
use pieces::Pieces;
use segments::{DiscView, NOISE_SIGMAS, SURFACE_STEP, Segments};
use tracker::{Candidate, MAX_CANDIDATES, MAX_TRACKS, Tracks};

/// Fewest points of a segment that may be a person: fewer cannot say where its centre is.
const MIN_POINTS: usize = 3;
/// Widest segment that may be a person, m: a person or a cart (the simulator's movers are discs
/// of radius 0.25–0.3 m), not a wall or a table.
const MAX_DIAMETER: f64 = 0.8;
/// Segments whose centre is farther than this from the laser are not tracked, m: a person there
/// spans under 4 beams, and the NMPC's horizon does not reach it.
const TRACK_RANGE: f64 = 8.0;
/// A scan more than this after the previous one restarts the tracker, ns: the tracks'
/// predictions and the free-space history would be stale.
const MAX_GAP_NS: u64 = 500_000_000;
/// Points each moving segment contributes: the nearest two bound the person for the NMPC's
/// distance constraints; more would take static points' slots.
const MOVING_POINTS_PER_TRACK: usize = 2;
/// Slots for moving points in all, so that at least 6 of the 10 stay for the static nearest.
const MAX_MOVING_SLOTS: usize = 4;
/// Moving points are moved along their velocity from the scan's stamp to the message's by at
/// most this, s: three scan periods; beyond that the scan is stale and the point stays put.
const MAX_EXTRAPOLATION_S: f64 = 0.3;
/// A segment stands in space an older scan saw through (or left space the newer one sees
/// through) when at least this fraction of the points checked …
const MIN_FREE_FRACTION: f64 = 0.3;
/// … and at least this many are.
const MIN_FREE_POINTS: usize = 2;
/// The region where a track stood at the baseline scan extends this far beyond half its
/// segment's diameter, m: the error of extrapolating its position back 0.4 s.
const BACKTRACK_SLACK: f64 = 0.1;
/// Two static points closer than this are one obstacle for the NMPC, m: one map cell. Two
/// pieces meeting at a convex corner both have the corner as their nearest point.
const SAME_POINT: f64 = 0.05;
/// Distances along the planned path ahead of the robot, m, at whose positions each piece's
/// nearest point is picked once more (the reference's per-stage nearest point, §2.2 step 4, at
/// two of its 20 stages): a robot sliding along a wall sees the wall ahead of it, and a step or a
/// jamb it will pass, not only the point abeam it was nearest to when the scan was taken (the
/// list is up to a scan period old when the NMPC uses it, 0.1 m at 1 m/s). Half and all of the
/// first second of the NMPC's 2 s horizon at its 1 m/s bound: what the robot reaches before the
/// next lists can steer it away.
///
/// Along the path, not along the robot's velocity: issue 16 measured the velocity's look-ahead
/// closing a loop near walls (small house, a, seed 0, 435–465 s). Points picked ahead of the
/// motion pushed the NMPC back, the reversed motion picked points on the other side, and the
/// command's x speed changed sign from one list to the next (0.21 % of ticks reversed). The path
/// changes only when the planner sends a new one.
pub const LOOKAHEAD_M: [f64; 2] = [0.5, 1.0];
/// Filler points (see the module doc) keep at least this from every listed point, m: a disc of
/// the NMPC's min_dist (0.27 m) clear of two wall points this far apart stays √(0.27² − 0.125²)
/// ≈ 0.24 m from the wall between them, outside the robot's 0.22 m footprint.
pub const FILL_SPACING: f64 = 0.25;

/// Why an [`ObstacleTracker`] could not be built.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ObstacleError {
    /// A configuration value it depends on is outside its range.
    #[error("`{field}` = {value} must be {expected}")]
    OutOfRange {
        field: &'static str,
        value: f64,
        expected: &'static str,
    },
}

/// The obstacle stage of the planner: the latest scan, its segments, the tracks and a short
/// history of scans.
#[derive(Debug, Clone)]
pub struct ObstacleTracker {
    /// σ of the lidar's range noise, m.
    noise: f64,
    /// The latest scan, if `has_scan` (boxed once, overwritten in place: no allocation per scan).
    latest: Box<RangeImage>,
    has_scan: bool,
    segments: Box<Segments>,
    /// The straight pieces of `segments`.
    pieces: Box<Pieces>,
    /// Douglas–Peucker tolerance of the pieces, m.
    line_tolerance: f64,
    history: Box<History>,
    tracks: Tracks,
}

impl ObstacleTracker {
    /// A tracker for the lidar of `config`.
    pub fn new(config: &Config) -> Result<Self, ObstacleError> {
        let noise = config.sensors.lidar.range_noise;
        // The breakpoint distance grows with 3σ; a noise of a good fraction of a person's radius
        // would merge everything.
        if !(noise.is_finite() && (0.0..=FREE_MARGIN / 3.0).contains(&noise)) {
            return Err(ObstacleError::OutOfRange {
                field: "sensors.lidar.range_noise",
                value: noise,
                expected: "finite and in [0, 0.05]",
            });
        }
        Ok(Self {
            noise,
            latest: Box::new(RangeImage::EMPTY),
            has_scan: false,
            segments: Box::new(Segments::new()),
            pieces: Box::new(Pieces::new()),
            // A wall rasterised into 5 cm cells is a staircase up to a cell off its chord, and
            // each return is off by the range noise; a corner of two walls much longer than a
            // cell is farther off.
            line_tolerance: SURFACE_STEP + NOISE_SIGMAS * noise,
            history: Box::new(History::new()),
            tracks: Tracks::new(),
        })
    }

    /// Feeds a scan with the odometry-frame robot pose it was taken at (from `state`). A scan
    /// that fails `validate()` or comes with a non-finite pose is ignored, and so is one with the
    /// latest one's stamp; one going back in time or more than 0.5 s after the latest restarts
    /// the tracks.
    pub fn offer_scan(&mut self, scan: &Scan, robot_pose: [f64; 3]) {
        if scan.validate().is_err() || !robot_pose.iter().all(|v| v.is_finite()) {
            return;
        }
        let stamp = scan.header.stamp_ns;
        let dt = match self.has_scan.then_some(&*self.latest) {
            Some(prev) if stamp == prev.stamp_ns => return,
            Some(prev) if stamp > prev.stamp_ns && stamp - prev.stamp_ns <= MAX_GAP_NS => {
                (stamp - prev.stamp_ns) as f64 * 1e-9
            }
            Some(_) => {
                self.tracks.clear();
                self.history.clear();
                0.0
            }
            None => 0.0,
        };
        let image = RangeImage::new(scan, robot_pose);
        self.segments.split(&image, self.noise, MAX_DIAMETER);
        self.pieces.split(&self.segments, self.line_tolerance);

        // Candidates: compact, whole segments within range, nearest first (ties by order).
        let mut near = [(0.0f64, 0usize); SCAN_BEAMS];
        let mut n = 0;
        for (s, seg) in self.segments.segments().iter().enumerate() {
            let c = seg.disc.centre(seg.disc.radius);
            let d = (c[0] - robot_pose[0]).hypot(c[1] - robot_pose[1]);
            if seg.len >= MIN_POINTS
                && seg.diameter <= MAX_DIAMETER
                && seg.whole
                && d <= TRACK_RANGE
            {
                near[n] = (d, s);
                n += 1;
            }
        }
        near[..n].sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let mut candidates = [Candidate {
            segment: 0,
            disc: DiscView::EMPTY,
        }; MAX_CANDIDATES];
        let n = n.min(MAX_CANDIDATES);
        for (c, &(_, s)) in candidates.iter_mut().zip(&near[..n]) {
            *c = Candidate {
                segment: s,
                disc: self.segments.segments()[s].disc,
            };
        }

        let (segments, baseline) = (&*self.segments, self.history.baseline(stamp));
        self.tracks
            .step(dt, &candidates[..n], |s, position, velocity| {
                baseline.is_some_and(|old| {
                    moved_through_free_space(&image, old, segments, s, position, velocity)
                })
            });
        self.history.offer(&image);
        *self.latest = image;
        self.has_scan = true;
    }

    /// The obstacles message at `now_ns` (header stamp `now_ns`, `seq` 0 for the publisher to
    /// set): up to 10 obstacle points around `robot_pose` from the latest scan, in the odometry
    /// frame; points of segments that belong to a tracked moving obstacle first (see the module
    /// doc), each with the track's velocity and `tracked` = 1; then, velocity 0, the nearest
    /// point of each static piece to the robot and to the positions [`LOOKAHEAD_M`] along
    /// `path_ahead` (the waypoints still ahead of the robot, in order, in `robot_pose`'s frame;
    /// empty without a plan), and the pieces' end points, all by their distance to the position
    /// they were picked for, then filler points. Empty (count 0) before any scan.
    pub fn obstacles(
        &self,
        now_ns: u64,
        robot_pose: [f64; 3],
        path_ahead: impl IntoIterator<Item = [f64; 2]>,
    ) -> Obstacles {
        let mut msg: Obstacles = bytemuck::Zeroable::zeroed();
        msg.header = Header {
            stamp_ns: now_ns,
            seq: 0,
        };
        if !self.has_scan {
            return msg;
        }
        let image = &*self.latest;
        if !(robot_pose[0].is_finite() && robot_pose[1].is_finite()) {
            return msg;
        }
        let dist = |p: &[f64; 2]| (p[0] - robot_pose[0]).hypot(p[1] - robot_pose[1]);
        let stages = lookahead_positions([robot_pose[0], robot_pose[1]], path_ahead);
        let ahead = (now_ns.saturating_sub(image.stamp_ns) as f64 * 1e-9).min(MAX_EXTRAPOLATION_S);
        let segs = &*self.segments;

        // Moving: each moving segment's nearest points, then the nearest of those overall.
        let mut is_moving = [false; SCAN_BEAMS];
        let mut moving =
            [(0.0f64, 0usize, [0.0f64; 2], [0.0f64; 2]); MAX_TRACKS * MOVING_POINTS_PER_TRACK];
        let mut n_moving = 0;
        for (order, (s, velocity)) in self.tracks.moving().enumerate() {
            let Some(seg) = segs.segments().get(s) else {
                continue;
            };
            is_moving[s] = true;
            let mut best = [(f64::INFINITY, [0.0; 2]); MOVING_POINTS_PER_TRACK];
            for p in segs.points_of(seg) {
                insert(&mut best, (dist(p), *p), |a, b| a.0 < b.0);
            }
            let v = velocity.map(|c| c.clamp(-MAX_OBSTACLE_SPEED, MAX_OBSTACLE_SPEED));
            for &(d, p) in best.iter().filter(|b| b.0.is_finite()) {
                let at = [p[0] + v[0] * ahead, p[1] + v[1] * ahead];
                moving[n_moving] = (d, order, at, v);
                n_moving += 1;
            }
        }
        moving[..n_moving].sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let mut k = 0;
        for &(_, _, position, velocity) in &moving[..n_moving] {
            if k == MAX_MOVING_SLOTS {
                break;
            }
            if in_bounds(position) {
                msg.obstacles[k] = Obstacle {
                    position,
                    velocity,
                    tracked: 1,
                    reserved: 0,
                };
                k += 1;
            }
        }

        // Static: the nearest point of each piece to the robot and to its look-ahead positions,
        // and its end points (the polygon corners a later stage would find nearest), all nearest
        // first, ties by beam. A piece's nearest point never comes after its ends.
        type Near = (f64, u16, [f64; 2]);
        const PER_PIECE: usize = 3 + LOOKAHEAD_M.len();
        let beams = segs.beams();
        let mut near: [Near; PER_PIECE * SCAN_BEAMS] =
            [(f64::INFINITY, 0, [0.0; 2]); PER_PIECE * SCAN_BEAMS];
        let mut n_near = 0;
        for piece in self.pieces.pieces() {
            if is_moving[piece.segment] {
                continue;
            }
            let last = piece.first + piece.len - 1;
            // The piece's point nearest to `at` (ties by beam), +∞ if none is in bounds.
            let nearest_to = |at: [f64; 2]| -> Near {
                let mut best: Near = (f64::INFINITY, 0, [0.0; 2]);
                let range = piece.first..=last;
                for (&p, &b) in segs.points()[range.clone()].iter().zip(&beams[range]) {
                    let item = ((p[0] - at[0]).hypot(p[1] - at[1]), b, p);
                    if in_bounds(p) && (item.0, item.1) < (best.0, best.1) {
                        best = item;
                    }
                }
                best
            };
            let best = nearest_to([robot_pose[0], robot_pose[1]]);
            if best.0.is_finite() {
                near[n_near] = best;
                n_near += 1;
            }
            for &stage in stages.iter().flatten() {
                let picked = nearest_to(stage);
                if picked.0.is_finite() && picked.1 != best.1 {
                    near[n_near] = picked;
                    n_near += 1;
                }
            }
            for i in [piece.first, last] {
                let p = segs.points()[i];
                if in_bounds(p) && beams[i] != best.1 {
                    near[n_near] = (dist(&p), beams[i], p);
                    n_near += 1;
                }
            }
        }
        let by_distance = |a: &Near, b: &Near| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1));
        near[..n_near].sort_unstable_by(by_distance);
        let first_static = k;
        let far_from_listed = |listed: &[Obstacle], p: [f64; 2], gap: f64| {
            listed
                .iter()
                .all(|o| (o.position[0] - p[0]).hypot(o.position[1] - p[1]) >= gap)
        };
        let list = |msg: &mut Obstacles, k: &mut usize, position: [f64; 2]| {
            msg.obstacles[*k] = Obstacle {
                position,
                velocity: [0.0; 2],
                tracked: 0,
                reserved: 0,
            };
            *k += 1;
        };
        for &(_, _, p) in &near[..n_near] {
            if k == MAX_OBSTACLES {
                break;
            }
            if far_from_listed(&msg.obstacles[first_static..k], p, SAME_POINT) {
                list(&mut msg, &mut k, p);
            }
        }

        // Filler: the nearest other static points, spaced from every listed one.
        if k < MAX_OBSTACLES {
            let mut n_all = 0;
            for (s, seg) in segs.segments().iter().enumerate() {
                if is_moving[s] {
                    continue;
                }
                let range = seg.first..seg.first + seg.len;
                for (&p, &b) in segs.points()[range.clone()].iter().zip(&beams[range]) {
                    if in_bounds(p) {
                        near[n_all] = (dist(&p), b, p);
                        n_all += 1;
                    }
                }
            }
            near[..n_all].sort_unstable_by(by_distance);
            for &(_, _, p) in &near[..n_all] {
                if k == MAX_OBSTACLES {
                    break;
                }
                if far_from_listed(&msg.obstacles[first_static..k], p, FILL_SPACING) {
                    list(&mut msg, &mut k, p);
                }
            }
        }
        msg.count = k as u32;
        msg
    }

    /// How many tracks are moving now (for diagnostics).
    pub fn moving_tracks(&self) -> usize {
        self.tracks.moving_count()
    }

    /// How many tracks there are (for diagnostics).
    pub fn tracks(&self) -> usize {
        self.tracks.len()
    }
}

/// Inserts `item` into the sorted `best` (unused slots hold +∞ keys at the end) if it is
/// `less` than the last, keeping it sorted; equal items keep their arrival order.
fn insert<T: Copy>(best: &mut [T], item: T, less: impl Fn(&T, &T) -> bool) {
    let Some(last) = best.len().checked_sub(1) else {
        return;
    };
    if !less(&item, &best[last]) {
        return;
    }
    let mut i = last;
    while i > 0 && less(&item, &best[i - 1]) {
        best[i] = best[i - 1];
        i -= 1;
    }
    best[i] = item;
}

/// The positions [`LOOKAHEAD_M`] along the polyline from `from` through `path`; where the path
/// ends sooner, its end stands for the first position beyond it (the robot stops there). `None`
/// for a position less than [`SAME_POINT`] from `from` (it would pick the robot's own nearest
/// points again) and past a point the message would not admit.
fn lookahead_positions(
    from: [f64; 2],
    path: impl IntoIterator<Item = [f64; 2]>,
) -> [Option<[f64; 2]>; LOOKAHEAD_M.len()] {
    let mut out = [None; LOOKAHEAD_M.len()];
    let (mut at, mut walked, mut k) = (from, 0.0, 0);
    for next in path {
        if !in_bounds(next) || k == out.len() {
            break;
        }
        let len = (next[0] - at[0]).hypot(next[1] - at[1]);
        // len > 0 here: LOOKAHEAD_M[k] > walked, or the last segment would have placed it.
        while k < out.len() && walked + len >= LOOKAHEAD_M[k] {
            let f = (LOOKAHEAD_M[k] - walked) / len;
            out[k] = Some([at[0] + f * (next[0] - at[0]), at[1] + f * (next[1] - at[1])]);
            k += 1;
        }
        walked += len;
        at = next;
    }
    if k < out.len() && walked >= SAME_POINT {
        out[k] = Some(at);
    }
    out
}

/// Whether a position is one the message admits.
fn in_bounds(p: [f64; 2]) -> bool {
    p.iter().all(|v| v.is_finite() && v.abs() <= MAX_COORD)
}

/// The free-space evidence of a track (see the module doc) at `position` with `velocity`,
/// associated with segment `s` of the `current` scan: its points in space the `old` scan saw
/// through, or the `old` scan's points where the track stood then (extrapolated back along its
/// velocity) in space the current scan sees through.
fn moved_through_free_space(
    current: &RangeImage,
    old: &RangeImage,
    segments: &Segments,
    s: usize,
    position: [f64; 2],
    velocity: [f64; 2],
) -> bool {
    let Some(seg) = segments.segments().get(s) else {
        return false;
    };
    let enough = |seen: usize, of: usize| {
        seen >= MIN_FREE_POINTS && seen as f64 >= MIN_FREE_FRACTION * of as f64
    };
    let pts = segments.points_of(seg);
    let arrived = pts.iter().filter(|p| old.sees_past(**p)).count();
    if enough(arrived, pts.len()) {
        return true;
    }
    let back = current.stamp_ns.saturating_sub(old.stamp_ns) as f64 * 1e-9;
    let then = [
        position[0] - velocity[0] * back,
        position[1] - velocity[1] * back,
    ];
    let radius = 0.5 * seg.diameter.min(MAX_DIAMETER) + BACKTRACK_SLACK;
    let (mut there, mut left) = (0, 0);
    for p in (0..old.len()).filter_map(|i| old.point(i)) {
        if (p[0] - then[0]).hypot(p[1] - then[1]) <= radius {
            there += 1;
            if current.sees_past(p) {
                left += 1;
            }
        }
    }
    enough(left, there)
}
