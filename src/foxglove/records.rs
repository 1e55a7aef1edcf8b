//! swivel's own records for the channels Foxglove has no well-known schema for (motor
//! set-points, the follower's status, the level-3 headings, a node's counters): plain structs
//! whose protobuf schema and encoding the SDK derives (`foxglove::Encode`), so Foxglove's plots
//! and raw-message panels read them like any other channel.
//!
//! The SDK names each schema `<lowercase name>.<Name>` (e.g. `motorcommand.MotorCommand`).

use foxglove::messages::Timestamp;

/// `cmd/motors`: motor set-points (paper eq. 5), the three wheel rates and the camera-joint rate.
#[derive(Debug, Clone, PartialEq, foxglove::Encode)]
pub struct MotorCommand {
    /// The control tick.
    pub timestamp: Timestamp,
    /// The publisher's message counter.
    pub seq: u64,
    /// Wheel angular rates, rad/s, wheel i at i·2π/3.
    pub wheel_rates: Vec<f64>,
    /// Camera-joint rate relative to the base, rad/s.
    pub joint_rate: f64,
}

/// `control/status`: the control node at one tick.
#[derive(Debug, Clone, PartialEq, foxglove::Encode)]
pub struct ControlStatus {
    pub timestamp: Timestamp,
    pub seq: u64,
    /// Id of the plan being followed (0 = none).
    pub plan_id: u64,
    /// Index of the current waypoint in that plan.
    pub waypoint_index: u32,
    /// The plan follower's state, wire value.
    pub state: u32,
    /// OPERATING, RECEIVED, REACHED, OSCILLATING, INVALID or WAITING.
    pub state_name: String,
    /// SQP iterations the NMPC took this tick.
    pub solver_iterations: u32,
    /// Consecutive failed or late solves.
    pub consecutive_failures: u32,
    /// KKT residual of the last solve.
    pub kkt: f64,
    /// Distance to the current waypoint, m.
    pub distance_to_waypoint: f64,
}

/// `headings`: the best world camera headings from the features seen (iRotate level 3).
#[derive(Debug, Clone, PartialEq, foxglove::Encode)]
pub struct Headings {
    pub timestamp: Timestamp,
    pub seq: u64,
    /// World camera headings, rad, wrapped.
    pub headings: Vec<f64>,
    /// Feature count in each heading's window.
    pub scores: Vec<f64>,
}

/// `diagnostics`: one node's cumulative counters since it started.
#[derive(Debug, Clone, PartialEq, foxglove::Encode)]
pub struct Diagnostics {
    pub timestamp: Timestamp,
    pub seq: u64,
    /// sim, control or planner.
    pub node: String,
    /// Messages received on all subscriptions.
    pub received: u64,
    /// Messages rejected by validation.
    pub rejected: u64,
    /// Messages lost to overflow before they were read.
    pub dropped: u64,
    /// Measurements rejected by Mahalanobis gating.
    pub gated: u64,
    /// Ticks that finished after the next release.
    pub deadline_misses: u64,
    /// Failed or late solves.
    pub solver_failures: u64,
    /// Ticks on which a motor-critical input was stale.
    pub stale_inputs: u64,
    /// Restarts of the node's process.
    pub restarts: u64,
    /// Control ticks on which the safety layer scaled the translation down.
    pub safety_scaled: u64,
    /// Control ticks on which the safety layer stopped the translation.
    pub safety_stopped: u64,
    /// Commands counted by the smoothness counters (one per control tick).
    pub command_ticks: u64,
    /// Ticks on which some control's Δu reversed the previous one's, both above 10 % of its range.
    pub command_reversals: u64,
    /// Σ over ticks and the four body controls of |Δu| / range, dimensionless.
    pub command_variation: f64,
}
