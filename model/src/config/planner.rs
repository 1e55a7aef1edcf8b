//! Section `planner`: the planner node's SLAM back end, occupancy mapping and iRotate exploration.

use serde::{Deserialize, Serialize};

use std::f64::consts::TAU;

use super::validate::{
    Checked, MAX_DISTANCE, MAX_DURATION, MAX_WEIGHT, MAX_YAW_RATE, above, at_least, below,
    count_at_least, count_at_most, count_within, less_than, non_negative, non_negative_at_most,
    positive, positive_at_most, probability, rate_hz, within,
};

/// Most keyframes a graph depth or memory count may span: over a day of keyframes at 1 Hz.
const MAX_GRAPH_NODES: usize = 100_000;
/// Most cells along one side of the occupancy grid: 8000² = 64 M cells.
const MAX_GRID_SIDE_CELLS: f64 = 8000.0;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlannerConfig {
    /// Rate of the exploration state machine (goal and recovery decisions), Hz.
    pub decision_rate_hz: f64,
    /// Rate of the obstacles topic to the NMPC, Hz.
    pub obstacle_rate_hz: f64,
    pub slam: Slam,
    pub grid: Grid,
    pub exploration: Exploration,
    pub recovery: Recovery,
}

/// The RTAB-Map-like SLAM back end.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Slam {
    /// Keyframe (graph node) rate at most, Hz.
    pub keyframe_rate_hz: f64,
    /// A keyframe needs the camera to have moved more than this, m ...
    pub linear_update: f64,
    /// ... or turned more than this (base or camera joint), rad.
    pub angular_update: f64,
    /// Inliers needed to accept a visual loop closure in geometric verification.
    pub min_inliers: u32,
    /// A closure whose optimised error exceeds this many σ is rejected, σ.
    pub optimize_max_error: f64,
    /// Loop closures implying a larger correction than this are rejected, m.
    pub max_loop_closure_distance: f64,
    /// Newest keyframes kept out of the loop-closure search (short-term memory), nodes.
    pub short_term_memory: usize,
    /// A place must score at least this (tf-idf cosine, 0–1) to be verified as a visual loop
    /// closure candidate.
    pub loop_score_threshold: f64,
    /// Places verified geometrically per keyframe, best scores first.
    pub loop_candidates: usize,
    /// Proximity closures are tried against keyframes within this distance of the current one, m.
    pub proximity_radius: f64,
    /// ... and at least this many graph hops behind it (the newest ones are odometry already).
    pub proximity_min_graph_depth: usize,
    /// ... and at most this many hops behind it (drift is still small there).
    pub proximity_max_graph_depth: usize,
    /// Factor on the scan matcher's covariance before it is fused or used as an edge.
    pub icp_covariance_scale: f64,
    /// Standard deviation a loop-closure position fix (`loc/fix`) claims on each axis, m.
    pub fix_sigma: f64,
}

/// The occupancy grid built from the camera's depth rays (log-odds).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Grid {
    /// Cell edge, m.
    pub cell_size: f64,
    /// Depth rays shorter than this are ignored, m.
    pub range_min: f64,
    /// Depth rays are cut at this range, m.
    pub range_max: f64,
    /// Probability that a cell hit by a ray is occupied.
    pub prob_hit: f64,
    /// Probability that a cell a ray passes through is occupied.
    pub prob_miss: f64,
    /// Lower clamp of a cell's occupancy probability.
    pub clamp_min: f64,
    /// Upper clamp of a cell's occupancy probability.
    pub clamp_max: f64,
    /// A cell is occupied above this probability, free below it.
    pub occupancy_threshold: f64,
    /// Edge of the square map, centred on the start pose, m.
    pub map_size: f64,
    /// Shortest interval between two re-assemblies of the map at optimised poses, s.
    pub reassembly_interval: f64,
}

