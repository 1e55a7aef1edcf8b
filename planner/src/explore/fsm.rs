//! iRotate's exploration state machine (reference §3.1, §3.3, §3.5), for a control node that
//! follows a whole plan: when to choose a new frontier goal, when to re-optimise a 1 m waypoint's
//! heading, how to climb the failure ladder, and what to do when nothing is left to explore.
//!
//! Departures from the reference's FSM, on purpose:
//! - A plan is the whole path (the control node walks it and reports REACHED at its end); the
//!   reference sent one waypoint at a time. Level 2 therefore re-sends the rest of the plan, from
//!   the waypoint the robot is heading to, with the re-optimised heading (a new plan id).
//! - One failure is counted per plan: the control node reports OSCILLATING on every tick until
//!   the robot moves, where the reference's callback slept 3 s after each report.
//! - Plans go out at most once a second and failed planning attempts are retried at most once a
//!   second, as in route mode; decisions are taken at `decision_rate_hz` (5 Hz).
//! - Exploration ends ([`Finished::NoReachableFrontier`]) when no frontier is reachable after a
//!   turn in place and `revisit_draws` revisit draws; the reference explored until killed.
//! - `max_failed_plans` counts frontiers and goals for which no path was found (the reference's
//!   failed `make_plan` calls); more of them than that when a decision finds no path at all makes
//!   the emergency instead of the recovery turn.
//!
//! Deterministic: the state changes only in [`Explorer::step`] and [`Explorer::plan_sent`], from
//! their arguments; the revisit draws come from a seeded ChaCha8 generator.

use publishers::msg::control::{ControlState, ControlStatus};
use publishers::msg::plan::{PLAN_MAX_WAYPOINTS, Waypoint};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;

use model::config::Config;
use model::grid::Cell;

use super::candidates::{CandidateFilter, candidate_paths, dist};
use super::error::ExploreError;
use super::frontiers::{FrontierParams, find_frontiers};
use super::goal::{best_candidate, level2_heading, plan_waypoints, set_heading};
use super::io::{
    ExplorerCounters, ExplorerInputs, ExplorerOutput, Finished, PlanReason, PlanRequest,
};
use super::ladder::{FailureAt, Ladder, Rung};
use super::reach::Reach;
use super::recovery::{draw_index, eligible_revisits, emergency_point, spin_waypoints};
use super::settings::{
    DEFAULT_SEED, EMERGENCY_RADIUS, EMERGENCY_STEP, ExplorerSettings, FRONTIER_ROBOT_BOX,
    LAST_END_RADIUS, LAST_END_RADIUS_STRICT, MIN_PLAN_INTERVAL_NS, SKIP_DISTANCE,
    STATUS_TIMEOUT_NS,
};
use super::waypoints::{WaypointParams, waypoints};
use crate::mapping::LogOddsGrid;
use crate::mapping::costmap::Costmap;
use crate::utility::{DirectionUtility, score_path};

/// What the next decision must do.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Pending {
    None,
    NewGoal,
    Replan,
    /// Re-send the current plan from this (whole-path) waypoint index.
    Skip {
        from: usize,
    },
    /// Re-optimise this (whole-path) waypoint's heading.
    Level2 {
        target: usize,
    },
    Resend,
    Emergency,
}

impl Pending {
    fn needs_grid(self) -> bool {
        matches!(
            self,
            Self::NewGoal | Self::Replan | Self::Level2 { .. } | Self::Emergency
        )
    }
}

/// What a plan leads to.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Target {
    Frontier {
        goal: [f64; 2],
    },
    Revisit {
        goal: [f64; 2],
        heading: f64,
    },
    /// A turn in place (recovery or emergency): nothing to replan or re-optimise.
    Spin {
        at: [f64; 2],
    },
}

impl Target {
    fn point(self) -> [f64; 2] {
        match self {
            Self::Frontier { goal } | Self::Revisit { goal, .. } => goal,
            Self::Spin { at } => at,
        }
    }
}

