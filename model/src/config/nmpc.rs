//! Section `nmpc`: the camera-heading NMPC's horizon, weights, limits, solver budget, tolerances.
//!
//! Paper eqs. 5–6. The scenarios differ only in values here and in `estimation.merged`: a variant
//! is a limit, not a code path.

use std::f64::consts::PI;

use serde::{Deserialize, Serialize};

use super::validate::{
    Checked, MAX_DISTANCE, MAX_DURATION, MAX_SPEED, MAX_WEIGHT, MAX_YAW_RATE, Violation, at_least,
    count_at_least, count_at_most, less_than, non_negative_at_most, not_above, positive,
    positive_at_most, within,
};

/// Most stages the NMPC may predict: ten times the shipped 20, and 20 s at dt = 0.1 s. The QP and
/// its warm start are sized by the horizon (issue 18: 5000 stages hung `explore`, 10⁹ aborted it
/// allocating 32 GB).
pub const MAX_HORIZON: usize = 200;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NmpcConfig {
    /// Prediction horizon N, steps.
    pub horizon: usize,
    /// Prediction step Ts, s.
    pub dt: f64,

    /// Weight on vx, per (m/s)².
    pub q_vel_x: f64,
    /// Weight on vy, per (m/s)².
    pub q_vel_y: f64,
    /// Weight on the robot yaw rate ω_r, per (rad/s)².
    pub q_vel_yaw_robot: f64,
    /// Weight on the camera joint rate ω_c, per (rad/s)².
    pub q_vel_yaw_cam: f64,
    /// Weight on the x error to the goal (every stage and terminal), per m².
    pub q_x: f64,
    /// Weight on the y error to the goal, per m².
    pub q_y: f64,
    /// Weight on the camera-heading error ψ_c − ψ*, per rad².
    pub q_yaw: f64,
    /// Weight on each obstacle residual exp(obstacle_residual_scale/d²) − 1 (dimensionless).
    pub q_obs: f64,
    /// Weight on the robot yaw's error to a ramp towards the path bearing (the non-holonomic
    /// variant), per rad²; 0 disables the term.
    pub q_yaw_robot: f64,
    /// Scale in the obstacle residual exp(scale/d²) − 1, m².
    pub obstacle_residual_scale: f64,
    /// Weight on the camera joint angle γ = ψ_c − θ (wrapped), per rad²: makes the split of a
    /// heading between base yaw and joint angle unique.
    pub q_gamma: f64,

    /// |vx| bound, m/s.
    pub v_x_max: f64,
    /// |vy| bound, m/s.
    pub v_y_max: f64,
    /// Bound on the translational speed √(vx² + vy²), m/s.
    pub v_tr_max: f64,
    /// |ω_r| bound, rad/s.
    pub v_yaw_rob_max: f64,
    /// |ω_c| bound, rad/s.
    pub v_yaw_cam_max: f64,
    /// Joint rotation budget |ω_r| + |ω_c|, rad/s.
    pub v_rot_max: f64,
    /// Smallest allowed distance to each obstacle point, m.
    pub min_dist: f64,
    /// Obstacle points nearer than this are dropped from the obstacle list, m.
    pub obstacle_discard_dist: f64,
    /// Largest shift of an obstacle point towards the robot by the pose covariance radius, m.
    pub max_obstacle_inflation: f64,

    /// SQP/RTI iterations per control tick at most.
    pub max_sqp_iterations: u32,
    /// The SQP loop stops once the KKT value falls below this (dimensionless).
    pub kkt_tolerance: f64,
    /// Interior-point iterations per QP at most.
    pub qp_max_iterations: u32,
    /// Clarabel's gap and feasibility tolerances (tol_gap_abs, tol_gap_rel, tol_feas).
    pub qp_tolerance: f64,
    /// Wall-clock budget of one tick's solve, s.
    pub solve_deadline: f64,
    /// Time between two solves, s: the warm start shifts the previous plan by solve_period/dt
    /// stages.
    pub solve_period: f64,
    /// Consecutive failed solves after which the status becomes INVALID.
    pub max_consecutive_failures: u32,

    /// Waypoint reached when the robot is nearer than this, m.
    pub dist_tolerance: f64,
    /// ... and, for a must-reach-heading waypoint, |ψ_c − target| is below this, rad.
    pub angle_tolerance: f64,
    /// Period of the oscillation check, s.
    pub oscillation_timeout: f64,
    /// Less motion than this per check period counts as stuck: distance, m ...
    pub oscillation_min_distance: f64,
    /// ... and rotation, rad.
    pub oscillation_min_rotation: f64,
    /// A pose jump larger than this within one check period is a big odometry change, m.
    pub odom_jump_distance: f64,
    /// No valid solution for this long makes the status INVALID, s.
    pub invalid_timeout: f64,
    /// When INVALID, min_dist is multiplied by this (dimensionless, in (0, 1]).
    pub invalid_min_dist_scale: f64,
    /// When INVALID, q_obs is lowered by this.
    pub invalid_q_obs_decrement: f64,

    /// `near` in ψ* = (φ_t·e^(−near·d) + φ_opt·e^(−far/d)) / (e^(−near·d) + e^(−far/d)), 1/m.
    pub heading_blend_near: f64,
    /// `far` in the same blend, m.
    pub heading_blend_far: f64,
    /// How φ_opt is picked from the level-3 feature headings.
    pub feature_heading_pick: FeatureHeadingPick,
}

