//! Plan following: which waypoint the NMPC tracks, when it is reached, and the status the planner
//! sees (OPERATING / REACHED / OSCILLATING / INVALID / WAITING), with the reference's timeouts and
//! obstacle relaxation (original-implementation.md §2.2).
//!
//! Departures from the reference, on purpose: a plan is a list of waypoints that the follower walks
//! itself (the reference's FSM sent them one at a time), so REACHED means "the last waypoint of the
//! plan"; intermediate waypoints advance silently and show in the status's waypoint index. A big
//! odometry jump re-initialises the NMPC but does not sleep 3 s (the reference's pause let RTAB-Map
//! settle; here the planner decides whether to replan).

pub mod heading;

use model::angle::wrap;
use model::config::nmpc::NmpcConfig;
use publishers::msg::control::ControlState;
use publishers::msg::plan::Plan;

pub use heading::HeadingBlend;

/// The follower's parameters, in nanoseconds and SI units.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FollowerSettings {
    pub dist_tolerance: f64,
    pub angle_tolerance: f64,
    pub oscillation_period_ns: u64,
    pub oscillation_min_distance: f64,
    pub oscillation_min_rotation: f64,
    pub odom_jump_distance: f64,
    pub invalid_timeout_ns: u64,
    pub max_consecutive_failures: u32,
    pub min_dist: f64,
    pub q_obs: f64,
    pub invalid_min_dist_scale: f64,
    pub invalid_q_obs_decrement: f64,
}

/// Smallest obstacle weight relaxation may reach (the reference's dynamic-reconfigure minimum).
const MIN_Q_OBS: f64 = 0.001;

fn seconds_to_ns(s: f64) -> u64 {
    (s * 1e9).round() as u64
}

impl FollowerSettings {
    /// From the (validated) NMPC section.
    pub fn from_config(c: &NmpcConfig) -> Self {
        Self {
            dist_tolerance: c.dist_tolerance,
            angle_tolerance: c.angle_tolerance,
            oscillation_period_ns: seconds_to_ns(c.oscillation_timeout),
            oscillation_min_distance: c.oscillation_min_distance,
            oscillation_min_rotation: c.oscillation_min_rotation,
            odom_jump_distance: c.odom_jump_distance,
            invalid_timeout_ns: seconds_to_ns(c.invalid_timeout),
            max_consecutive_failures: c.max_consecutive_failures,
            min_dist: c.min_dist,
            q_obs: c.q_obs,
            invalid_min_dist_scale: c.invalid_min_dist_scale,
            invalid_q_obs_decrement: c.invalid_q_obs_decrement,
        }
    }
}

/// Where the NMPC should go this tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Target {
    /// Position of the current waypoint, m.
    pub goal: [f64; 2],
    /// φ_t: the current waypoint's heading if it must be reached with it, else the next
    /// waypoint's (the last waypoint's own when there is no next), rad.
    pub heading: f64,
    /// Distance from the robot to the waypoint `heading` belongs to, m.
    pub heading_distance: f64,
    /// Distance from the robot to the current waypoint, m.
    pub distance: f64,
}

/// Pose the follower judges progress by: robot x, y (m), robot yaw θ and camera world yaw ψ_c (rad).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FollowerPose {
    pub x: f64,
    pub y: f64,
    pub theta: f64,
    pub camera_yaw: f64,
}

/// What the node must do after [`PlanFollower::after_solve`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct FollowerEvents {
    /// The pose jumped (loop closure): forget the NMPC's warm start.
    pub reset_nmpc: bool,
}

/// Where a control process that was restarted left its plan: the last status its earlier
/// incarnations recorded (issue 18 item 2). The restarted follower takes the same plan up again
/// at that waypoint instead of at the plan's first one, which would drive the robot back to where
/// the plan began.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct FollowerResume {
    pub plan_id: u64,
    pub waypoint_index: u32,
    /// The plan had been completed (REACHED).
    pub reached: bool,
}

