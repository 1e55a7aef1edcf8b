//! The nonlinear pieces of the least-squares cost and the obstacle constraint: angle wrapping, the
//! obstacle residual exp(s/d²) − 1, the distance d and their gradients, and the robot-yaw ramp of
//! the non-holonomic variant (reference §2.1–§2.2).

use std::f64::consts::{PI, TAU};

/// Added under the square root of every obstacle distance, m² (reference §2.1: keeps d and its
/// gradient smooth when a prediction passes through an obstacle point).
pub const DISTANCE_EPS: f64 = 1e-5;

/// `a` moved by a multiple of 2π into (−π, π]. Only residuals are wrapped; states stay unwrapped
/// so that the dynamics and their linearisation are smooth (nmpc-notes §3.4).
pub fn wrap(a: f64) -> f64 {
    let r = a.rem_euclid(TAU);
    if r > PI { r - TAU } else { r }
}

/// `a` moved by a multiple of 2π to the branch nearest `near`.
pub fn unwrap_near(a: f64, near: f64) -> f64 {
    near + wrap(a - near)
}

/// Distance to one obstacle point and its gradient with respect to the robot position.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Distance {
    /// d = √(Δx² + Δy² + ε), m.
    pub d: f64,
    /// ∂d/∂(p_x, p_y).
    pub grad: [f64; 2],
}

/// d and ∂d/∂p for the robot at `p` and an obstacle point at `o`.
pub fn distance(p: [f64; 2], o: [f64; 2]) -> Distance {
    let (dx, dy) = (p[0] - o[0], p[1] - o[1]);
    let d = (dx * dx + dy * dy + DISTANCE_EPS).sqrt();
    Distance {
        d,
        grad: [dx / d, dy / d],
    }
}

/// The obstacle constraint's left side at stage position `p` and its gradient: the distance
/// d(p, o) for a point the robot at `p0` (x₀) is outside of, or, for a point it is already inside
/// (`inside`), the signed distance n₀·(p − o) to the line through `o` facing `p0`, with
/// n₀ = (p0 − o)/|p0 − o|. The constraint is value ≥ that point's min_dist either way.
///
/// Why the half-plane (issue 16, docs/motion.md): a robot working along a flat wall of sampled
/// points, with a point abeam at its clearance c, may still reach c − s²/2c from the wall at a
/// stage s further along under d ≥ c. Every solve measures "now" again, so those stages ratchet
/// the robot in; the small house had 16 contacts in 5 of 128 trials that way. The half-plane
/// forbids any approach along n₀ at every stage, and x₀ itself satisfies it (n₀·(p0 − o) = d₀).
///
/// A departure from the reference, whose only obstacle constraint is d_i ≥ min_dist at every
/// stage (`original-implementation.md` §2.2, "Constraints"); measured both ways in
/// docs/motion.md (the 8-trial sweeps: 16 contacts in 5 of 128 trials without, 1 in 1 with).
pub fn obstacle_constraint(p: [f64; 2], p0: [f64; 2], o: [f64; 2], inside: bool) -> Distance {
    if inside {
        let n0 = distance(p0, o).grad;
        Distance {
            d: n0[0] * (p[0] - o[0]) + n0[1] * (p[1] - o[1]),
            grad: n0,
        }
    } else {
        distance(p, o)
    }
}

/// Largest exponent s/d² the obstacle residual is evaluated at. exp(s/d²) overflows as a
/// prediction passes through an obstacle point (d² → ε gives exp(10⁴)); the constraint d ≥ min_dist
/// keeps solutions out of there, but a linearisation point can lie inside. e²⁰ ≈ 5·10⁸.
pub const RESIDUAL_MAX_EXPONENT: f64 = 20.0;

