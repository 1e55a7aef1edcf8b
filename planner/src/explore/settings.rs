//! The exploration state machine's parameters: the `[planner]`, `[planner.exploration]` and
//! `[planner.recovery]` settings it uses, checked once, and the reference's fixed values that the
//! configuration does not carry.

use model::config::Config;

use super::error::{ExploreError, check};
use super::path::PathParams;
use crate::mapping::costmap::{CostmapParams, MAX_INFLATED};
use crate::utility::{UtilityKind, UtilityParams};

/// Frontiers within this distance of the previous plan's end are skipped, m (reference §3.1 "FSM
/// filtering", step 1) ...
pub const LAST_END_RADIUS: f64 = 0.5;
/// ... and within this one when the last goal failed (`filter_last`), m (same step).
pub const LAST_END_RADIUS_STRICT: f64 = 1.0;
/// Paths ending nearer than this to the robot are dropped, m (reference §3.1 step 4).
pub const MIN_END_DISTANCE: f64 = 0.3;
/// A path whose end lies within this distance of a shorter path's end is dropped, m (reference
/// §3.1 step 4).
pub const END_SEPARATION: f64 = 1.0;
/// Frontier goals inside this box (half-width, m) around the robot are dropped by the frontier
/// search itself (reference §3.1 "Frontiers", step 7; `FrontierParams` default).
pub const FRONTIER_ROBOT_BOX: f64 = 0.8;
/// An oscillating robot this close to its waypoint skips to the next one, m (reference §3.5
/// "oscillating within 0.5 m of the waypoint").
pub const SKIP_DISTANCE: f64 = 0.5;
/// Shortest time between two plans, and between two planning attempts after a failed one, ns: the
/// route mode's once a second (`route_mode::REPLAN_MIN_INTERVAL_NS`), which keeps a failing robot
/// from flooding the control node with restarts.
pub const MIN_PLAN_INTERVAL_NS: u64 = 1_000_000_000;
/// A plan the control node has not reported on for this long is sent again, ns. Our choice (the
/// reference's FSM waited on a topic it could not lose): a dropped plan message, or a control
/// node restarted without it, would otherwise leave the robot waiting for ever.
pub const STATUS_TIMEOUT_NS: u64 = 5_000_000_000;
/// The emergency waypoint moves away from occupied cells within this distance of the robot, m.
/// Our choice: the reference's "emergency" waypoint (§3.5 step 1) is not specified beyond "away
/// from obstacles"; 1 m covers the NMPC's obstacle horizon around a 0.22 m robot.
pub const EMERGENCY_RADIUS: f64 = 1.0;
/// ... by at most this much, m (one waypoint spacing of the reference).
pub const EMERGENCY_STEP: f64 = 0.5;
/// Seed of the revisit draws when the caller gives none ([`Explorer::new`](super::Explorer::new)).
pub const DEFAULT_SEED: u64 = 0x1_0747e;

/// Everything the explorer reads from the configuration, in SI units and nanoseconds.
#[derive(Debug, Clone, PartialEq)]
pub struct ExplorerSettings {
    pub decision_period_ns: u64,
    pub frontier_min_cells: usize,
    /// m; turned into cells at each decision from the grid's resolution.
    pub frontier_clearance: f64,
    pub frontier_min_distance: f64,
    pub waypoint_spacing: f64,
    pub max_paths: usize,
    pub goal_tolerance: f64,
    pub mid_optimizer: bool,
    /// A level-2 heading must differ from the planned one by more than this to be sent, rad: the
    /// control node's `nmpc.angle_tolerance`, below which it would not tell the two apart.
    pub level2_min_change: f64,
    pub utility: UtilityParams,
    pub costmap: CostmapParams,
    /// How the costmap's costs lengthen a path (global_planner's neutral cost and cost factor).
    pub path: PathParams,
    /// Scan returns within this distance of the robot mark the costmap (laser layer), m.
    pub laser_layer_range: f64,
    pub spin_step: f64,
    pub revisit_radius: f64,
    pub revisit_min_words: u32,
    pub revisit_draws: u32,
    pub max_failures: u32,
    pub max_replans: u32,
    pub max_failed_plans: u32,
}

