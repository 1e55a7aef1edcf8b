//! The QP's values at one linearisation point: the Gauss-Newton model of the NMPC's least-squares
//! cost and its constraints around a plan, written in place into preallocated buffers.
//!
//! Cost ½ Σ_k Σ w·r² (reference §2.1, with ACADO's ½ of the Gauss-Newton QP), residuals r per stage:
//! - controls u_k, k = 0..N−1: [v_x, v_y, ω_r, ω_c] with the velocity weights;
//! - states x_k, k = 1..N (x₀ is the measurement): p_x − g_x, p_y − g_y (q_x, q_y);
//!   wrap(ψ_c − ψ*) (q_yaw); wrap(ψ_c − θ) (q_gamma); wrap(θ − ramp_k) (q_yaw_robot, if > 0);
//! - obstacles at k = 1..N−1 (the reference's terminal cost has none): exp(s/d²) − 1 (q_obs).
//!
//! P = JᵀWJ and q = JᵀW·r at the plan, so the QP's minimiser is the Gauss-Newton step Δz. All
//! Jacobians are constant except the obstacles', so only the position blocks of P change. Both are
//! stored times [`COST_SCALE`].

use super::dynamics::{NU, NX, Vec4, rk4_step};
use super::layout::{Layout, ROTATION_SIGNS, STATE_HESSIAN_ENTRIES};
use super::plan::Plan;
use super::residuals::{distance, obstacle_constraint, obstacle_residual, wrap};
use super::settings::{MAX_OBSTACLES, NmpcSettings};
use super::sqp::ObstaclePoint;

/// The QP's cost is the NMPC's times this: a fixed preconditioning in place of Clarabel's
/// equilibration (which is off, see `QpOptions::equilibrate`). The weights are O(100) and the
/// constraint rows O(1); measured in a 10-obstacle closed loop at 100 Hz (2400 solves), 0.1 gives
/// 8.3 interior-point iterations per QP on average and at most 64 per solve, against 9.7 and 105
/// unscaled and 10.8 and 71 with Clarabel's equilibration. It scales the minimiser by nothing, and
/// the multipliers by exactly this.
pub const COST_SCALE: f64 = 0.1;

/// What the plan is steered towards in one solve.
#[derive(Clone, Copy, Debug)]
pub struct Targets<'a> {
    /// Goal position, every stage and the terminal one.
    pub goal: [f64; 2],
    /// Camera world-heading reference ψ*, any branch (the residual is wrapped).
    pub heading: f64,
    /// Robot-yaw reference per stage 0..=N (used when the yaw-robot weight is > 0).
    pub yaw_ramp: &'a [f64],
    /// Obstacle points (≤ [`MAX_OBSTACLES`]) at the time of x₀; moving ones are predicted.
    pub obstacles: &'a [ObstaclePoint],
    /// Smallest allowed distance to each of `obstacles`, m (same length; see
    /// [`obstacle_clearances`](super::sqp::obstacle_clearances)).
    pub min_dists: &'a [f64],
    /// The min_dist in force (the settings', relaxed after an infeasible solve). A point whose
    /// `min_dists` entry is below it is one the robot is already inside; its rows at stages
    /// 1..=`half_plane_stages` are the half-plane of [`obstacle_constraint`].
    pub min_dist: f64,
    /// The stages whose rows for points the robot is inside are half-planes: all (N) first, 1 in
    /// the solve's retry after that QP was infeasible (see `sqp`).
    pub half_plane_stages: usize,
    /// Obstacle residual weight.
    pub q_obs: f64,
}

impl Targets<'_> {
    /// Whether obstacle `o`'s row at stage `k` is the half-plane of [`obstacle_constraint`]
    /// (the robot is inside that point's min_dist, and `k` is one of the half-plane stages)
    /// rather than the distance. The QP's rows and the merit that judges its step agree on it.
    pub fn half_plane_at(&self, k: usize, o: usize) -> bool {
        k <= self.half_plane_stages && self.min_dists[o] < self.min_dist
    }
}

/// P (upper-triangle values), q, A (values) and b of one QP, in the layout's patterns.
#[derive(Clone, Debug, PartialEq)]
pub struct QpData {
    pub p: Vec<f64>,
    pub q: Vec<f64>,
    pub a: Vec<f64>,
    pub b: Vec<f64>,
}