/// The obstacle residual r = exp(s/d²) − 1 and ∂r/∂(p_x, p_y), from a [`Distance`].
///
/// Below `d_floor` (the caller passes min_dist, a region the constraint forbids) and below
/// √(s/[`RESIDUAL_MAX_EXPONENT`]) the residual and its slope are those at the floor, still pointing
/// away from the obstacle: the cost changes only where no solution may be, and stays finite.
pub fn obstacle_residual(dist: &Distance, scale: f64, d_floor: f64) -> (f64, [f64; 2]) {
    let d = dist
        .d
        .max(d_floor)
        .max((scale / RESIDUAL_MAX_EXPONENT).sqrt());
    let inv_d2 = 1.0 / (d * d);
    let e = (scale * inv_d2).exp();
    // ∂r/∂d = e · (−2 s / d³).
    let dr_dd = -2.0 * scale * e * inv_d2 / d;
    (e - 1.0, [dr_dd * dist.grad[0], dr_dd * dist.grad[1]])
}

/// Reference for the robot yaw at stages 1..=N of the non-holonomic variant (reference §2.2): a
/// ramp ψ_r(k) = θ₀ + k·Δ/N from the current yaw to the bearing β of the goal, Δ = wrap(β − θ₀), or
/// to β + π when that is nearer (driving backwards is allowed). `out[k]` is the reference of stage
/// k; `out[0]` = θ₀. Written on θ₀'s branch, so the residual needs no wrapping but is wrapped anyway.
pub fn yaw_ramp(position: [f64; 2], theta0: f64, goal: [f64; 2], out: &mut [f64]) {
    let n = out.len().saturating_sub(1);
    // atan2(0, 0) = 0: at the goal the bearing is arbitrary but deterministic.
    let bearing = (goal[1] - position[1]).atan2(goal[0] - position[0]);
    let forward = wrap(bearing - theta0);
    let backward = wrap(bearing + PI - theta0);
    let delta = if backward.abs() < forward.abs() {
        backward
    } else {
        forward
    };
    for (k, r) in out.iter_mut().enumerate() {
        *r = theta0 + delta * k as f64 / n.max(1) as f64;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrap_lands_in_the_half_open_interval() {
        assert_eq!(wrap(PI), PI);
        assert_eq!(wrap(-PI), PI);
        assert!((wrap(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-15);
        assert!((wrap(100.0) - (100.0 - 32.0 * PI)).abs() < 1e-12);
        assert_eq!(wrap(0.25), 0.25);
        assert!((unwrap_near(0.1, 4.0 * PI) - (4.0 * PI + 0.1)).abs() < 1e-12);
    }

    #[test]
    fn obstacle_gradient_matches_finite_differences() {
        let (p, o, s) = ([0.3, -0.2], [0.5, 0.1], 0.1);
        let (r, g) = obstacle_residual(&distance(p, o), s, 0.22);
        let h = 1e-6;
        for i in 0..2 {
            let (mut pp, mut pm) = (p, p);
            pp[i] += h;
            pm[i] -= h;
            let fd = (obstacle_residual(&distance(pp, o), s, 0.22).0
                - obstacle_residual(&distance(pm, o), s, 0.22).0)
                / (2.0 * h);
            assert!(
                (fd - g[i]).abs() < 1e-6 * (1.0 + fd.abs()),
                "{i}: {fd} vs {}",
                g[i]
            );
        }
        assert!(r > 0.0);
    }

    #[test]
    fn ramp_prefers_driving_backwards_when_that_turns_less() {
        let mut out = [0.0; 5];
        // Goal straight behind: the reversed bearing needs no turn at all.
        yaw_ramp([0.0, 0.0], 0.0, [-1.0, 0.0], &mut out);
        assert!(out.iter().all(|r| r.abs() < 1e-12), "{out:?}");
        // Goal ahead and to the left: turn forwards.
        yaw_ramp([0.0, 0.0], 0.0, [1.0, 1.0], &mut out);
        assert!((out[4] - PI / 4.0).abs() < 1e-12 && (out[2] - PI / 8.0).abs() < 1e-12);
        // Goal behind and to the left: reverse, turning right.
        yaw_ramp([0.0, 0.0], 0.0, [-1.0, 1.0], &mut out);
        assert!((out[4] + PI / 4.0).abs() < 1e-12, "{out:?}");
        // On another branch the ramp stays on θ₀'s branch.
        yaw_ramp([0.0, 0.0], 10.0 * PI, [1.0, 1.0], &mut out);
        assert!((out[4] - (10.0 * PI + PI / 4.0)).abs() < 1e-9);
    }
}