/// How the control node picks φ_opt from the level-3 feature headings (several when windows tie).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FeatureHeadingPick {
    /// The reference's `computeBestHead` (original-implementation.md §2.2 step 1, §8): the
    /// smallest *signed* difference h − ψ_c, both taken in [0, 2π), i.e. the lowest direction.
    Signed,
    /// The smallest wrapped absolute difference |wrap(h − ψ_c)|: the heading nearest the camera.
    Nearest,
}

impl NmpcConfig {
    pub(crate) fn validate(&self) -> Checked {
        count_at_least("horizon", self.horizon, 1)?;
        count_at_most("horizon", self.horizon, MAX_HORIZON)?;
        // From 1 ms (a stage per control tick at 1 kHz) to 1 s per stage.
        positive_at_most("dt", self.dt, 1.0)?;
        at_least("dt", self.dt, 1e-3)?;

        for (field, weight) in [
            ("q_vel_x", self.q_vel_x),
            ("q_vel_y", self.q_vel_y),
            ("q_vel_yaw_robot", self.q_vel_yaw_robot),
            ("q_vel_yaw_cam", self.q_vel_yaw_cam),
            ("q_x", self.q_x),
            ("q_y", self.q_y),
            ("q_yaw", self.q_yaw),
            ("q_obs", self.q_obs),
            ("q_yaw_robot", self.q_yaw_robot),
            ("q_gamma", self.q_gamma),
        ] {
            non_negative_at_most(field, weight, MAX_WEIGHT)?;
        }
        // exp(scale/d²) − 1: at 10 m² the residual is e^10 at 1 m already, e^4000 (inf) at 5 cm.
        positive_at_most(
            "obstacle_residual_scale",
            self.obstacle_residual_scale,
            10.0,
        )?;

        for (field, limit, max) in [
            ("v_x_max", self.v_x_max, MAX_SPEED),
            ("v_y_max", self.v_y_max, MAX_SPEED),
            ("v_tr_max", self.v_tr_max, MAX_SPEED),
            ("v_yaw_rob_max", self.v_yaw_rob_max, MAX_YAW_RATE),
            ("v_yaw_cam_max", self.v_yaw_cam_max, MAX_YAW_RATE),
            // The budget of |ω_r| + |ω_c|: both at their largest.
            ("v_rot_max", self.v_rot_max, 2.0 * MAX_YAW_RATE),
        ] {
            non_negative_at_most(field, limit, max)?;
        }
        // A zero budget would silently veto what the per-axis limits allow.
        if self.v_tr_max == 0.0 && (self.v_x_max > 0.0 || self.v_y_max > 0.0) {
            return Err(Violation::new(
                "v_tr_max",
                "must be > 0 while v_x_max or v_y_max is, got 0",
            ));
        }
        if self.v_rot_max == 0.0 && (self.v_yaw_rob_max > 0.0 || self.v_yaw_cam_max > 0.0) {
            return Err(Violation::new(
                "v_rot_max",
                "must be > 0 while v_yaw_rob_max or v_yaw_cam_max is, got 0",
            ));
        }
        // The yaw ramp is a target for the base; a base that cannot turn cannot follow it.
        if self.q_yaw_robot > 0.0 && self.v_yaw_rob_max == 0.0 {
            return Err(Violation::new(
                "q_yaw_robot",
                format!(
                    "must be 0 while v_yaw_rob_max is 0 (the base cannot turn), got {}",
                    self.q_yaw_robot
                ),
            )
            .or(
                "v_yaw_rob_max",
                format!(
                    "must be > 0 while q_yaw_robot is ({}), got 0",
                    self.q_yaw_robot
                ),
            ));
        }
        // Clearances of more than 10 m leave no room to move indoors.
        positive_at_most("min_dist", self.min_dist, 10.0)?;
        positive_at_most("obstacle_discard_dist", self.obstacle_discard_dist, 10.0)?;
        non_negative_at_most("max_obstacle_inflation", self.max_obstacle_inflation, 10.0)?;
        // Points nearer than min_dist are kept with a constraint at their current distance
        // (rt-core `obstacle_clearances`); the drop distance only removes points the robot is
        // already on, so it lies below min_dist.
        not_above(
            "obstacle_discard_dist",
            self.obstacle_discard_dist,
            "min_dist",
            self.min_dist,
        )?;

        // Iteration budgets far beyond what fits in a tick's deadline are a typo.
        count_at_least("max_sqp_iterations", self.max_sqp_iterations, 1)?;
        count_at_most("max_sqp_iterations", self.max_sqp_iterations, 100)?;
        positive_at_most("kkt_tolerance", self.kkt_tolerance, MAX_WEIGHT)?;
        count_at_least("qp_max_iterations", self.qp_max_iterations, 1)?;
        count_at_most("qp_max_iterations", self.qp_max_iterations, 1000)?;
        // Below 1e-12 the interior-point solver cannot converge in double precision.
        positive("qp_tolerance", self.qp_tolerance)?;
        at_least("qp_tolerance", self.qp_tolerance, 1e-12)?;
        not_above(
            "qp_tolerance",
            self.qp_tolerance,
            "kkt_tolerance",
            self.kkt_tolerance,
        )?;
        positive("solve_deadline", self.solve_deadline)?;
        // No QP of this size is solved in under 0.1 ms; a shorter budget fails every tick.
        at_least("solve_deadline", self.solve_deadline, 1e-4)?;
        // At most one solve per second (rt.loop_rate_hz >= 1 Hz).
        positive_at_most("solve_period", self.solve_period, 1.0)?;
        // A solve may not take longer than the time until the next one.
        not_above(
            "solve_deadline",
            self.solve_deadline,
            "solve_period",
            self.solve_period,
        )?;
        count_at_least("max_consecutive_failures", self.max_consecutive_failures, 1)?;
        // An hour of ticks at 100 Hz.
        count_at_most(
            "max_consecutive_failures",
            self.max_consecutive_failures,
            360_000,
        )?;

        // A waypoint reached from more than 10 m away was never approached.
        positive_at_most("dist_tolerance", self.dist_tolerance, 10.0)?;
        positive("angle_tolerance", self.angle_tolerance)?;
        within("angle_tolerance", self.angle_tolerance, 0.0, PI)?;
        positive_at_most(
            "oscillation_timeout",
            self.oscillation_timeout,
            MAX_DURATION,
        )?;
        non_negative_at_most(
            "oscillation_min_distance",
            self.oscillation_min_distance,
            MAX_DISTANCE,
        )?;
        // More than a full turn per check period is never "stuck".
        non_negative_at_most(
            "oscillation_min_rotation",
            self.oscillation_min_rotation,
            2.0 * PI,
        )?;
        positive_at_most("odom_jump_distance", self.odom_jump_distance, MAX_DISTANCE)?;
        // Otherwise every "not stuck" motion would also count as a jump.
        less_than(
            "oscillation_min_distance",
            self.oscillation_min_distance,
            "odom_jump_distance",
            self.odom_jump_distance,
        )?;
        positive_at_most("invalid_timeout", self.invalid_timeout, MAX_DURATION)?;
        positive("invalid_min_dist_scale", self.invalid_min_dist_scale)?;
        within(
            "invalid_min_dist_scale",
            self.invalid_min_dist_scale,
            0.0,
            1.0,
        )?;
        non_negative_at_most(
            "invalid_q_obs_decrement",
            self.invalid_q_obs_decrement,
            MAX_WEIGHT,
        )?;

        // With near·far < 745² the two weights e^(−near·d) and e^(−far/d) never both underflow
        // to 0 (which would make the blend 0/0); 100 each keeps far from that.
        positive_at_most("heading_blend_near", self.heading_blend_near, 100.0)?;
        positive_at_most("heading_blend_far", self.heading_blend_far, 100.0)
    }
}