impl QpData {
    /// Buffers for `layout`, with A's constant entries written.
    pub fn new(layout: &Layout) -> Self {
        let mut data = QpData {
            p: vec![0.0; layout.p_nnz()],
            q: vec![0.0; layout.n()],
            a: vec![0.0; layout.a_nnz()],
            b: vec![0.0; layout.m()],
        };
        layout.write_constants(&mut data.a);
        data
    }

    /// Whether every value is finite (a NaN anywhere would make Clarabel fail obscurely).
    pub fn is_finite(&self) -> bool {
        [&self.p, &self.q, &self.a, &self.b]
            .iter()
            .all(|v| v.iter().all(|x| x.is_finite()))
    }

    /// Linearises around `plan` (whose x₀ is the measurement) and overwrites every variable value.
    pub fn fill(
        &mut self,
        layout: &Layout,
        settings: &NmpcSettings,
        plan: &Plan,
        targets: &Targets,
    ) {
        let n = layout.horizon();
        let dt = settings.dt();
        let w = settings.weights();
        let lim = layout.limits();
        let (x, u) = (plan.states(), plan.controls());
        let x0 = [x[0][0], x[0][1]];

        for k in 0..n {
            let step = rk4_step(&Vec4::from(x[k]), &Vec4::from(u[k]), dt);
            layout.write_dynamics(&mut self.a, k, &step);
            for i in 0..NX {
                // The gap: where the plan's next knot misses this interval's end.
                self.b[layout.dynamics_row(k, i)] = step.x_next[i] - x[k + 1][i];
            }
            layout.write_control_hessian(&mut self.p, k, &w.velocity);
            let uk = u[k];
            for j in 0..NU {
                self.q[layout.u_col(k, j)] = w.velocity[j] * uk[j];
                if lim.fixed[j] {
                    self.b[layout.fixed_row(k, j)] = -uk[j];
                } else if lim.box_rows[j] {
                    let r = layout.box_row(k, j);
                    self.b[r] = lim.bound[j] - uk[j];
                    self.b[r + 1] = lim.bound[j] + uk[j];
                }
            }
            if lim.rotation_rows {
                for (r, &(sr, sc)) in ROTATION_SIGNS.iter().enumerate() {
                    self.b[layout.rotation_row(k, r)] = lim.v_rot - sr * uk[2] - sc * uk[3];
                }
            }
            if lim.speed_cone {
                let r = layout.cone_row(k);
                self.b[r] = lim.v_tr;
                self.b[r + 1] = uk[0];
                self.b[r + 2] = uk[1];
            }
        }

        let scale = settings.obstacle_residual_scale();
        for k in 1..=n {
            let xk = x[k];
            // Upper triangle of the state block, see STATE_HESSIAN_ENTRIES.
            let mut h = [0.0; STATE_HESSIAN_ENTRIES];
            let mut g = [0.0; NX];
            h[0] += w.position[0];
            g[0] += w.position[0] * (xk[0] - targets.goal[0]);
            h[2] += w.position[1];
            g[1] += w.position[1] * (xk[1] - targets.goal[1]);
            let e = wrap(xk[3] - targets.heading);
            h[5] += w.heading;
            g[3] += w.heading * e;
            // γ = ψ_c − θ: J = [0, 0, −1, 1].
            let e = wrap(xk[3] - xk[2]);
            h[3] += w.gamma;
            h[4] -= w.gamma;
            h[5] += w.gamma;
            g[2] -= w.gamma * e;
            g[3] += w.gamma * e;
            if w.yaw_robot > 0.0 {
                let e = wrap(xk[2] - targets.yaw_ramp[k]);
                h[3] += w.yaw_robot;
                g[2] += w.yaw_robot * e;
            }

            let t = k as f64 * dt;
            for o in 0..MAX_OBSTACLES {
                let row = layout.obstacle_row(k, o);
                let Some(ob) = targets.obstacles.get(o) else {
                    // Absent: 0·z ≤ 1, trivially satisfied, and no cost.
                    layout.write_obstacle_row(&mut self.a, k, o, [0.0, 0.0]);
                    self.b[row] = 1.0;
                    continue;
                };
                let at = [
                    ob.position[0] + ob.velocity[0] * t,
                    ob.position[1] + ob.velocity[1] * t,
                ];
                let dist = distance([xk[0], xk[1]], at);
                // c(p̄) + ∇c·Δp ≥ min_dist (this obstacle's), c the distance or the half-plane.
                let min_dist = targets.min_dists[o];
                let c = obstacle_constraint([xk[0], xk[1]], x0, at, targets.half_plane_at(k, o));
                layout.write_obstacle_row(&mut self.a, k, o, c.grad);
                self.b[row] = c.d - min_dist;
                if k < n && targets.q_obs > 0.0 {
                    let (r, jr) = obstacle_residual(&dist, scale, min_dist);
                    let q = targets.q_obs;
                    h[0] += q * jr[0] * jr[0];
                    h[1] += q * jr[0] * jr[1];
                    h[2] += q * jr[1] * jr[1];
                    g[0] += q * r * jr[0];
                    g[1] += q * r * jr[1];
                }
            }
            layout.write_state_hessian(&mut self.p, k, &h);
            for i in 0..NX {
                self.q[layout.x_col(k, i)] = g[i];
            }
        }
        for v in self.p.iter_mut().chain(self.q.iter_mut()) {
            *v *= COST_SCALE;
        }
    }
}