/// The plan last handed out.
#[derive(Debug, Clone)]
struct ActivePlan {
    /// The id the caller gave it (`None` until [`Explorer::plan_sent`]).
    id: Option<u64>,
    target: Target,
    /// The whole path; level 2, skips and resends send a suffix of it.
    waypoints: Vec<Waypoint>,
    /// Index in `waypoints` of the sent plan's first waypoint.
    offset: usize,
    sent_ns: u64,
    last_status_ns: Option<u64>,
    /// Index in `waypoints` of the waypoint the robot was last reported heading to.
    index: usize,
    failure_counted: bool,
    /// Reached or abandoned: its statuses no longer matter.
    done: bool,
    /// The highest waypoint whose heading level 2 has re-optimised.
    level2_done: Option<usize>,
}

impl ActivePlan {
    fn sent_count(&self) -> usize {
        self.waypoints.len().saturating_sub(self.offset)
    }
}

/// What one status means for the active plan.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Reaction {
    /// Not about the active plan.
    Ignored,
    /// Progress (or a failure already counted) at this waypoint; level 2 may be due for a later
    /// one.
    Seen {
        index: usize,
        level2: Option<usize>,
    },
    /// The last waypoint was reached.
    Done,
    Failure {
        index: usize,
        at: FailureAt,
    },
}

/// How far the recovery of one "no reachable frontier" episode has got; reset when a frontier plan
/// is made.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
struct RecoveryStage {
    spun: bool,
    draws: u32,
}

/// The exploration state machine.
#[derive(Debug, Clone)]
pub struct Explorer {
    settings: ExplorerSettings,
    utility: DirectionUtility,
    rng: ChaCha8Rng,
    next_decision_ns: u64,
    /// No plan, and no planning attempt after a failed one, before this.
    not_before_ns: u64,
    active: Option<ActivePlan>,
    pending: Pending,
    ladder: Ladder,
    failed_plans: u32,
    recovery: RecoveryStage,
    /// Where the previous frontier plan ended.
    last_end: Option<[f64; 2]>,
    finished: Option<Finished>,
    counters: ExplorerCounters,
}

impl Explorer {
    /// An explorer for `config` whose revisit draws use [`DEFAULT_SEED`].
    pub fn new(config: &Config) -> Result<Self, ExploreError> {
        Self::with_seed(config, DEFAULT_SEED)
    }

    /// An explorer whose revisit draws come from ChaCha8 seeded with `seed` (the run's seed, so
    /// that runs with different seeds revisit different nodes and a run replays bit for bit).
    pub fn with_seed(config: &Config, seed: u64) -> Result<Self, ExploreError> {
        let settings = ExplorerSettings::from_config(config)?;
        let utility = DirectionUtility::new(settings.utility)?;
        Ok(Self {
            settings,
            utility,
            rng: ChaCha8Rng::seed_from_u64(seed),
            next_decision_ns: 0,
            not_before_ns: 0,
            active: None,
            pending: Pending::NewGoal,
            ladder: Ladder::default(),
            failed_plans: 0,
            recovery: RecoveryStage::default(),
            last_end: None,
            finished: None,
            counters: ExplorerCounters::default(),
        })
    }

    pub fn settings(&self) -> &ExplorerSettings {
        &self.settings
    }

    /// Whether the explorer needs a fresh grid this step: a decision is due (at
    /// `decision_rate_hz`, and no sooner than the plan interval allows) and, after `status`, it
    /// must compute something on the map (a new goal, a replan, a level-2 heading, an emergency).
    pub fn wants_map(&self, now_ns: u64, status: Option<&ControlStatus>) -> bool {
        if self.finished.is_some() || !self.due(now_ns) {
            return false;
        }
        let pending = match status {
            Some(s) => self.pending_after(&self.react(s)),
            None => self.pending,
        };
        pending.needs_grid()
    }