/// iRotate's three levels: frontier paths, waypoint headings, feature headings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Exploration {
    /// A frontier cluster must have more cells than this, cells.
    pub frontier_size_threshold: u32,
    /// A frontier centroid needs this clearance from occupied cells, m.
    pub frontier_clearance: f64,
    /// Frontiers nearer to the robot than this are ignored, m.
    pub frontier_min_distance: f64,
    /// Spacing of the waypoints a path is sub-sampled into, m.
    pub waypoint_spacing: f64,
    /// Candidate paths scored per decision (the shortest ones).
    pub max_paths: usize,
    /// Decay λ of the utility weight e^(−λ·distance travelled), 1/m.
    pub utility_decay: f64,
    /// Field of view of the heading window, degrees.
    pub fov_deg: f64,
    /// Range within which cells count for a candidate view, m.
    pub camera_depth: f64,
    /// Cells nearer than this count as invisible, m.
    pub min_visible_distance: f64,
    /// A cell counts as an occluder above this occupancy probability.
    pub occupied_threshold: f64,
    /// Divide a path's utility by the sum of its waypoint weights.
    pub weighted_average: bool,
    /// Re-optimise the next 1 m waypoint's heading on the latest map before sending it (level 2).
    pub mid_optimizer: bool,
    /// Rate of the feature-based heading suggestions (level 3), Hz.
    pub feature_heading_rate_hz: f64,
    /// Features farther than this from the target waypoint are ignored for level 3, m.
    pub max_feature_distance: f64,
    /// What a visible cell is worth: `shannon` (the paper's), `number_of_cells`, `baseline`,
    /// `static_weight`, `dynamic_weight`, `dynamic_weight_obstacles`, `static_weight_obstacles`,
    /// `shannon_obstacles`.
    pub utility_kind: UtilityKindName,
    /// A frontier whose path cannot end nearer than this to it is unreachable, m.
    pub goal_tolerance: f64,
    /// The planning costmap's inflation radius, m (move_base's global costmap).
    pub inflation_radius: f64,
    /// How fast the inflation cost decays past the robot radius, 1/m.
    pub cost_scaling: f64,
    /// global_planner's cost of a free cell (`neutral_cost`).
    pub neutral_cost: f64,
    /// global_planner's multiplier of a cell's costmap cost (`cost_factor`).
    pub cost_factor: f64,
    /// Scan returns within this distance of the robot mark the planning costmap (the global
    /// costmap's laser obstacle layer), m; 0 turns the layer off.
    pub laser_layer_range: f64,
}

/// The utility kinds of the reference's `cost_function` (§3.2) by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum UtilityKindName {
    NumberOfCells,
    Baseline,
    Shannon,
    StaticWeight,
    DynamicWeight,
    DynamicWeightObstacles,
    StaticWeightObstacles,
    ShannonObstacles,
}

/// What the planner does when exploration gets stuck.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Recovery {
    /// Heading step of the in-place "Recovery 360" turn, degrees.
    pub spin_step_deg: f64,
    /// Radius around the robot searched for a graph node to revisit, m.
    pub revisit_radius: f64,
    /// A revisited node must have at least this many visual words.
    pub revisit_min_words: u32,
    /// Failed attempts (oscillating or invalid) before a new goal is chosen.
    pub max_failures: u32,
    /// Replans to the same goal before a new goal is chosen.
    pub max_replans: u32,
    /// Base yaw rate of the emergency turn while a new map session starts, rad/s.
    pub emergency_spin_rate: f64,
    /// Duration of the emergency turn, s.
    pub emergency_spin_duration: f64,
    /// Goals whose path planning failed before the emergency behaviour, goals.
    pub max_failed_plans: u32,
    /// Random draws of a feature-rich graph node to revisit before giving up.
    pub revisit_draws: u32,
}