/// The SQP's merit at `plan` (whose x₀ is the measurement): the NMPC's cost ½ Σ w·r² with the
/// residuals [`QpData::fill`] linearises, plus `penalty` times the ℓ1 norm of what the plan breaks
/// that the QP holds as constraints: the multiple-shooting gaps ‖x_{k+1} − F(x_k, u_k)‖₁ and the
/// obstacle distances below min_dist. The controls are always within their limits (the plan is
/// clamped), so they add nothing. With `penalty` above every multiplier this is an exact penalty
/// function, and the Gauss-Newton step is a descent direction for it (see `sqp`'s line search).
pub fn merit(settings: &NmpcSettings, plan: &Plan, targets: &Targets, penalty: f64) -> f64 {
    let n = plan.controls().len();
    let dt = settings.dt();
    let w = settings.weights();
    let (x, u) = (plan.states(), plan.controls());
    let x0 = [x[0][0], x[0][1]];
    let mut cost = 0.0;
    let mut broken = 0.0;
    for k in 0..n {
        for j in 0..NU {
            cost += w.velocity[j] * u[k][j] * u[k][j];
        }
        let next = super::dynamics::rk4(&Vec4::from(x[k]), &Vec4::from(u[k]), dt);
        for i in 0..NX {
            broken += (next[i] - x[k + 1][i]).abs();
        }
    }
    let scale = settings.obstacle_residual_scale();
    for (k, xk) in x.iter().enumerate().take(n + 1).skip(1) {
        let (ex, ey) = (xk[0] - targets.goal[0], xk[1] - targets.goal[1]);
        cost += w.position[0] * ex * ex + w.position[1] * ey * ey;
        let e = wrap(xk[3] - targets.heading);
        cost += w.heading * e * e;
        let e = wrap(xk[3] - xk[2]);
        cost += w.gamma * e * e;
        if w.yaw_robot > 0.0 {
            let e = wrap(xk[2] - targets.yaw_ramp[k]);
            cost += w.yaw_robot * e * e;
        }
        let t = k as f64 * dt;
        for (o, (ob, &min_dist)) in targets
            .obstacles
            .iter()
            .zip(targets.min_dists)
            .take(MAX_OBSTACLES)
            .enumerate()
        {
            let at = [
                ob.position[0] + ob.velocity[0] * t,
                ob.position[1] + ob.velocity[1] * t,
            ];
            let dist = distance([xk[0], xk[1]], at);
            let c = obstacle_constraint([xk[0], xk[1]], x0, at, targets.half_plane_at(k, o));
            broken += (min_dist - c.d).max(0.0);
            if k < n && targets.q_obs > 0.0 {
                let (r, _) = obstacle_residual(&dist, scale, min_dist);
                cost += targets.q_obs * r * r;
            }
        }
    }
    0.5 * cost + penalty * broken
}