    /// One step: takes the status, then, if a decision is due, does what is pending.
    pub fn step(&mut self, inputs: &ExplorerInputs<'_>) -> Result<ExplorerOutput, ExploreError> {
        let now = inputs.now_ns;
        if let Some(f) = self.finished {
            return Ok(finished(f));
        }
        if let Some(s) = inputs.status {
            let reaction = self.react(s);
            self.apply(now, reaction);
        }
        self.check_timeout(now);
        if self.pending == Pending::None || !self.due(now) {
            return Ok(ExplorerOutput::default());
        }
        // Scheduled before the work, so that a failing decision is not retried on every call.
        self.next_decision_ns = now.saturating_add(self.settings.decision_period_ns);
        if !(inputs.robot.iter().all(|v| v.is_finite()) && inputs.camera_heading.is_finite()) {
            return Err(ExploreError::NotFinite("robot pose or camera heading"));
        }
        match self.pending {
            Pending::None => Ok(ExplorerOutput::default()),
            Pending::NewGoal => self.new_goal(inputs),
            Pending::Replan => self.replan(inputs),
            Pending::Emergency => {
                let trinary = inputs.grid.to_occupancy_grid();
                Ok(self.emergency(inputs, &trinary))
            }
            Pending::Skip { from } => Ok(self.resend_from(now, from, PlanReason::Skip)),
            Pending::Resend => {
                let from = self.active.as_ref().map_or(0, |a| a.index);
                Ok(self.resend_from(now, from, PlanReason::Resend))
            }
            Pending::Level2 { target } => self.level2(inputs, target),
        }
    }

    /// The id the caller assigned to the last [`PlanRequest`], so that statuses can be matched to
    /// it. Statuses for any other id are ignored.
    pub fn plan_sent(&mut self, plan_id: u64) {
        if let Some(a) = &mut self.active {
            a.id = Some(plan_id);
        }
    }

    pub fn counters(&self) -> ExplorerCounters {
        self.counters
    }

    /// Why exploration ended, once it has.
    pub fn finished(&self) -> Option<Finished> {
        self.finished
    }

    fn due(&self, now: u64) -> bool {
        now >= self.next_decision_ns && now >= self.not_before_ns
    }

    fn react(&self, s: &ControlStatus) -> Reaction {
        let Some(a) = &self.active else {
            return Reaction::Ignored;
        };
        if a.done || s.plan_id == 0 || a.id != Some(s.plan_id) {
            return Reaction::Ignored;
        }
        let count = a.sent_count().max(1);
        let local = (s.waypoint_index as usize).min(count - 1);
        let index = a.offset + local;
        let last = a.waypoints.len().saturating_sub(1);
        match ControlState::from_wire(s.state) {
            Some(ControlState::Reached) if local + 1 == count => Reaction::Done,
            Some(ControlState::Oscillating | ControlState::Invalid) if !a.failure_counted => {
                Reaction::Failure {
                    index,
                    at: FailureAt {
                        at_last: index >= last,
                        near_waypoint: s.distance_to_waypoint < SKIP_DISTANCE,
                    },
                }
            }
            Some(ControlState::Received | ControlState::Operating | ControlState::Reached) => {
                Reaction::Seen {
                    index,
                    level2: self.level2_opportunity(a, index),
                }
            }
            _ => Reaction::Seen {
                index,
                level2: None,
            },
        }
    }

    /// The 1 m waypoint after `index` if the robot heading to `index` makes its heading due for
    /// re-optimisation: `index` is odd (an intermediate waypoint), the next one exists and has not
    /// been re-optimised, and it is not a revisited node's fixed final heading.
    fn level2_opportunity(&self, a: &ActivePlan, index: usize) -> Option<usize> {
        if !self.settings.mid_optimizer || index.is_multiple_of(2) {
            return None;
        }
        let target = index + 1;
        let last = a.waypoints.len().checked_sub(1)?;
        let allowed = match a.target {
            Target::Frontier { .. } => target <= last,
            Target::Revisit { .. } => target < last,
            Target::Spin { .. } => false,
        };
        (allowed && a.level2_done.is_none_or(|d| d < target)).then_some(target)
    }

