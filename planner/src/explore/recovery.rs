//! What the explorer does when no frontier can be reached (reference §3.1 "Recovery when there are
//! no frontiers", §3.5 "Emergency reset"): the turn in place, the random feature-rich graph node to
//! revisit, and the emergency step away from obstacles.
//!
//! The control node has no emergency mode: the reference's `general_reset` also paused RTAB-Map,
//! started a new map session, reset the robot EKF and spun the base at 0.6 rad/s for 12 s through
//! `cmd_vel`. None of that is reachable from a plan, so the emergency here is a plan too: a short
//! step away from the nearest obstacles, then the same turn in place as "Recovery 360"
//! (`recovery.emergency_spin_rate` and `emergency_spin_duration` are not used).

use std::f64::consts::TAU;

use model::grid::{Cell, CellIndex, OccupancyGrid};
use publishers::msg::plan::{PLAN_MAX_WAYPOINTS, Waypoint};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::RngCore;

use super::candidates::dist;
use super::io::RevisitCandidate;

/// Waypoints at `position` with camera headings ψ, ψ + step, …, ψ + 360° (`psi` = ψ, rad), all to
/// be reached with their heading: one full turn of the camera in `step` increments, ending where
/// it began. A `step` that does not divide the turn is shortened so that it does; steps are kept
/// to 126 (~2.9°), which leaves room in a plan for the emergency step and at most 360°. Each step is turned the shorter
/// way round, so a step above 180° turns backwards.
pub fn spin_waypoints(position: [f64; 2], psi: f64, step: f64) -> Vec<Waypoint> {
    let steps = if step.is_finite() && step > 0.0 {
        ((TAU / step) - 1e-9).ceil().max(1.0)
    } else {
        4.0
    };
    // Room for the turn's start and, in an emergency, the step before it.
    let steps = (steps as usize).min(PLAN_MAX_WAYPOINTS - 2);
    let step = TAU / steps as f64;
    (0..=steps)
        .map(|k| Waypoint {
            position,
            heading: model::angle::wrap(psi + k as f64 * step),
            must_reach_heading: 1,
            reserved: 0,
        })
        .collect()
}

/// The revisit candidates one may draw from: at least `min_words` visual words, within `radius`
/// of the robot but not nearer than `min_distance` (a node where the robot already stands triggers
/// nothing new), finite; sorted by id, then position, so that the draws do not depend on the
/// caller's order.
pub fn eligible_revisits(
    candidates: &[RevisitCandidate],
    robot: [f64; 2],
    radius: f64,
    min_distance: f64,
    min_words: u32,
) -> Vec<RevisitCandidate> {
    let mut out: Vec<RevisitCandidate> = candidates
        .iter()
        .filter(|c| {
            let finite = c.position.iter().all(|v| v.is_finite()) && c.camera_heading.is_finite();
            finite && c.words >= min_words && {
                let d = dist(c.position, robot);
                d <= radius && d >= min_distance
            }
        })
        .copied()
        .collect();
    out.sort_by(|a, b| {
        a.id.cmp(&b.id)
            .then(a.position[0].total_cmp(&b.position[0]))
            .then(a.position[1].total_cmp(&b.position[1]))
    });
    out
}

/// A uniformly drawn index below `n` (> 0): the high half of a 64 × 64-bit product, whose bias is
/// below n / 2⁶⁴, and which is portable and versioned with the RNG (DESIGN §2).
pub fn draw_index(rng: &mut ChaCha8Rng, n: usize) -> usize {
    ((u128::from(rng.next_u64()) * n as u128) >> 64) as usize
}

/// Where the emergency step goes from `robot` (m): away from the weighted centroid of the
/// occupied cells within `radius` (weight 1/d², so the nearest obstacles push hardest), as far as
/// `step` along free cells. The robot's own position when nothing occupied is near, when the
/// obstacles surround it evenly, or when the first cell that way is not free.
pub fn emergency_point(map: &OccupancyGrid, robot: [f64; 2], radius: f64, step: f64) -> [f64; 2] {
    let Some(own) = map.cell_of(robot) else {
        return robot;
    };
    let res = map.resolution();
    let k = (radius / res).ceil() as usize + 1;
    let (x0, y0) = (own.x.saturating_sub(k), own.y.saturating_sub(k));
    let (x1, y1) = (
        (own.x + k).min(map.width() - 1),
        (own.y + k).min(map.height() - 1),
    );
    let (mut sx, mut sy, mut sw) = (0.0, 0.0, 0.0);
    for y in y0..=y1 {
        for x in x0..=x1 {
            let c = CellIndex::new(x, y);
            if map.get(c) != Some(Cell::Occupied) {
                continue;
            }
            let p = map.cell_center(c);
            let d = dist(p, robot);
            if d > radius {
                continue;
            }
            let w = 1.0 / d.max(0.5 * res).powi(2);
            sx += w * p[0];
            sy += w * p[1];
            sw += w;
        }
    }
    if sw == 0.0 {
        return robot;
    }
    let (dx, dy) = (robot[0] - sx / sw, robot[1] - sy / sw);
    let norm = dx.hypot(dy);
    if norm < 1e-9 {
        return robot;
    }
    let (ux, uy) = (dx / norm, dy / norm);
    // March in half cells while the cells stay free; stop at the last free sample.
    let ds = 0.5 * res;
    let mut best = robot;
    let mut s = ds;
    while s <= step + 1e-12 {
        let p = [robot[0] + s * ux, robot[1] + s * uy];
        match map.cell_of(p) {
            Some(c) if map.get(c) == Some(Cell::Free) || c == own => best = p,
            _ => break,
        }
        s += ds;
    }
    best
}
