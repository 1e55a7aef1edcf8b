//! Validated NMPC settings built from the `nmpc` config section, and the errors of setting up an
//! NMPC.
//!
//! `NmpcConfig` is a plain struct that callers and tests can fill by hand, so everything the NMPC
//! relies on is checked again here rather than trusted from the config loader.

use model::config::NmpcConfig;
use thiserror::Error;

use super::limits::Limits;

/// Obstacle points the QP has rows for (reference §2.1: the 10 nearest). Fewer given = the rest
/// inactive; the pattern is the same either way.
pub const MAX_OBSTACLES: usize = 10;

/// Why an NMPC could not be set up.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum NmpcError {
    /// A setting is out of range; `field` is the `nmpc` config key.
    #[error("nmpc.{field} {reason}")]
    InvalidSetting { field: &'static str, reason: String },
    /// Clarabel rejected the QP at construction.
    #[error("the QP solver could not be set up: {0}")]
    SolverSetup(String),
}

/// Least-squares weights of the cost ½Σ w·r² (reference §2.1, per squared residual unit).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Weights {
    /// On v_x, v_y, ω_r, ω_c.
    pub velocity: [f64; 4],
    /// On the x and y errors to the goal (every stage and the terminal one).
    pub position: [f64; 2],
    /// On the wrapped camera-heading error ψ_c − ψ*.
    pub heading: f64,
    /// On the wrapped joint angle γ = ψ_c − θ.
    pub gamma: f64,
    /// On the robot-yaw error to the bearing ramp; 0 = no ramp.
    pub yaw_robot: f64,
}

/// How the QP solver is run; fixed per NMPC.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QpOptions {
    /// Interior-point iterations per QP at most (config `qp_max_iterations`).
    pub max_iterations: u32,
    /// Clarabel's Ruiz equilibration; off by default. Clarabel computes it once, in `new`, from the
    /// QP it is built with and applies it to every later QP (nmpc-notes §2.1); the NMPC builds from
    /// a representative QP so that it stays sensible when on. Off, with the fixed
    /// [`COST_SCALE`](super::problem::COST_SCALE) instead, takes fewer iterations (measured: 7
    /// instead of 10 per QP at rest among 10 obstacles, 8.3 instead of 10.8 on average in a closed
    /// loop), and an updated solver computes exactly what a freshly built one does.
    pub equilibrate: bool,
    /// Iterative-refinement steps per KKT solve at most; 0 (the default) = off. Measured on this
    /// QP: the same iteration counts and closed-loop results, 40 % less time per iteration
    /// (nmpc-notes §2.4 found the same); Clarabel's termination tests bound the result's accuracy
    /// either way.
    pub refinement_steps: u32,
    /// Clarabel's gap and feasibility tolerances (tol_gap_abs, tol_gap_rel, tol_feas); Clarabel's
    /// default 1e-8.
    pub tolerance: f64,
}

/// Everything an [`Nmpc`](super::Nmpc) needs, validated.
#[derive(Clone, Debug, PartialEq)]
pub struct NmpcSettings {
    horizon: usize,
    dt: f64,
    solve_period: f64,
    weights: Weights,
    q_obs: f64,
    obstacle_residual_scale: f64,
    limits: Limits,
    min_dist: f64,
    max_sqp_iterations: u32,
    kkt_tolerance: f64,
    solve_deadline: f64,
    qp: QpOptions,
}

fn invalid(field: &'static str, reason: impl Into<String>) -> NmpcError {
    NmpcError::InvalidSetting {
        field,
        reason: reason.into(),
    }
}

fn finite(field: &'static str, v: f64) -> Result<f64, NmpcError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(invalid(field, format!("must be finite, got {v}")))
    }
}

fn non_negative(field: &'static str, v: f64) -> Result<f64, NmpcError> {
    if finite(field, v)? >= 0.0 {
        Ok(v)
    } else {
        Err(invalid(field, format!("must be >= 0, got {v}")))
    }
}