    /// The pending action after `reaction`, without changing anything.
    fn pending_after(&self, reaction: &Reaction) -> Pending {
        match *reaction {
            Reaction::Ignored => self.pending,
            Reaction::Seen { level2, .. } => {
                // The control node has the plan: nothing to resend.
                let base = if self.pending == Pending::Resend {
                    Pending::None
                } else {
                    self.pending
                };
                match (base, level2) {
                    (Pending::None | Pending::Level2 { .. }, Some(target)) => {
                        Pending::Level2 { target }
                    }
                    _ => base,
                }
            }
            Reaction::Done => Pending::NewGoal,
            Reaction::Failure { index, at } => match self.failure_rung(at) {
                None | Some(Rung::NewGoal) => Pending::NewGoal,
                Some(Rung::Skip) => Pending::Skip { from: index + 1 },
                Some(Rung::Replan) => Pending::Replan,
                Some(Rung::Emergency) => Pending::Emergency,
            },
        }
    }

    /// The rung a failure of the active plan climbs to; `None` for a turn in place, which is given
    /// up (a new goal) rather than retried.
    fn failure_rung(&self, at: FailureAt) -> Option<Rung> {
        let a = self.active.as_ref()?;
        if matches!(a.target, Target::Spin { .. }) {
            return None;
        }
        let s = &self.settings;
        Some(self.ladder.on_failure(at, s.max_failures, s.max_replans).1)
    }

    fn apply(&mut self, now: u64, reaction: Reaction) {
        let pending = self.pending_after(&reaction);
        let rung = match reaction {
            Reaction::Failure { at, .. } => self.failure_rung(at).map(|r| (r, at)),
            _ => None,
        };
        let Some(a) = &mut self.active else {
            return;
        };
        match reaction {
            Reaction::Ignored => return,
            Reaction::Seen { index, .. } => {
                a.index = index;
                a.last_status_ns = Some(now);
            }
            Reaction::Done => {
                a.done = true;
                a.last_status_ns = Some(now);
                // Reference §3.5: REACHED resets the counters. A path that was followed to its
                // end also shows that planning works from here.
                self.ladder = Ladder::default();
                if !matches!(a.target, Target::Spin { .. }) {
                    self.failed_plans = 0;
                }
            }
            Reaction::Failure { index, .. } => {
                a.index = index;
                a.last_status_ns = Some(now);
                a.failure_counted = true;
                self.counters.failures += 1;
                match rung {
                    None => a.done = true,
                    Some((rung, at)) => {
                        let s = &self.settings;
                        self.ladder = self.ladder.on_failure(at, s.max_failures, s.max_replans).0;
                        if matches!(rung, Rung::NewGoal | Rung::Emergency) {
                            a.done = true;
                        }
                    }
                }
            }
        }
        self.pending = pending;
    }

    /// A plan the control node has said nothing about for [`STATUS_TIMEOUT_NS`] is sent again.
    fn check_timeout(&mut self, now: u64) {
        if self.pending != Pending::None {
            return;
        }
        let Some(a) = &self.active else {
            return;
        };
        let since = a.last_status_ns.unwrap_or(a.sent_ns).max(a.sent_ns);
        if !a.done && now >= since.saturating_add(STATUS_TIMEOUT_NS) {
            self.pending = Pending::Resend;
        }
    }

    /// Hands out waypoints `from..` of `waypoints` as a new plan towards `target`.
    fn send(
        &mut self,
        now: u64,
        reason: PlanReason,
        target: Target,
        waypoints: Vec<Waypoint>,
        from: usize,
        level2_done: Option<usize>,
    ) -> ExplorerOutput {
        let from = from.min(waypoints.len().saturating_sub(1));
        let request = PlanRequest {
            waypoints: waypoints[from..].to_vec(),
            goal: target.point(),
            reason,
        };
        self.active = Some(ActivePlan {
            id: None,
            target,
            waypoints,
            offset: from,
            sent_ns: now,
            last_status_ns: None,
            index: from,
            failure_counted: false,
            done: false,
            level2_done,
        });
        self.pending = Pending::None;
        self.not_before_ns = now.saturating_add(MIN_PLAN_INTERVAL_NS);
        self.counters.plans += 1;
        match reason {
            PlanReason::NewGoal => self.counters.goals += 1,
            PlanReason::Level2Heading => self.counters.level2 += 1,
            PlanReason::Replan => self.counters.replans += 1,
            PlanReason::Recovery360 => self.counters.recoveries += 1,
            PlanReason::Revisit => self.counters.revisits += 1,
            PlanReason::Emergency => self.counters.emergencies += 1,
            PlanReason::Skip => self.counters.skips += 1,
            PlanReason::Resend => self.counters.resends += 1,
        }
        ExplorerOutput {
            plan: Some(request),
            finished: None,
        }
    }

