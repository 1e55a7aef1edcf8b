//! The jumps position fixes make in the control node's estimate frame, so that obstacle points
//! given in the frame before a fix can be moved into the frame after it.
//!
//! Why (issue 16, docs/motion.md): a `loc/fix` moves the robot EKF's position by a jump (5–60 cm
//! on the small house), but the obstacle points the node holds, and those the planner still
//! sends from scans posed before the fix, are in the frame before it. Measured against the truth
//! on the small house (a, seed 1, 430 s; `examples/obstacle_trace.rs`): the nearest point the
//! NMPC saw lay a median 1.4 cm off the true wall, but p90 10 cm within 0.1 s after a fix, and
//! 8 cm from the robot where the true gap was 24 cm. The robot then came into contact.
//!
//! Each `state` carries the count of fixes taken ([`State::fixes`]); the planner stamps its
//! `obstacles` with the count of the state whose frame the points are in; the node moves them by
//! the jumps since. A fix moves the frame rigidly: p ↦ x₊ + R(θ₊ − θ₋)(p − x₋), with x₋, x₊ the
//! robot poses just before and after it.
//!
//! [`State::fixes`]: publishers::msg::state::State

use publishers::msg::plan::Obstacles;
use serde::{Deserialize, Serialize};

/// Jumps kept: fixes come at most every 0.1 s and an obstacles message is at most about 0.2 s
/// old, so 8 leave ample margin; a message older than that is refused.
pub const KEPT_JUMPS: usize = 8;

/// The robot pose [x, y, θ] just before and just after one fix.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Jump {
    pub before: [f64; 3],
    pub after: [f64; 3],
}

impl Jump {
    /// `p` (a position in the frame before) in the frame after.
    pub fn position(&self, p: [f64; 2]) -> [f64; 2] {
        let [dx, dy] = [p[0] - self.before[0], p[1] - self.before[1]];
        let [x, y] = self.rotate([dx, dy]);
        [self.after[0] + x, self.after[1] + y]
    }

    /// A velocity in the frame before, in the frame after.
    pub fn rotate(&self, v: [f64; 2]) -> [f64; 2] {
        let (s, c) = (self.after[2] - self.before[2]).sin_cos();
        [c * v[0] - s * v[1], s * v[0] + c * v[1]]
    }
}

/// The fixes taken so far and the last [`KEPT_JUMPS`] of their jumps.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct FixFrames {
    count: u32,
    jumps: [Jump; KEPT_JUMPS],
}

impl FixFrames {
    /// Fixes taken so far, wrapping (the frame's name, as [`State::fixes`] carries it).
    ///
    /// [`State::fixes`]: publishers::msg::state::State
    pub fn count(&self) -> u32 {
        self.count
    }

    /// A fix moved the robot from `before` to `after`: the frame is now the next one.
    pub fn record(&mut self, before: [f64; 3], after: [f64; 3]) {
        self.jumps[self.count as usize % KEPT_JUMPS] = Jump { before, after };
        self.count = self.count.wrapping_add(1);
    }

    /// Moves `msg`'s points from the frame it names into the current one and names that. False,
    /// leaving `msg` as it was, if its frame is newer than the current one or older than the
    /// jumps kept.
    pub fn carry(&self, msg: &mut Obstacles) -> bool {
        let behind = self.count.wrapping_sub(msg.fixes);
        if behind as usize > KEPT_JUMPS {
            return false;
        }
        for k in 0..behind {
            let jump = &self.jumps[msg.fixes.wrapping_add(k) as usize % KEPT_JUMPS];
            let n = msg.count as usize;
            for o in msg.obstacles.iter_mut().take(n) {
                o.position = jump.position(o.position);
                o.velocity = jump.rotate(o.velocity);
            }
        }
        msg.fixes = self.count;
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use bytemuck::Zeroable;

    fn message(fixes: u32, points: &[[f64; 2]]) -> Obstacles {
        let mut m = Obstacles::zeroed();
        m.fixes = fixes;
        m.count = points.len() as u32;
        for (o, p) in m.obstacles.iter_mut().zip(points) {
            o.position = *p;
            o.velocity = [1.0, 0.0];
        }
        m
    }

    #[test]
    fn a_point_keeps_its_place_relative_to_the_robot_through_each_jump() {
        let mut frames = FixFrames::default();
        // The robot at (1, 0) facing +x sees a point 0.3 m ahead; a fix moves it to (1.2, 0.1)
        // and turns it by 0.1 rad; a second one moves it back by 0.05 m in y.
        frames.record([1.0, 0.0, 0.0], [1.2, 0.1, 0.1]);
        frames.record([1.25, 0.1, 0.1], [1.25, 0.05, 0.1]);
        let mut m = message(0, &[[1.3, 0.0]]);
        assert!(frames.carry(&mut m));
        assert_eq!(m.fixes, 2);
        let (s, c) = 0.1f64.sin_cos();
        let after_first = [1.2 + 0.3 * c, 0.1 + 0.3 * s];
        let expected = [after_first[0], after_first[1] - 0.05];
        let p = m.obstacles[0].position;
        assert!((p[0] - expected[0]).abs() < 1e-12 && (p[1] - expected[1]).abs() < 1e-12);
        // The velocity turned with the frame.
        let v = m.obstacles[0].velocity;
        assert!((v[0] - c).abs() < 1e-12 && (v[1] - s).abs() < 1e-12);
        // Points past `count` are left alone.
        assert_eq!(m.obstacles[1].position, [0.0, 0.0]);
    }

    #[test]
    fn a_message_in_the_current_frame_is_unchanged_and_a_too_old_or_future_one_refused() {
        let mut frames = FixFrames::default();
        for k in 0..(KEPT_JUMPS as u32 + 1) {
            frames.record([k as f64, 0.0, 0.0], [k as f64 + 0.5, 0.0, 0.0]);
        }
        let current = message(frames.count(), &[[2.0, 3.0]]);
        let mut m = current;
        assert!(frames.carry(&mut m));
        assert_eq!(m, current);
        // Eight jumps behind is the oldest carried; nine is refused, as is one from the future.
        let mut oldest = message(1, &[[2.0, 3.0]]);
        assert!(frames.carry(&mut oldest));
        for fixes in [0, frames.count() + 1] {
            let before = message(fixes, &[[2.0, 3.0]]);
            let mut m = before;
            assert!(!frames.carry(&mut m));
            assert_eq!(m, before);
        }
    }
}