fn positive(field: &'static str, v: f64) -> Result<f64, NmpcError> {
    if finite(field, v)? > 0.0 {
        Ok(v)
    } else {
        Err(invalid(field, format!("must be > 0, got {v}")))
    }
}

impl NmpcSettings {
    /// Settings from the `nmpc` section, checked: finite, non-negative weights and limits, positive
    /// horizon, steps, tolerances and counts, and the cross-key rules the QP depends on (a speed or
    /// rotation budget of 0 while a control could move; a yaw ramp for a base that cannot turn).
    pub fn from_config(c: &NmpcConfig) -> Result<Self, NmpcError> {
        if c.horizon == 0 {
            return Err(invalid("horizon", "must be >= 1, got 0"));
        }
        let dt = positive("dt", c.dt)?;
        let weights = Weights {
            velocity: [
                non_negative("q_vel_x", c.q_vel_x)?,
                non_negative("q_vel_y", c.q_vel_y)?,
                non_negative("q_vel_yaw_robot", c.q_vel_yaw_robot)?,
                non_negative("q_vel_yaw_cam", c.q_vel_yaw_cam)?,
            ],
            position: [non_negative("q_x", c.q_x)?, non_negative("q_y", c.q_y)?],
            heading: non_negative("q_yaw", c.q_yaw)?,
            gamma: non_negative("q_gamma", c.q_gamma)?,
            yaw_robot: non_negative("q_yaw_robot", c.q_yaw_robot)?,
        };
        let max = [
            non_negative("v_x_max", c.v_x_max)?,
            non_negative("v_y_max", c.v_y_max)?,
            non_negative("v_yaw_rob_max", c.v_yaw_rob_max)?,
            non_negative("v_yaw_cam_max", c.v_yaw_cam_max)?,
        ];
        let v_tr = non_negative("v_tr_max", c.v_tr_max)?;
        let v_rot = non_negative("v_rot_max", c.v_rot_max)?;
        // A zero budget with a free control would be a cone or rows pinned at their apex.
        if v_tr == 0.0 && (max[0] > 0.0 || max[1] > 0.0) {
            return Err(invalid(
                "v_tr_max",
                "must be > 0 while v_x_max or v_y_max is",
            ));
        }
        if v_rot == 0.0 && (max[2] > 0.0 || max[3] > 0.0) {
            return Err(invalid(
                "v_rot_max",
                "must be > 0 while v_yaw_rob_max or v_yaw_cam_max is",
            ));
        }
        if weights.yaw_robot > 0.0 && max[2] == 0.0 {
            return Err(invalid(
                "q_yaw_robot",
                "must be 0 while v_yaw_rob_max is 0 (the base cannot turn)",
            ));
        }
        if c.max_sqp_iterations == 0 {
            return Err(invalid("max_sqp_iterations", "must be >= 1, got 0"));
        }
        if c.qp_max_iterations == 0 {
            return Err(invalid("qp_max_iterations", "must be >= 1, got 0"));
        }
        Ok(NmpcSettings {
            horizon: c.horizon,
            dt,
            solve_period: positive("solve_period", c.solve_period)?,
            weights,
            q_obs: non_negative("q_obs", c.q_obs)?,
            obstacle_residual_scale: positive(
                "obstacle_residual_scale",
                c.obstacle_residual_scale,
            )?,
            limits: Limits::new(max, v_tr, v_rot),
            min_dist: positive("min_dist", c.min_dist)?,
            max_sqp_iterations: c.max_sqp_iterations,
            kkt_tolerance: positive("kkt_tolerance", c.kkt_tolerance)?,
            solve_deadline: positive("solve_deadline", c.solve_deadline)?,
            qp: QpOptions {
                max_iterations: c.qp_max_iterations,
                equilibrate: false,
                refinement_steps: 0,
                tolerance: positive("qp_tolerance", c.qp_tolerance)?,
            },
        })
    }