/// The plan follower's state.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct PlanFollower {
    settings: FollowerSettings,
    #[serde(with = "crate::node::pod_serde")]
    plan: Plan,
    active: bool,
    index: usize,
    finished: bool,
    just_received: bool,
    oscillating: bool,
    invalid: bool,
    relaxed: bool,
    consecutive_failures: u32,
    last_success_ns: u64,
    check_ns: u64,
    check_pose: FollowerPose,
    /// Kept until the first non-empty plan arrives, then used if that plan is the one resumed.
    resume: Option<FollowerResume>,
}

impl PlanFollower {
    pub fn new(settings: FollowerSettings) -> Self {
        Self {
            settings,
            plan: bytemuck_zeroed_plan(),
            active: false,
            index: 0,
            finished: false,
            just_received: false,
            oscillating: false,
            invalid: false,
            relaxed: false,
            consecutive_failures: 0,
            last_success_ns: 0,
            check_ns: 0,
            check_pose: FollowerPose {
                x: 0.0,
                y: 0.0,
                theta: 0.0,
                camera_yaw: 0.0,
            },
            resume: None,
        }
    }

    /// Takes the plan `r` names up at its waypoint when that plan is the first to arrive.
    pub fn resume(&mut self, r: FollowerResume) {
        self.resume = Some(r);
    }

    /// Takes the latest plan. A new `plan_id` restarts at its first waypoint (or where
    /// [`resume`](Self::resume) says); id 0 or an empty plan means "hold still"; the same id
    /// again changes nothing.
    pub fn take_plan(&mut self, now_ns: u64, plan: &Plan, pose: FollowerPose) {
        if plan.plan_id == 0 || plan.waypoints().is_empty() {
            self.active = false;
            self.plan.plan_id = plan.plan_id;
            return;
        }
        if self.active && plan.plan_id == self.plan.plan_id {
            return;
        }
        self.plan = *plan;
        self.active = true;
        self.index = 0;
        self.finished = false;
        self.just_received = true;
        self.oscillating = false;
        self.invalid = false;
        self.consecutive_failures = 0;
        self.last_success_ns = now_ns;
        self.check_ns = now_ns;
        self.check_pose = pose;
        if let Some(r) = self.resume.take()
            && r.plan_id == plan.plan_id
            && (r.waypoint_index as usize) < plan.waypoints().len()
        {
            self.index = r.waypoint_index as usize;
            self.finished = r.reached;
        }
    }

    /// Advances past every waypoint already reached and returns what to track, or `None` when
    /// there is nothing to track (no plan, or the plan is done).
    pub fn target(&mut self, pose: FollowerPose) -> Option<Target> {
        if !self.active || self.finished {
            return None;
        }
        // One advance per tick at most: the next waypoint's heading target changes with it.
        if self.reached(pose, 1.0) {
            self.advance();
            if self.finished {
                return None;
            }
        }
        Some(self.current_target(pose))
    }

    fn current_target(&self, pose: FollowerPose) -> Target {
        let wps = self.plan.waypoints();
        let wp = &wps[self.index];
        let distance = dist(pose, wp.position);
        let (heading, heading_distance) = if wp.must_reach_heading != 0 {
            (wp.heading, distance)
        } else if let Some(next) = wps.get(self.index + 1) {
            (next.heading, dist(pose, next.position))
        } else {
            (wp.heading, distance)
        };
        Target {
            goal: wp.position,
            heading,
            heading_distance,
            distance,
        }
    }

    /// Within `scale`·dist_tolerance of the current waypoint (and its heading, if it demands it).
    fn reached(&self, pose: FollowerPose, scale: f64) -> bool {
        let wp = &self.plan.waypoints()[self.index];
        if dist(pose, wp.position) >= scale * self.settings.dist_tolerance {
            return false;
        }
        wp.must_reach_heading == 0
            || wrap(pose.camera_yaw - wp.heading).abs() < self.settings.angle_tolerance
    }

    fn advance(&mut self) {
        if self.index + 1 < self.plan.waypoints().len() {
            self.index += 1;
        } else {
            self.finished = true;
        }
    }

