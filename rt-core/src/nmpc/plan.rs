//! The NMPC's plan (predicted states x₀..x_N and controls u₀..u_{N−1}): the SQP linearisation
//! point, the warm start of the next solve after shifting it in time, and the fallback.
//!
//! Shifting follows the plan in time rather than by whole stages: a solve every `solve_period`
//! moves it by σ = solve_period/dt stages (σ = 1 is nmpc-notes §2.3's one-stage shift; the
//! reference did not shift at all, reusing the old plan at 50 Hz). With the 100 Hz loop and 0.1 s
//! stages, a one-stage shift per solve would run the warm start ten times too fast. Controls are
//! piecewise constant, so the shifted stage k gets the old plan's average over its interval,
//! (1 − f)·u_j + f·u_{j+1}; states are interpolated linearly between knots. Past the end, the last
//! control is held and the state integrated. A convex combination of feasible controls is feasible,
//! so a shifted plan stays within the limits.

use super::dynamics::{NU, NX, Vec4, rk4};
use super::limits::Limits;
use super::residuals::unwrap_near;

/// A trajectory over the horizon, with preallocated scratch for shifting.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct Plan {
    x: Vec<[f64; NX]>,
    u: Vec<[f64; NU]>,
    /// Extension of the states past x_N while shifting.
    tail: Vec<[f64; NX]>,
    valid: bool,
    /// Stages shifted since the plan was last solved; the plan is used up at N.
    stale: f64,
}

fn lerp<const D: usize>(a: &[f64; D], b: &[f64; D], f: f64) -> [f64; D] {
    if f == 0.0 {
        return *a;
    }
    let mut out = [0.0; D];
    for i in 0..D {
        out[i] = (1.0 - f) * a[i] + f * b[i];
    }
    out
}

impl Plan {
    /// An empty (invalid) plan of `horizon` stages.
    pub fn new(horizon: usize) -> Self {
        Plan {
            x: vec![[0.0; NX]; horizon + 1],
            u: vec![[0.0; NU]; horizon],
            tail: vec![[0.0; NX]; horizon + 2],
            valid: false,
            stale: 0.0,
        }
    }

    /// Whether `other` has this plan's horizon (so that it can stand in for it).
    pub fn same_shape(&self, other: &Plan) -> bool {
        self.x.len() == other.x.len()
            && self.u.len() == other.u.len()
            && self.tail.len() == other.tail.len()
    }

    /// Whether the plan holds a usable trajectory.
    pub fn is_valid(&self) -> bool {
        self.valid
    }

    /// Forgets the trajectory.
    pub fn invalidate(&mut self) {
        self.valid = false;
    }

    /// Marks the trajectory as freshly solved.
    pub fn mark_solved(&mut self) {
        self.valid = true;
        self.stale = 0.0;
    }

    /// States x₀..x_N.
    pub fn states(&self) -> &[[f64; NX]] {
        &self.x
    }
    /// Controls u₀..u_{N−1}.
    pub fn controls(&self) -> &[[f64; NU]] {
        &self.u
    }
    /// Mutable states (the SQP step).
    pub fn states_mut(&mut self) -> &mut [[f64; NX]] {
        &mut self.x
    }
    /// Mutable controls (the SQP step).
    pub fn controls_mut(&mut self) -> &mut [[f64; NU]] {
        &mut self.u
    }

    /// Cold start (reference §2.2: all stages at x₀): u = 0 and every state x₀, which is an exact
    /// rollout, so the QP starts without gaps.
    pub fn cold_start(&mut self, x0: [f64; NX]) {
        self.x.fill(x0);
        self.u.fill([0.0; NU]);
    }

    /// Copies `other`'s trajectory and status without allocating.
    pub fn copy_from(&mut self, other: &Plan) {
        self.x.copy_from_slice(&other.x);
        self.u.copy_from_slice(&other.u);
        self.valid = other.valid;
        self.stale = other.stale;
    }