    fn count_failed_plans(&mut self, n: usize) {
        let n = u32::try_from(n).unwrap_or(u32::MAX);
        self.failed_plans = self.failed_plans.saturating_add(n);
        self.counters.failed_plans += u64::from(n);
    }

    fn waypoint_params(&self) -> WaypointParams {
        WaypointParams {
            spacing: self.settings.waypoint_spacing,
            min_last: 0.5 * self.settings.waypoint_spacing,
        }
    }

    /// Level 1: the best frontier path on a fresh map, or the recovery when there is none.
    fn new_goal(&mut self, inputs: &ExplorerInputs<'_>) -> Result<ExplorerOutput, ExploreError> {
        let robot = [inputs.robot[0], inputs.robot[1]];
        let view = MapView::new(inputs.grid, inputs.laser, robot, &self.settings)?;
        let s = &self.settings;
        let res = inputs.grid.resolution();
        let frontiers = find_frontiers(
            &view.trinary,
            robot,
            FrontierParams {
                min_cells: s.frontier_min_cells,
                clearance_cells: (s.frontier_clearance / res).round() as usize,
                robot_box: FRONTIER_ROBOT_BOX,
            },
        )?;
        let filter = CandidateFilter {
            min_distance: s.frontier_min_distance,
            last_end: self.last_end,
            last_end_radius: if self.ladder.filter_last {
                LAST_END_RADIUS_STRICT
            } else {
                LAST_END_RADIUS
            },
            goal_tolerance: s.goal_tolerance,
            spacing: s.waypoint_spacing,
            max_paths: s.max_paths,
        };
        let candidates = candidate_paths(&frontiers, &view.reach, &view.costmap, robot, &filter)?;
        let best = best_candidate(&candidates.paths, &mut self.utility, inputs.grid)?;
        self.count_failed_plans(candidates.unreachable);
        if let Some((i, score)) = best {
            let c = &candidates.paths[i];
            let wps = plan_waypoints(&c.waypoints, &score.headings);
            self.ladder = self.ladder.on_new_goal();
            self.recovery = RecoveryStage::default();
            self.last_end = Some(c.end());
            let target = Target::Frontier { goal: c.goal };
            return Ok(self.send(inputs.now_ns, PlanReason::NewGoal, target, wps, 0, None));
        }
        self.no_path(inputs, &view)
    }

    /// Reference §3.1 recovery and §3.5 emergency, when a decision found no frontier path.
    fn no_path(
        &mut self,
        inputs: &ExplorerInputs<'_>,
        view: &MapView,
    ) -> Result<ExplorerOutput, ExploreError> {
        let robot = [inputs.robot[0], inputs.robot[1]];
        let now = inputs.now_ns;
        if self.failed_plans > self.settings.max_failed_plans {
            return Ok(self.emergency(inputs, &view.trinary));
        }
        if !self.recovery.spun {
            self.recovery.spun = true;
            let wps = spin_waypoints(robot, inputs.camera_heading, self.settings.spin_step);
            let target = Target::Spin { at: robot };
            return Ok(self.send(now, PlanReason::Recovery360, target, wps, 0, None));
        }
        let s = &self.settings;
        let mut pool = eligible_revisits(
            inputs.revisit,
            robot,
            s.revisit_radius,
            s.frontier_min_distance,
            s.revisit_min_words,
        );
        // Without replacement within a decision: a node found unreachable is not drawn again.
        while self.recovery.draws < self.settings.revisit_draws && !pool.is_empty() {
            self.recovery.draws += 1;
            let node = pool.remove(draw_index(&mut self.rng, pool.len()));
            let Some(path) =
                view.reach
                    .path_near(&view.costmap, node.position, self.settings.goal_tolerance)
            else {
                self.count_failed_plans(1);
                continue;
            };
            let mut wps = self.scored_waypoints(&path.points, inputs.grid)?;
            let last = wps.len() - 1;
            set_heading(&mut wps, last, node.camera_heading);
            let target = Target::Revisit {
                goal: node.position,
                heading: node.camera_heading,
            };
            return Ok(self.send(now, PlanReason::Revisit, target, wps, 0, None));
        }
        self.finished = Some(Finished::NoReachableFrontier);
        self.pending = Pending::None;
        Ok(finished(Finished::NoReachableFrontier))
    }