impl ExplorerSettings {
    /// From a configuration, checking what the explorer relies on (a hand-built `Config` is not
    /// necessarily validated).
    pub fn from_config(config: &Config) -> Result<Self, ExploreError> {
        let p = &config.planner;
        let e = &p.exploration;
        let r = &p.recovery;
        let positive = |name, v: f64| check(name, "finite and > 0", v, v.is_finite() && v > 0.0);
        let non_negative =
            |name, v: f64| check(name, "finite and ≥ 0", v, v.is_finite() && v >= 0.0);
        positive("decision_rate_hz", p.decision_rate_hz)?;
        non_negative("frontier_clearance", e.frontier_clearance)?;
        non_negative("frontier_min_distance", e.frontier_min_distance)?;
        positive("waypoint_spacing", e.waypoint_spacing)?;
        check("max_paths", "≥ 1", e.max_paths as f64, e.max_paths >= 1)?;
        non_negative("goal_tolerance", e.goal_tolerance)?;
        non_negative("nmpc.angle_tolerance", config.nmpc.angle_tolerance)?;
        check(
            "spin_step_deg",
            "in (0, 360]",
            r.spin_step_deg,
            r.spin_step_deg > 0.0 && r.spin_step_deg <= 360.0,
        )?;
        non_negative("revisit_radius", r.revisit_radius)?;
        positive("robot.footprint_radius", config.robot.footprint_radius)?;
        let period = (1.0e9 / p.decision_rate_hz).round();
        let costmap = CostmapParams {
            // The footprint the costmap inscribes is the robot's (0.22 m, as the reference's
            // `robot_radius`); inflation and scaling are the global costmap's (reference §3.1).
            robot_radius: config.robot.footprint_radius,
            inflation_radius: e.inflation_radius,
            cost_scaling: e.cost_scaling,
        };
        check(
            "robot.footprint_radius",
            "≤ exploration.inflation_radius",
            costmap.robot_radius,
            costmap.robot_radius <= costmap.inflation_radius,
        )?;
        non_negative("laser_layer_range", e.laser_layer_range)?;
        positive("neutral_cost", e.neutral_cost)?;
        non_negative("cost_factor", e.cost_factor)?;
        // global_planner's step cost (neutral + factor · c) / neutral = 1 + weight · c / 252.
        let path = PathParams {
            cost_weight: e.cost_factor * f64::from(MAX_INFLATED) / e.neutral_cost,
        };
        Ok(Self {
            decision_period_ns: if period >= 1.0 { period as u64 } else { 1 },
            frontier_min_cells: e.frontier_size_threshold as usize,
            frontier_clearance: e.frontier_clearance,
            frontier_min_distance: e.frontier_min_distance,
            waypoint_spacing: e.waypoint_spacing,
            max_paths: e.max_paths,
            goal_tolerance: e.goal_tolerance,
            mid_optimizer: e.mid_optimizer,
            level2_min_change: config.nmpc.angle_tolerance,
            utility: UtilityParams {
                bins: 360,
                range: e.camera_depth,
                min_dist: e.min_visible_distance,
                lambda: e.utility_decay,
                fov: e.fov_deg.to_radians(),
                kind: UtilityKind::from(e.utility_kind),
                weighted_avg: e.weighted_average,
                obstacle_thresh: e.occupied_threshold,
            },
            costmap,
            path,
            laser_layer_range: e.laser_layer_range,
            spin_step: r.spin_step_deg.to_radians(),
            revisit_radius: r.revisit_radius,
            revisit_min_words: r.revisit_min_words,
            revisit_draws: r.revisit_draws,
            max_failures: r.max_failures,
            max_replans: r.max_replans,
            max_failed_plans: r.max_failed_plans,
        })
    }
}
