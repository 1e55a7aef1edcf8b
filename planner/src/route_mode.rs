//! The planner's route mode: a pure node that hands the control node a fixed [`Route`].
//!
//! Each [`RoutePlanner::step`] takes the latest `scan`, `state` and `control/status` (each
//! optional; route mode has no `camera` input) and returns what to publish:
//!
//! * `plan` (latched, on change): plan 1 (the whole route) on the first step. When the control
//!   status reports INVALID or OSCILLATING for the current plan, a new plan (next id) goes out that
//!   starts at the route waypoint the control node was at, so it retries that waypoint instead of
//!   restarting the tour; at most one plan per second ([`REPLAN_MIN_INTERVAL_NS`]): a request
//!   inside that second waits and goes out when allowed, unless the control node reports
//!   OPERATING or REACHED for the current plan first. REACHED at the last waypoint of the current
//!   plan ends the route ([`RoutePlanner::done`]): nothing is republished after that.
//! * `obstacles` at `planner.obstacle_rate_hz`: the exploring planner's list
//!   ([`ObstacleTracker`]: the nearest point of each straight obstacle piece and the pieces' end
//!   points, tracked movers first; original-implementation.md §2.2 `computeObsPos`), each scan
//!   placed in the odometry frame by the latest state's robot pose, looking ahead along the route
//!   from the waypoint the control node last reported heading to. Before both a scan and a state
//!   have arrived the list is empty but still sent, so the control node's watchdog sees the
//!   planner alive.
//! * `headings` at `planner.exploration.feature_heading_rate_hz`: always empty (no features in route
//!   mode), so the control node steers the camera by the waypoint headings.
//! * `diagnostics` at 1 Hz: received, rejected (failing `validate()` or a stamp going backwards)
//!   and dropped (sequence gaps) input messages.
//!
//! After a crash ([`RoutePlanner::with_resume`]) no plan goes out until the first `control/status`:
//! if it reports the previous incarnation's last plan, the new plan (next id) starts at the route
//! waypoint the control node was heading to, else at that plan's first waypoint.
//!
//! A message whose header equals the last one accepted on its input is the same sample again and is
//! ignored. Deterministic and allocation-free per step; time is the executive's `now_ns`.

use model::config::Config;
use publishers::msg::control::{ControlState, ControlStatus};
use publishers::msg::plan::Headings;

use crate::node::{
    Admit, InputCounters, InputGate, PlannerInputs, PlannerOutputs, Schedule, next_header,
};
use crate::obstacles::{ObstacleError, ObstacleTracker};
use crate::route::Route;

/// Shortest time between two plans, ns.
pub const REPLAN_MIN_INTERVAL_NS: u64 = 1_000_000_000;
/// Period of the diagnostics, ns.
pub const DIAGNOSTICS_PERIOD_NS: u64 = 1_000_000_000;

/// Where a restarted planner picks up: the last plan its previous incarnations sent, and the route
/// index of that plan's first waypoint.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ResumePoint {
    pub last_plan_id: u64,
    pub route_index: usize,
}

/// The route-mode planner node.
#[derive(Debug, Clone)]
pub struct RoutePlanner {
    route: Route,
    /// Id of the plan last sent (0: none yet).
    plan_id: u64,
    /// Route index of the current plan's first waypoint.
    plan_offset: usize,
    /// Waypoints in the current plan.
    plan_count: usize,
    last_plan_ns: Option<u64>,
    /// A retry from this route index waits for the once-a-second limit.
    pending_retry: Option<usize>,
    /// Resumed: the first status decides where the next plan starts.
    awaiting_status: bool,
    done: bool,
    /// The obstacle list's source (boxed: it holds its scans).
    tracker: Box<ObstacleTracker>,
    pose: Option<[f64; 3]>,
    /// The newest state's fix count: the frame `pose` is in.
    fixes: u32,
    /// Route index of the waypoint the control node last reported heading to (the obstacle
    /// list's look-ahead follows the route from there).
    target: usize,
    scan_in: InputGate,
    state_in: InputGate,
    status_in: InputGate,
    obstacle_schedule: Schedule,
    heading_schedule: Schedule,
    diagnostics_schedule: Schedule,
    plan_seq: u64,
    obstacles_seq: u64,
    headings_seq: u64,
    diagnostics_seq: u64,
    counters: InputCounters,
    plans_sent: u64,
    last_stamp_ns: Option<u64>,
    outputs: PlannerOutputs,
}

impl RoutePlanner {
    /// The node for `route`; fails on a lidar configuration the obstacle tracker cannot use.
    pub fn new(config: &Config, route: Route) -> Result<Self, ObstacleError> {
        Ok(Self {
            route,
            plan_id: 0,
            plan_offset: 0,
            plan_count: 0,
            last_plan_ns: None,
            pending_retry: None,
            awaiting_status: false,
            done: false,
            tracker: Box::new(ObstacleTracker::new(config)?),
            pose: None,
            fixes: 0,
            target: 0,
            scan_in: InputGate::default(),
            state_in: InputGate::default(),
            status_in: InputGate::default(),
            obstacle_schedule: Schedule::hz(config.planner.obstacle_rate_hz),
            heading_schedule: Schedule::hz(config.planner.exploration.feature_heading_rate_hz),
            diagnostics_schedule: Schedule::every(DIAGNOSTICS_PERIOD_NS),
            plan_seq: 0,
            obstacles_seq: 0,
            headings_seq: 0,
            diagnostics_seq: 0,
            counters: InputCounters::default(),
            plans_sent: 0,
            last_stamp_ns: None,
            outputs: PlannerOutputs::default(),
        })
    }