    /// Waypoints along `points` with the utility's headings (at least one waypoint).
    fn scored_waypoints(
        &mut self,
        points: &[[f64; 2]],
        grid: &LogOddsGrid,
    ) -> Result<Vec<Waypoint>, ExploreError> {
        let mut wps = waypoints(points, self.waypoint_params())?;
        if wps.len() > PLAN_MAX_WAYPOINTS {
            wps.truncate(PLAN_MAX_WAYPOINTS - 1);
        }
        let score = score_path(&mut self.utility, &wps, grid)?;
        Ok(plan_waypoints(&wps, &score.headings))
    }

    /// Reference §3.5 `replan_goal`: a fresh path to the same goal, rescored.
    fn replan(&mut self, inputs: &ExplorerInputs<'_>) -> Result<ExplorerOutput, ExploreError> {
        let Some(target) = self.active.as_ref().map(|a| a.target) else {
            self.pending = Pending::NewGoal;
            return Ok(ExplorerOutput::default());
        };
        let goal = match target {
            Target::Frontier { goal } | Target::Revisit { goal, .. } => goal,
            Target::Spin { .. } => {
                self.pending = Pending::NewGoal;
                return Ok(ExplorerOutput::default());
            }
        };
        let robot = [inputs.robot[0], inputs.robot[1]];
        let view = MapView::new(inputs.grid, inputs.laser, robot, &self.settings)?;
        let Some(path) = view
            .reach
            .path_near(&view.costmap, goal, self.settings.goal_tolerance)
        else {
            self.count_failed_plans(1);
            let (ladder, give_up) = self.ladder.on_failed_replan(self.settings.max_failures);
            self.ladder = ladder;
            self.pending = if give_up {
                if let Some(a) = &mut self.active {
                    a.done = true;
                }
                Pending::NewGoal
            } else {
                Pending::Replan
            };
            self.not_before_ns = inputs.now_ns.saturating_add(MIN_PLAN_INTERVAL_NS);
            return Ok(ExplorerOutput::default());
        };
        let mut wps = self.scored_waypoints(&path.points, inputs.grid)?;
        if let Target::Revisit { heading, .. } = target {
            let last = wps.len() - 1;
            set_heading(&mut wps, last, heading);
        }
        Ok(self.send(inputs.now_ns, PlanReason::Replan, target, wps, 0, None))
    }

    /// Reference §3.5 `general_reset`, as far as a plan can express it (see `recovery`): a step
    /// away from nearby obstacles, then a turn in place. The ladder and the failed-plan count
    /// start again; the recovery stage does not, so that recovery still ends.
    fn emergency(
        &mut self,
        inputs: &ExplorerInputs<'_>,
        trinary: &model::grid::OccupancyGrid,
    ) -> ExplorerOutput {
        let robot = [inputs.robot[0], inputs.robot[1]];
        let away = emergency_point(trinary, robot, EMERGENCY_RADIUS, EMERGENCY_STEP);
        let psi = inputs.camera_heading;
        let mut wps = Vec::new();
        if dist(away, robot) > 0.0 {
            wps.push(Waypoint {
                position: away,
                heading: model::angle::wrap(psi),
                must_reach_heading: 0,
                reserved: 0,
            });
        }
        wps.extend(spin_waypoints(away, psi, self.settings.spin_step));
        self.ladder = Ladder::default();
        self.failed_plans = 0;
        if let Some(a) = &mut self.active {
            a.done = true;
        }
        let target = Target::Spin { at: away };
        self.send(inputs.now_ns, PlanReason::Emergency, target, wps, 0, None)
    }