impl PlannerConfig {
    pub(crate) fn validate(&self) -> Checked {
        rate_hz("decision_rate_hz", self.decision_rate_hz)?;
        rate_hz("obstacle_rate_hz", self.obstacle_rate_hz)?;
        self.slam.validate().map_err(|v| v.under("slam"))?;
        self.grid.validate().map_err(|v| v.under("grid"))?;
        self.exploration
            .validate()
            .map_err(|v| v.under("exploration"))?;
        self.recovery.validate().map_err(|v| v.under("recovery"))
    }
}

impl Slam {
    fn validate(&self) -> Checked {
        rate_hz("keyframe_rate_hz", self.keyframe_rate_hz)?;
        positive_at_most("linear_update", self.linear_update, MAX_DISTANCE)?;
        // A keyframe at least every full turn.
        positive_at_most("angular_update", self.angular_update, TAU)?;
        // Fewer than 3 correspondences cannot determine a relative pose at all; no camera frame
        // holds 10 000 verified features.
        count_within("min_inliers", self.min_inliers, 3, 10_000)?;
        positive_at_most("optimize_max_error", self.optimize_max_error, 1000.0)?;
        positive_at_most(
            "max_loop_closure_distance",
            self.max_loop_closure_distance,
            MAX_DISTANCE,
        )?;
        count_at_most("short_term_memory", self.short_term_memory, MAX_GRAPH_NODES)?;
        within("loop_score_threshold", self.loop_score_threshold, 0.0, 1.0)?;
        // Each candidate is verified geometrically within the keyframe's budget.
        count_within("loop_candidates", self.loop_candidates, 1, 100)?;
        positive_at_most("proximity_radius", self.proximity_radius, MAX_DISTANCE)?;
        count_at_least(
            "proximity_min_graph_depth",
            self.proximity_min_graph_depth,
            1,
        )?;
        count_at_most(
            "proximity_max_graph_depth",
            self.proximity_max_graph_depth,
            MAX_GRAPH_NODES,
        )?;
        less_than(
            "proximity_min_graph_depth",
            self.proximity_min_graph_depth,
            "proximity_max_graph_depth",
            self.proximity_max_graph_depth,
        )?;
        count_at_least("icp_covariance_scale", self.icp_covariance_scale, 1.0)?;
        non_negative_at_most(
            "icp_covariance_scale",
            self.icp_covariance_scale,
            MAX_WEIGHT,
        )?;
        positive_at_most("fix_sigma", self.fix_sigma, MAX_DISTANCE)
    }
}

impl Grid {
    fn validate(&self) -> Checked {
        // From 1 cm to 1 m cells: finer is beyond any depth sensor, coarser maps no door.
        positive_at_most("cell_size", self.cell_size, 1.0)?;
        at_least("cell_size", self.cell_size, 0.01)?;
        non_negative("range_min", self.range_min)?;
        // range_max is at most sensors.camera.depth_max (a rule across sections), itself bounded.
        positive_at_most("range_max", self.range_max, MAX_DISTANCE)?;
        less_than("range_min", self.range_min, "range_max", self.range_max)?;
        probability("prob_hit", self.prob_hit)?;
        probability("prob_miss", self.prob_miss)?;
        // A hit must raise the log-odds and a miss lower them, or the map never converges.
        below("prob_miss", self.prob_miss, 0.5)?;
        above("prob_hit", self.prob_hit, 0.5)?;
        probability("clamp_min", self.clamp_min)?;
        probability("clamp_max", self.clamp_max)?;
        probability("occupancy_threshold", self.occupancy_threshold)?;
        // Outside the clamps a cell could never be classified one way.
        less_than(
            "clamp_min",
            self.clamp_min,
            "occupancy_threshold",
            self.occupancy_threshold,
        )?;
        less_than(
            "occupancy_threshold",
            self.occupancy_threshold,
            "clamp_max",
            self.clamp_max,
        )?;
        // At least ten cells, and no more than a 200 m square of at most 8000² = 64 M cells (200 m
        // at 2.5 cm); the grid and its costmaps are allocated at this size.
        within(
            "map_size",
            self.map_size,
            10.0 * self.cell_size,
            200.0_f64.min(MAX_GRID_SIDE_CELLS * self.cell_size),
        )?;
        non_negative_at_most(
            "reassembly_interval",
            self.reassembly_interval,
            MAX_DURATION,
        )
    }
}

