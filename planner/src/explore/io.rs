//! What the exploration state machine takes in at a step and hands out: the caller's view of
//! [`Explorer`](super::Explorer).

use publishers::msg::control::ControlStatus;
use publishers::msg::plan::Waypoint;

use crate::mapping::LogOddsGrid;

/// A graph node the planner may revisit when there is nothing left to explore (reference §3.1
/// `revisit_goal`: a feature-rich node, to trigger loop closures).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RevisitCandidate {
    pub id: u32,
    /// m, map frame.
    pub position: [f64; 2],
    /// The camera's world heading when the node was made, rad: where to look on arrival.
    pub camera_heading: f64,
    /// Visual words of the node.
    pub words: u32,
}

/// One step's inputs.
#[derive(Debug, Clone, Copy)]
pub struct ExplorerInputs<'a> {
    pub now_ns: u64,
    /// The occupancy grid in the map frame; it must be fresh when
    /// [`Explorer::wants_map`](super::Explorer::wants_map) said so, and is not read otherwise.
    pub grid: &'a LogOddsGrid,
    /// Base pose [x, y, θ] in the map frame, m and rad.
    pub robot: [f64; 3],
    /// Camera world heading in the map frame, rad.
    pub camera_heading: f64,
    /// The latest control status, if a new one arrived since the last step.
    pub status: Option<&'a ControlStatus>,
    /// Feature-rich graph nodes (the caller fills it; may be empty). Their order does not matter.
    pub revisit: &'a [RevisitCandidate],
    /// The latest scan's returns in the map frame, m (may be empty): the costmap's laser layer.
    pub laser: &'a [[f64; 2]],
}

/// Why a plan goes out.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlanReason {
    /// A path to a new frontier (level 1).
    NewGoal,
    /// The rest of the plan with a 1 m waypoint's heading re-optimised on the latest map (level 2).
    Level2Heading,
    /// A new path to the same goal after a failure (reference §3.5 `replan_goal`).
    Replan,
    /// The turn in place when no frontier is reachable (reference §3.1 "Recovery 360").
    Recovery360,
    /// A path to a feature-rich graph node (reference §3.1 `revisit_goal`).
    Revisit,
    /// A step away from nearby obstacles and a turn in place (reference §3.5 `general_reset`).
    Emergency,
    /// The rest of the plan from the waypoint after the one the robot oscillated near (§3.5).
    Skip,
    /// The same remaining plan again: the control node reported nothing on the last one for
    /// [`STATUS_TIMEOUT_NS`](super::settings::STATUS_TIMEOUT_NS).
    Resend,
}

impl PlanReason {
    /// A short name for logs (`plans.csv`).
    pub fn as_str(self) -> &'static str {
        match self {
            Self::NewGoal => "new_goal",
            Self::Level2Heading => "level2_heading",
            Self::Replan => "replan",
            Self::Recovery360 => "recovery_360",
            Self::Revisit => "revisit",
            Self::Emergency => "emergency",
            Self::Skip => "skip",
            Self::Resend => "resend",
        }
    }
}

/// A plan in the map frame; the caller converts it to the odometry frame and assigns the id and
/// stamp, then reports the id with [`Explorer::plan_sent`](super::Explorer::plan_sent).
#[derive(Debug, Clone, PartialEq)]
pub struct PlanRequest {
    /// At most `PLAN_MAX_WAYPOINTS`; the last one has `must_reach_heading` = 1.
    pub waypoints: Vec<Waypoint>,
    /// What the plan is for: the frontier goal, the revisited node, or the turn's position, m.
    pub goal: [f64; 2],
    pub reason: PlanReason,
}

/// Why exploration ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Finished {
    /// No frontier could be reached after the turn in place and every revisit draw.
    NoReachableFrontier,
}

impl Finished {
    /// A short name for reports.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::NoReachableFrontier => "no reachable frontier",
        }
    }
}

/// One step's outputs.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ExplorerOutput {
    pub plan: Option<PlanRequest>,
    /// Set on every step from the one exploration ended on; no plan goes out after it.
    pub finished: Option<Finished>,
}

/// Cumulative counts since the explorer was made.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct ExplorerCounters {
    /// Frontier goals chosen (plans with reason `NewGoal`).
    pub goals: u64,
    /// Plans handed out, of any reason.
    pub plans: u64,
    /// Plans with reason `Replan`.
    pub replans: u64,
    /// OSCILLATING/INVALID episodes reported for the current plan.
    pub failures: u64,
    /// Turns in place (`Recovery360`).
    pub recoveries: u64,
    /// Plans to a revisited node.
    pub revisits: u64,
    /// Emergency plans.
    pub emergencies: u64,
    /// Level-2 headings sent.
    pub level2: u64,
    /// Plans with reason `Skip`.
    pub skips: u64,
    /// Plans sent again after the status timeout.
    pub resends: u64,
    /// Frontiers or goals for which no path was found.
    pub failed_plans: u64,
}