    /// The current plan again from whole-path waypoint `from` (a skip or a resend).
    fn resend_from(&mut self, now: u64, from: usize, reason: PlanReason) -> ExplorerOutput {
        let Some(a) = self.active.as_ref() else {
            self.pending = Pending::NewGoal;
            return ExplorerOutput::default();
        };
        if from >= a.waypoints.len() {
            self.pending = Pending::NewGoal;
            return ExplorerOutput::default();
        }
        let (target, wps, done) = (a.target, a.waypoints.clone(), a.level2_done);
        self.send(now, reason, target, wps, from, done)
    }

    /// Level 2 (reference §3.3): the heading of 1 m waypoint `target` on the latest map, sent with
    /// the rest of the plan if it moved by more than `level2_min_change`. Evaluated once per
    /// waypoint, sent or not.
    ///
    /// The planned heading discounted the cells earlier waypoints of the path would see; this
    /// view, like the reference's `/get_best_head`, does not, so the heading often moves on an
    /// unchanged map too. The reference overwrote it every time; here it is re-sent only when the
    /// control node could tell the difference.
    fn level2(
        &mut self,
        inputs: &ExplorerInputs<'_>,
        target: usize,
    ) -> Result<ExplorerOutput, ExploreError> {
        self.pending = Pending::None;
        let Some(a) = self.active.as_mut() else {
            return Ok(ExplorerOutput::default());
        };
        // The robot must still be on its way to the waypoint before it.
        if a.done || a.index + 1 != target || target >= a.waypoints.len() {
            return Ok(ExplorerOutput::default());
        }
        let old = a.waypoints[target].heading;
        let heading = level2_heading(&mut self.utility, inputs.grid, &a.waypoints, target)?;
        a.level2_done = Some(target);
        if model::angle::wrap(heading - old).abs() <= self.settings.level2_min_change {
            return Ok(ExplorerOutput::default());
        }
        let mut wps = a.waypoints.clone();
        set_heading(&mut wps, target, heading);
        let t = a.target;
        Ok(self.send(
            inputs.now_ns,
            PlanReason::Level2Heading,
            t,
            wps,
            target - 1,
            Some(target),
        ))
    }
}

/// One decision's map, costmap and search tree from the robot.
struct MapView {
    /// The SLAM map, thresholded: frontiers and the emergency step read it.
    trinary: model::grid::OccupancyGrid,
    /// The costmap paths are planned on: the map plus the laser layer.
    costmap: Costmap,
    reach: Reach,
}

impl MapView {
    /// `laser`: the latest scan's returns in the map frame. Those within
    /// `exploration.laser_layer_range` of the robot mark their cells occupied in the costmap's
    /// copy of the map, as move_base's global costmap adds an LRF obstacle layer to RTAB-Map's
    /// projected map (reference §3.1): what the lidar sees now, the camera's map may not have
    /// (out of its field of view, or not yet fused).
    fn new(
        grid: &LogOddsGrid,
        laser: &[[f64; 2]],
        robot: [f64; 2],
        settings: &ExplorerSettings,
    ) -> Result<Self, ExploreError> {
        let trinary = grid.to_occupancy_grid();
        let mut marked = trinary.clone();
        let range = settings.laser_layer_range;
        for p in laser {
            if (p[0] - robot[0]).hypot(p[1] - robot[1]) <= range
                && let Some(cell) = marked.cell_of(*p)
            {
                marked.set(cell, Cell::Occupied);
            }
        }
        let costmap = Costmap::new(&marked, settings.costmap)
            .map_err(|e| ExploreError::Costmap(e.to_string()))?;
        let reach = Reach::new(&costmap, robot, settings.path)?;
        Ok(Self {
            trinary,
            costmap,
            reach,
        })
    }
}

fn finished(f: Finished) -> ExplorerOutput {
    ExplorerOutput {
        plan: None,
        finished: Some(f),
    }
}