    /// Accounts for this tick's solve (`solved`: a valid solution was applied; `None`: nothing was
    /// solved this tick) and runs the periodic oscillation check.
    pub fn after_solve(
        &mut self,
        now_ns: u64,
        pose: FollowerPose,
        solved: Option<bool>,
    ) -> FollowerEvents {
        let mut events = FollowerEvents::default();
        if !self.active {
            return events;
        }
        match solved {
            Some(true) => {
                self.consecutive_failures = 0;
                self.last_success_ns = now_ns;
                self.invalid = false;
            }
            Some(false) => {
                self.consecutive_failures = self.consecutive_failures.saturating_add(1);
            }
            None => {}
        }
        if !self.finished {
            let patience_over =
                now_ns.saturating_sub(self.last_success_ns) > self.settings.invalid_timeout_ns;
            let retries_over = self.consecutive_failures > self.settings.max_consecutive_failures;
            if (patience_over || retries_over) && !self.invalid && !self.reached(pose, 1.0) {
                self.invalid = true;
                self.relaxed = true;
            }
        }
        if now_ns.saturating_sub(self.check_ns) >= self.settings.oscillation_period_ns {
            events = self.oscillation_check(pose);
            self.check_ns = now_ns;
            self.check_pose = pose;
        }
        if self.just_received && solved.is_some() {
            self.just_received = false;
        }
        events
    }

    fn oscillation_check(&mut self, pose: FollowerPose) -> FollowerEvents {
        let moved = dist(pose, [self.check_pose.x, self.check_pose.y]);
        let rotated = wrap(pose.theta - self.check_pose.theta)
            .abs()
            .max(wrap(pose.camera_yaw - self.check_pose.camera_yaw).abs());
        let mut events = FollowerEvents::default();
        if moved > self.settings.odom_jump_distance {
            events.reset_nmpc = true;
        }
        if moved >= self.settings.oscillation_min_distance
            || rotated > self.settings.oscillation_min_rotation
        {
            self.oscillating = false;
            self.relaxed = false;
        } else if !self.finished {
            if self.reached(pose, 2.0) {
                self.advance();
            } else {
                self.oscillating = true;
            }
        }
        events
    }

    /// The status to report.
    pub fn state(&self) -> ControlState {
        if !self.active {
            ControlState::Waiting
        } else if self.finished {
            ControlState::Reached
        } else if self.invalid {
            ControlState::Invalid
        } else if self.just_received {
            ControlState::Received
        } else if self.oscillating {
            ControlState::Oscillating
        } else {
            ControlState::Operating
        }
    }

    /// Whether the motors must be still this tick (nothing to track, or no valid solution).
    pub fn holds_still(&self) -> bool {
        !self.active || self.finished || self.invalid
    }

    /// The obstacle distance and weight the NMPC uses now (relaxed while INVALID persists).
    pub fn obstacle_params(&self) -> (f64, f64) {
        if self.relaxed {
            (
                self.settings.min_dist * self.settings.invalid_min_dist_scale,
                (self.settings.q_obs - self.settings.invalid_q_obs_decrement).max(MIN_Q_OBS),
            )
        } else {
            (self.settings.min_dist, self.settings.q_obs)
        }
    }

    pub fn plan_id(&self) -> u64 {
        if self.active { self.plan.plan_id } else { 0 }
    }

    pub fn waypoint_index(&self) -> u32 {
        self.index as u32
    }

    pub fn consecutive_failures(&self) -> u32 {
        self.consecutive_failures
    }

    /// Distance to the current waypoint, 0 without a plan.
    pub fn distance_to_waypoint(&self, pose: FollowerPose) -> f64 {
        if !self.active {
            return 0.0;
        }
        dist(pose, self.plan.waypoints()[self.index].position)
    }
}

fn bytemuck_zeroed_plan() -> Plan {
    <Plan as bytemuck::Zeroable>::zeroed()
}

fn dist(pose: FollowerPose, p: [f64; 2]) -> f64 {
    (pose.x - p[0]).hypot(pose.y - p[1])
}