impl Exploration {
    fn validate(&self) -> Checked {
        // A cluster is at most the whole grid (64 M cells).
        count_at_most(
            "frontier_size_threshold",
            self.frontier_size_threshold,
            64_000_000,
        )?;
        // The clearance is checked over a square of (2·clearance/cell + 1)² cells per centroid.
        non_negative_at_most("frontier_clearance", self.frontier_clearance, 10.0)?;
        non_negative_at_most(
            "frontier_min_distance",
            self.frontier_min_distance,
            MAX_DISTANCE,
        )?;
        // Paths are sub-sampled into length/spacing waypoints: below 1 cm, a long path would
        // allocate millions of them.
        positive_at_most("waypoint_spacing", self.waypoint_spacing, 100.0)?;
        at_least("waypoint_spacing", self.waypoint_spacing, 0.01)?;
        // Each candidate path is planned and scored within one decision.
        count_within("max_paths", self.max_paths, 1, 100)?;
        non_negative_at_most("utility_decay", self.utility_decay, 100.0)?;
        positive("fov_deg", self.fov_deg)?;
        within("fov_deg", self.fov_deg, 0.0, 360.0)?;
        // camera_depth is at most sensors.camera.depth_max (a rule across sections).
        positive_at_most("camera_depth", self.camera_depth, MAX_DISTANCE)?;
        non_negative("min_visible_distance", self.min_visible_distance)?;
        less_than(
            "min_visible_distance",
            self.min_visible_distance,
            "camera_depth",
            self.camera_depth,
        )?;
        probability("occupied_threshold", self.occupied_threshold)?;
        rate_hz("feature_heading_rate_hz", self.feature_heading_rate_hz)?;
        positive_at_most(
            "max_feature_distance",
            self.max_feature_distance,
            MAX_DISTANCE,
        )?;
        non_negative_at_most("goal_tolerance", self.goal_tolerance, MAX_DISTANCE)?;
        // Up to a 10 m radius: a wider inflation is meaningless indoors and costs time per map.
        within("inflation_radius", self.inflation_radius, 0.0, 10.0)?;
        non_negative("cost_scaling", self.cost_scaling)?;
        within("cost_scaling", self.cost_scaling, 0.0, 100.0)?;
        positive("neutral_cost", self.neutral_cost)?;
        within("neutral_cost", self.neutral_cost, 0.0, 252.0)?;
        non_negative("cost_factor", self.cost_factor)?;
        within("cost_factor", self.cost_factor, 0.0, 100.0)?;
        within("laser_layer_range", self.laser_layer_range, 0.0, 50.0)
    }
}

impl Recovery {
    fn validate(&self) -> Checked {
        positive("spin_step_deg", self.spin_step_deg)?;
        within("spin_step_deg", self.spin_step_deg, 0.0, 360.0)?;
        positive_at_most("revisit_radius", self.revisit_radius, MAX_DISTANCE)?;
        // No keyframe holds a million visual words.
        count_at_most("revisit_min_words", self.revisit_min_words, 1_000_000)?;
        // Attempt counts beyond a thousand never end a stuck exploration.
        count_within("max_failures", self.max_failures, 1, 1000)?;
        count_at_most("max_replans", self.max_replans, 1000)?;
        positive_at_most(
            "emergency_spin_rate",
            self.emergency_spin_rate,
            MAX_YAW_RATE,
        )?;
        non_negative_at_most(
            "emergency_spin_duration",
            self.emergency_spin_duration,
            MAX_DURATION,
        )?;
        count_within("max_failed_plans", self.max_failed_plans, 1, 1000)?;
        // Each draw is a graph search; a day of keyframes is the most there is to draw from.
        count_within("revisit_draws", self.revisit_draws, 1, 100_000)
    }
}