    /// Moves the plan `stages` (> 0) stages of length `dt` forward in time; invalidates it once
    /// N stages have passed since it was solved.
    pub fn shift(&mut self, stages: f64, dt: f64) {
        if !self.valid {
            return;
        }
        let n = self.u.len();
        self.stale += stages;
        if self.stale >= n as f64 || self.stale.is_nan() {
            self.valid = false;
            return;
        }
        // States at knots past N, holding the last control: tail[m] = x at knot N + m.
        let extra = (stages.ceil() as usize + 1).min(self.tail.len() - 1);
        self.tail[0] = self.x[n];
        let u_last = Vec4::from(self.u[n - 1]);
        for m in 1..=extra {
            let next = rk4(&Vec4::from(self.tail[m - 1]), &u_last, dt);
            self.tail[m] = next.into();
        }
        let whole = stages.floor();
        let f = stages - whole;
        let whole = whole as usize;
        // Reads are at knots ≥ k, so the forward in-place update never reads a written entry.
        for k in 0..=n {
            let j = k + whole;
            let at = |i: usize, x: &[[f64; NX]], tail: &[[f64; NX]]| {
                if i <= n { x[i] } else { tail[i - n] }
            };
            let a = at(j, &self.x, &self.tail);
            let b = if f == 0.0 {
                a
            } else {
                at(j + 1, &self.x, &self.tail)
            };
            self.x[k] = lerp(&a, &b, f);
        }
        for k in 0..n {
            let j = k + whole;
            let a = self.u[j.min(n - 1)];
            let b = self.u[(j + 1).min(n - 1)];
            self.u[k] = lerp(&a, &b, f);
        }
    }

    /// The measured state with θ and ψ_c moved to the 2π branch of the plan's x₀, so that the
    /// states stay continuous across solves whatever branch the estimator reports.
    pub fn unwrap_measurement(&self, x0: [f64; NX]) -> [f64; NX] {
        if !self.valid {
            return x0;
        }
        let near = self.x[0];
        [
            x0[0],
            x0[1],
            unwrap_near(x0[2], near[2]),
            unwrap_near(x0[3], near[3]),
        ]
    }

    /// Clamps every control into the limits, so the next linearisation point is feasible.
    pub fn clamp_controls(&mut self, limits: &Limits) {
        for u in &mut self.u {
            *u = limits.clamp(*u);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ramp_plan(n: usize) -> Plan {
        let mut p = Plan::new(n);
        for k in 0..=n {
            p.x[k] = [k as f64, 0.0, 0.0, 0.0];
        }
        for k in 0..n {
            p.u[k] = [10.0, k as f64, 0.0, 0.0];
        }
        p.mark_solved();
        p
    }

    #[test]
    fn one_stage_shift_is_the_classic_shift() {
        let mut p = ramp_plan(4);
        p.shift(1.0, 0.1);
        assert_eq!(p.x[0], [1.0, 0.0, 0.0, 0.0]);
        assert_eq!(p.x[3], [4.0, 0.0, 0.0, 0.0]);
        // Past the end: x_N integrated one step with u_{N−1} (10 m/s forward for 0.1 s).
        assert!((p.x[4][0] - 5.0).abs() < 1e-12);
        assert_eq!(p.u[0][1], 1.0);
        assert_eq!(p.u[3][1], 3.0);
    }

    #[test]
    fn fractional_shift_interpolates_and_the_plan_expires() {
        let mut p = ramp_plan(4);
        p.shift(0.25, 0.1);
        assert!((p.x[0][0] - 0.25).abs() < 1e-15);
        assert!((p.u[0][1] - 0.25).abs() < 1e-15);
        assert!((p.u[3][1] - 3.0).abs() < 1e-15);
        for _ in 0..14 {
            p.shift(0.25, 0.1);
            assert!(p.is_valid());
        }
        p.shift(0.25, 0.1);
        assert!(!p.is_valid());
    }
}