    /// Continues after a previous incarnation that sent plan `resume.last_plan_id`, instead of
    /// starting the tour again with plan 1. A `last_plan_id` of 0 (nothing was sent) starts afresh.
    pub fn with_resume(mut self, resume: ResumePoint) -> Self {
        if resume.last_plan_id == 0 {
            return self;
        }
        let last = self.route.waypoints.len().saturating_sub(1);
        self.plan_id = resume.last_plan_id;
        self.plan_offset = resume.route_index.min(last);
        self.target = self.plan_offset;
        self.plan_count = (self.route.waypoints.len() - self.plan_offset)
            .clamp(1, publishers::msg::plan::PLAN_MAX_WAYPOINTS);
        self.awaiting_status = true;
        self
    }

    /// What the last [`step`](Self::step) returned.
    pub fn outputs(&self) -> &PlannerOutputs {
        &self.outputs
    }

    /// The route being followed.
    pub fn route(&self) -> &Route {
        &self.route
    }

    /// Whether the control node reported the route's last waypoint reached.
    pub fn done(&self) -> bool {
        self.done
    }

    /// Id of the plan last sent (0: none yet).
    pub fn plan_id(&self) -> u64 {
        self.plan_id
    }

    /// Plans sent so far.
    pub fn plans_sent(&self) -> u64 {
        self.plans_sent
    }

    /// Input messages accepted so far.
    pub fn received(&self) -> u64 {
        self.counters.received
    }

    /// Input messages rejected so far.
    pub fn rejected(&self) -> u64 {
        self.counters.rejected
    }

    /// One step at `now_ns` (the executive's clock; a `now_ns` smaller than the last is treated
    /// as the last).
    pub fn step(&mut self, now_ns: u64, inputs: PlannerInputs<'_>) -> &PlannerOutputs {
        let now = self.last_stamp_ns.map_or(now_ns, |last| now_ns.max(last));
        self.last_stamp_ns = Some(now);
        self.outputs = PlannerOutputs::default();

        if let Some(state) = inputs.state
            && let Admit::Accepted = self.state_in.admit(state, &mut self.counters)
        {
            self.pose = Some(state.robot_pose);
            self.fixes = state.fixes;
        }
        if let Some(scan) = inputs.scan
            && let Admit::Accepted = self.scan_in.admit(scan, &mut self.counters)
            && let Some(pose) = self.pose
        {
            self.tracker.offer_scan(scan, pose);
        }
        if let Some(status) = inputs.status
            && let Admit::Accepted = self.status_in.admit(status, &mut self.counters)
        {
            self.on_status(status);
        }

        self.plan_step(now);

        if self.obstacle_schedule.due(now) {
            let mut msg = match self.pose {
                Some(pose) => {
                    let ahead = self.route.waypoints.get(self.target..).unwrap_or(&[]);
                    self.tracker
                        .obstacles(now, pose, ahead.iter().map(|w| w.position))
                }
                None => bytemuck::Zeroable::zeroed(),
            };
            // Posed with the newest state as each scan came: in that state's frame. (Route mode
            // sends no fixes, so the count stays 0 unless something else does.)
            msg.fixes = self.fixes;
            msg.header = next_header(now, &mut self.obstacles_seq);
            self.outputs.obstacles = Some(msg);
        }
        if self.heading_schedule.due(now) {
            let mut msg: Headings = bytemuck::Zeroable::zeroed();
            msg.header = next_header(now, &mut self.headings_seq);
            self.outputs.headings = Some(msg);
        }
        if self.diagnostics_schedule.due(now) {
            let header = next_header(now, &mut self.diagnostics_seq);
            self.outputs.diagnostics = Some(self.counters.diagnostics(header));
        }
        &self.outputs
    }

    fn on_status(&mut self, status: &ControlStatus) {
        if self.awaiting_status {
            self.awaiting_status = false;
            if status.plan_id == self.plan_id {
                let index = (status.waypoint_index as usize).min(self.plan_count.saturating_sub(1));
                if ControlState::from_wire(status.state) == Some(ControlState::Reached)
                    && index + 1 == self.plan_count
                {
                    self.done = true;
                    return;
                }
                self.pending_retry = Some(self.plan_offset + index);
            } else {
                self.pending_retry = Some(self.plan_offset);
            }
            return;
        }
        if self.done || self.plan_id == 0 || status.plan_id != self.plan_id {
            return;
        }
        let index = (status.waypoint_index as usize).min(self.plan_count.saturating_sub(1));
        self.target = self.plan_offset + index;
        match ControlState::from_wire(status.state) {
            Some(ControlState::Invalid | ControlState::Oscillating) => {
                self.pending_retry = Some(self.plan_offset + index);
            }
            Some(ControlState::Reached) if index + 1 == self.plan_count => {
                self.done = true;
                self.pending_retry = None;
            }
            Some(ControlState::Operating | ControlState::Reached) => self.pending_retry = None,
            _ => {}
        }
    }

    fn plan_step(&mut self, now: u64) {
        if self.done || self.awaiting_status {
            return;
        }
        let first = if self.plan_id == 0 {
            0
        } else if let Some(first) = self.pending_retry {
            let allowed = self
                .last_plan_ns
                .is_none_or(|last| now >= last.saturating_add(REPLAN_MIN_INTERVAL_NS));
            if !allowed {
                return;
            }
            first
        } else {
            return;
        };
        self.pending_retry = None;
        self.plan_id += 1;
        let mut plan = self.route.to_plan_from(self.plan_id, first);
        plan.header = next_header(now, &mut self.plan_seq);
        self.plan_offset = first.min(self.route.waypoints.len().saturating_sub(1));
        self.target = self.plan_offset;
        self.plan_count = plan.count as usize;
        self.last_plan_ns = Some(now);
        self.plans_sent += 1;
        self.outputs.plan = Some(plan);
    }
}