    /// The same settings with Clarabel's equilibration switched on or off.
    pub fn with_equilibration(mut self, on: bool) -> Self {
        self.qp.equilibrate = on;
        self
    }

    /// The same settings with other QP solver options.
    pub fn with_qp_options(mut self, qp: QpOptions) -> Self {
        self.qp = qp;
        self
    }

    /// Prediction horizon N, stages.
    pub fn horizon(&self) -> usize {
        self.horizon
    }
    /// Prediction step, s.
    pub fn dt(&self) -> f64 {
        self.dt
    }
    /// Time between two solves, s (the warm start's shift).
    pub fn solve_period(&self) -> f64 {
        self.solve_period
    }
    /// The least-squares weights.
    pub fn weights(&self) -> &Weights {
        &self.weights
    }
    /// The configured obstacle weight (the caller passes the current one in each input).
    pub fn q_obs(&self) -> f64 {
        self.q_obs
    }
    /// s in the obstacle residual exp(s/d²) − 1, m².
    pub fn obstacle_residual_scale(&self) -> f64 {
        self.obstacle_residual_scale
    }
    /// The control limits and their QP encoding.
    pub fn limits(&self) -> &Limits {
        &self.limits
    }
    /// The configured minimum obstacle distance, m (the caller passes the current one).
    pub fn min_dist(&self) -> f64 {
        self.min_dist
    }
    /// SQP iterations per solve at most.
    pub fn max_sqp_iterations(&self) -> u32 {
        self.max_sqp_iterations
    }
    /// The SQP loop stops once the KKT value is below this.
    pub fn kkt_tolerance(&self) -> f64 {
        self.kkt_tolerance
    }
    /// The configured wall-clock budget per solve, s, for the caller's [`WallDeadline`](super::WallDeadline).
    pub fn solve_deadline(&self) -> f64 {
        self.solve_deadline
    }
    /// How the QP solver runs.
    pub fn qp(&self) -> &QpOptions {
        &self.qp
    }
}

#[cfg(test)]
mod tests {
    use model::config::{Config, Scenario};

    use super::*;

    #[test]
    fn every_scenario_gives_valid_settings() {
        for scenario in Scenario::ALL {
            let config = Config::default_for(scenario);
            let s = NmpcSettings::from_config(&config.nmpc).unwrap();
            assert_eq!(s.horizon(), 20);
            let l = s.limits();
            match scenario {
                Scenario::A | Scenario::ANc => assert_eq!(l.fixed, [false, false, false, true]),
                Scenario::Oc | Scenario::OcNc => assert_eq!(l.fixed, [false, false, true, false]),
                Scenario::Y0 | Scenario::Y0Nc => {
                    assert_eq!(l.fixed, [false, true, false, false]);
                    assert_eq!(s.weights().yaw_robot, 50.0);
                }
                Scenario::Hh | Scenario::HhNc => {
                    assert_eq!(l.fixed, [false; 4]);
                    assert!(l.rotation_rows && l.speed_cone);
                }
            }
        }
    }

    #[test]
    fn bad_values_name_their_key() {
        let base = Config::default().nmpc;
        let mut c = base.clone();
        c.q_x = f64::NAN;
        let e = NmpcSettings::from_config(&c).unwrap_err();
        assert_eq!(e.to_string(), "nmpc.q_x must be finite, got NaN");
        let mut c = base.clone();
        c.v_rot_max = 0.0;
        assert!(matches!(
            NmpcSettings::from_config(&c),
            Err(NmpcError::InvalidSetting {
                field: "v_rot_max",
                ..
            })
        ));
        let mut c = base.clone();
        c.horizon = 0;
        assert!(NmpcSettings::from_config(&c).is_err());
        let mut c = base;
        c.v_yaw_rob_max = 0.0;
        c.q_yaw_robot = 1.0;
        assert!(matches!(
            NmpcSettings::from_config(&c),
            Err(NmpcError::InvalidSetting {
                field: "q_yaw_robot",
                ..
            })
        ));
    }
}
