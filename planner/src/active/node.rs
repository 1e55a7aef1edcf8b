//! The exploring planner node: scan odometry, the SLAM back end, iRotate's three levels and the
//! obstacles for the NMPC, joined into one pure `step` (DESIGN §6).
//!
//! Each [`ActivePlanner::step`] takes the latest `scan`, `state`, `control/status` and `camera`
//! (each optional) at the executive's time and returns what to publish:
//!
//! * `odom/icp` for every scan the matcher trusts ([`ScanOdometry`]);
//! * `loc/fix` after a keyframe whose loop closure was accepted: the base's position in the map
//!   frame, which the robot EKF fuses, so its frame follows the map;
//! * `plan` when the explorer decides (level 1 goal, level 2 heading, replan, recovery), converted
//!   from the map frame into the control node's frame;
//! * `headings` at `feature_heading_rate_hz`: level 3, the windows that see most of the last
//!   keyframe's features from the current target waypoint (empty without a plan or features);
//! * `obstacles` at `obstacle_rate_hz` ([`ObstacleTracker`]);
//! * `diagnostics` at 1 Hz.
//!
//! Three frames: the control node's estimate E (fixes included), the fix-free odometry frame O
//! ([`OdometryFrame`]) that SLAM's odometry edges come from, and the map frame M = T_MO ∘ O of
//! the optimised graph, in which the explorer plans. A plan goes out in E: w_E = E ∘ M⁻¹ ∘ w_M at
//! the instant it is sent.
//!
//! Every second the map's known area and total entropy are sampled ([`MapSample`]) for the
//! paper's entropy curves. An error of a stage on one input (a frame SLAM cannot take, a map the
//! explorer cannot plan on) is counted and the input skipped: the node never stops on bad data.
//! Deterministic: time is the executive's `now_ns`; no clock, I/O or unordered iteration.

use model::config::Config;
use publishers::Message;
use publishers::msg::camera::CameraFrame;
use publishers::msg::control::ControlStatus;
use publishers::msg::ground_truth::MAX_COORD;
use publishers::msg::localization::LocFix;
use publishers::msg::plan::{Headings, MAX_HEADINGS, PLAN_MAX_WAYPOINTS, Plan, Waypoint};
use publishers::msg::scan::Scan;
use publishers::msg::state::State;

use super::odometry_frame::{FramePose, OdometryFrame};
use crate::explore::{
    Explorer, ExplorerInputs, Finished, PlanReason, PlanRequest, RevisitCandidate,
};
use crate::graph::Pose2;
use crate::icp::ScanPoints;
use crate::node::{
    Admit, InputCounters, InputGate, PlannerInputs, PlannerOutputs, Schedule, next_header,
};
use crate::obstacles::ObstacleTracker;
use crate::scan_odometry::ScanOdometry;
use crate::slam::{FrameInput, SlamBackend};
use crate::utility::{FeatureParams, MappedFeature, feature_headings};

/// Period of the diagnostics and of the map statistics, ns.
pub const STATS_PERIOD_NS: u64 = 1_000_000_000;
/// A waypoint the robot has not got [`PROGRESS_DISTANCE`] closer to for this long is reported to
/// the explorer as OSCILLATING, ns. Why: the control node's own oscillation test (the reference's:
/// moved < 0.1 m and turned < 0.001 rad in 1 s) never fires on a robot that jiggles in front of a
/// goal it cannot reach, and the explorer's failure ladder then never starts; 20 s is several times
/// the slowest legitimate approach (a 0.5 m leg with a heading turn).
pub const NO_PROGRESS_TIMEOUT_NS: u64 = 20_000_000_000;
/// Getting this much closer to the current waypoint counts as progress, m.
pub const PROGRESS_DISTANCE: f64 = 0.1;

/// The map statistics of one second (`map_samples.csv`, bucketed into DESIGN §7's `series.csv`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapSample {
    pub stamp_ns: u64,
    /// Area of the cells observed at least once, m².
    pub known_area_m2: f64,
    /// Total binary entropy of the observed cells, bits (unknown cells are left out).
    pub entropy_bits: f64,
    /// Entropy of the known cells over their number (the paper's normalised entropy).
    pub normalized_entropy: f64,
    pub keyframes: u32,
    pub closures: u32,
}

/// One plan the node sent, as `plans.csv` lists it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanLogEntry {
    pub stamp_ns: u64,
    pub plan_id: u64,
    pub reason: PlanReason,
    /// The plan's goal in the map frame, m.
    pub goal: [f64; 2],
    /// The robot's map-frame pose when it was sent.
    pub robot: [f64; 3],
    pub waypoints: u32,
}

/// How often each stage turned an input down, for the run's report.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct StageErrors {
    pub slam: u64,
    pub explorer: u64,
    pub headings: u64,
    /// Camera frames or scans older than the state history.
    pub unposed: u64,
}

/// Progress towards the current waypoint, for the no-progress watchdog.
#[derive(Debug, Clone, Copy)]
struct Progress {
    plan_id: u64,
    waypoint: u32,
    best: f64,
    since_ns: u64,
}

/// The plan last sent, in the map frame, for level 3's target.
#[derive(Debug, Clone)]
struct SentPlan {
    id: u64,
    waypoints: Vec<Waypoint>,
    /// The waypoint the control node reported heading to.
    index: usize,
}

/// The exploring planner node.
pub struct ActivePlanner {
    odometry: OdometryFrame,
    slam: SlamBackend,
    explorer: Explorer,
    scan_odometry: ScanOdometry,
    tracker: ObstacleTracker,
    feature_params: FeatureParams,
    fix_sigma: f64,
    revisit_min_words: u32,
    scan_in: InputGate,
    state_in: InputGate,
    status_in: InputGate,
    camera_in: InputGate,
    counters: InputCounters,
    errors: StageErrors,
    last_error: Option<String>,
    /// The latest scan with the odometry-frame base pose it was taken at.
    scan: Option<(Scan, Pose2)>,
    plan: Option<SentPlan>,
    plan_id: u64,
    fixes_sent: u64,
    finished: Option<Finished>,
    series: Vec<MapSample>,
    plan_log: Vec<PlanLogEntry>,
    progress: Option<Progress>,
    stalls: u64,
    obstacle_schedule: Schedule,
    heading_schedule: Schedule,
    diagnostics_schedule: Schedule,
    stats_schedule: Schedule,
    seq: Sequences,
    last_stamp_ns: Option<u64>,
    outputs: PlannerOutputs,
}

#[derive(Debug, Clone, Copy, Default)]
struct Sequences {
    plan: u64,
    obstacles: u64,
    headings: u64,
    diagnostics: u64,
    icp: u64,
    fix: u64,
}

/// Why the exploring planner could not be built.
#[derive(Debug, thiserror::Error)]
pub enum ActivePlannerError {
    #[error("SLAM back end: {0}")]
    Slam(#[from] crate::slam::SlamError),
    #[error("explorer: {0}")]
    Explorer(#[from] crate::explore::ExploreError),
    #[error("scan odometry: {0}")]
    ScanOdometry(#[from] crate::scan_odometry::ScanOdometryError),
    #[error("obstacle tracker: {0}")]
    Obstacles(#[from] crate::obstacles::ObstacleError),
}

impl ActivePlanner {
    /// The node for a robot that starts at `start` [x, y, θ] in the control node's frame (the map
    /// is centred there); `seed` drives the explorer's random choices (revisits).
    pub fn new(config: &Config, start: [f64; 3], seed: u64) -> Result<Self, ActivePlannerError> {
        let exploration = &config.planner.exploration;
        Ok(Self {
            odometry: OdometryFrame::new(),
            slam: SlamBackend::new(config, start)?,
            explorer: Explorer::with_seed(config, seed)?,
            scan_odometry: ScanOdometry::new(config)?,
            tracker: ObstacleTracker::new(config)?,
            feature_params: FeatureParams {
                max_range: exploration.max_feature_distance,
                fov: exploration.fov_deg.to_radians(),
                bins: 360,
            },
            fix_sigma: config.planner.slam.fix_sigma,
            revisit_min_words: config.planner.recovery.revisit_min_words,
            scan_in: InputGate::default(),
            state_in: InputGate::default(),
            status_in: InputGate::default(),
            camera_in: InputGate::default(),
            counters: InputCounters::default(),
            errors: StageErrors::default(),
            last_error: None,
            scan: None,
            plan: None,
            plan_id: 0,
            fixes_sent: 0,
            finished: None,
            series: Vec::new(),
            plan_log: Vec::new(),
            progress: None,
            stalls: 0,
            obstacle_schedule: Schedule::hz(config.planner.obstacle_rate_hz),
            heading_schedule: Schedule::hz(exploration.feature_heading_rate_hz),
            diagnostics_schedule: Schedule::every(STATS_PERIOD_NS),
            stats_schedule: Schedule::every(STATS_PERIOD_NS),
            seq: Sequences::default(),
            last_stamp_ns: None,
            outputs: PlannerOutputs::default(),
        })
    }

    /// One step at `now_ns` (the executive's clock; a `now_ns` smaller than the last is treated
    /// as the last).
    pub fn step(&mut self, now_ns: u64, inputs: PlannerInputs<'_>) -> &PlannerOutputs {
        let now = self.last_stamp_ns.map_or(now_ns, |last| now_ns.max(last));
        self.last_stamp_ns = Some(now);
        self.outputs = PlannerOutputs::default();

        let mut latest_state = None;
        if let Some(state) = inputs.state
            && self.state_in.admit(state, &mut self.counters) == Admit::Accepted
        {
            self.odometry.push(state);
            latest_state = Some(state);
        }
        if let Some(scan) = inputs.scan
            && self.scan_in.admit(scan, &mut self.counters) == Admit::Accepted
        {
            self.on_scan(now, scan, latest_state);
        }
        let mut status = None;
        let mut stalled: Option<ControlStatus> = None;
        if let Some(s) = inputs.status
            && self.status_in.admit(s, &mut self.counters) == Admit::Accepted
        {
            if let Some(plan) = &mut self.plan
                && s.plan_id == plan.id
            {
                plan.index =
                    (s.waypoint_index as usize).min(plan.waypoints.len().saturating_sub(1));
            }
            stalled = self.watch_progress(now, s);
            status = Some(s);
        }
        let status = stalled.as_ref().or(status);
        if let Some(frame) = inputs.camera
            && self.camera_in.admit(frame, &mut self.counters) == Admit::Accepted
        {
            self.on_camera(now, frame);
        }

        self.explore(now, status);

        if self.obstacle_schedule.due(now) {
            let latest = self.odometry.latest();
            // The tracker works in the fix-free odometry frame, where scans posed before and
            // after a fix agree; the message goes out in the estimate's frame of the newest
            // state, named by its fix count (E = O + offset: O keeps E's heading).
            let pose = latest.map_or([0.0; 3], |p| p.odometry);
            let offset = latest.map_or([0.0; 2], |p| {
                [p.estimate[0] - p.odometry[0], p.estimate[1] - p.odometry[1]]
            });
            // The plan's waypoints still ahead, from the map frame into the odometry frame.
            let (ahead, to_estimate) = match (&self.plan, latest) {
                (Some(plan), Some(l)) => (
                    plan.waypoints.get(plan.index..).unwrap_or(&[]),
                    self.estimate_from_map(&l),
                ),
                _ => (&[][..], Pose2::new(0.0, 0.0, 0.0)),
            };
            let path = ahead.iter().map(|w| {
                let p = to_estimate.compose(&Pose2::new(w.position[0], w.position[1], 0.0));
                [p.x - offset[0], p.y - offset[1]]
            });
            let mut msg = self.tracker.obstacles(now, pose, path);
            let n = msg.count as usize;
            for o in msg.obstacles.iter_mut().take(n) {
                o.position = [o.position[0] + offset[0], o.position[1] + offset[1]];
            }
            msg.fixes = latest.map_or(0, |p| p.fixes);
            msg.header = next_header(now, &mut self.seq.obstacles);
            self.outputs.obstacles = Some(msg);
        }
        if self.heading_schedule.due(now) {
            let mut msg = self.level3_headings();
            msg.header = next_header(now, &mut self.seq.headings);
            self.outputs.headings = Some(msg);
        }
        if self.stats_schedule.due(now) {
            self.sample_map(now);
        }
        if self.diagnostics_schedule.due(now) {
            let header = next_header(now, &mut self.seq.diagnostics);
            self.outputs.diagnostics = Some(self.counters.diagnostics(header));
        }
        &self.outputs
    }

    /// The no-progress watchdog: `Some` (the status, as OSCILLATING) when the robot has been
    /// operating on the same waypoint for [`NO_PROGRESS_TIMEOUT_NS`] without getting
    /// [`PROGRESS_DISTANCE`] closer to it.
    fn watch_progress(&mut self, now: u64, s: &ControlStatus) -> Option<ControlStatus> {
        use publishers::msg::control::ControlState;
        if ControlState::from_wire(s.state) != Some(ControlState::Operating)
            || self.plan.as_ref().is_none_or(|p| p.id != s.plan_id)
            || !s.distance_to_waypoint.is_finite()
        {
            self.progress = None;
            return None;
        }
        let same = self
            .progress
            .is_some_and(|p| p.plan_id == s.plan_id && p.waypoint == s.waypoint_index);
        let progress = match &mut self.progress {
            Some(p) if same => p,
            _ => {
                self.progress = Some(Progress {
                    plan_id: s.plan_id,
                    waypoint: s.waypoint_index,
                    best: s.distance_to_waypoint,
                    since_ns: now,
                });
                return None;
            }
        };
        if s.distance_to_waypoint < progress.best - PROGRESS_DISTANCE {
            progress.best = s.distance_to_waypoint;
            progress.since_ns = now;
            return None;
        }
        if now.saturating_sub(progress.since_ns) < NO_PROGRESS_TIMEOUT_NS {
            return None;
        }
        progress.since_ns = now;
        self.stalls += 1;
        let mut stalled = *s;
        stalled.state = ControlState::Oscillating as u32;
        Some(stalled)
    }

    fn on_scan(&mut self, now: u64, scan: &Scan, state: Option<&State>) {
        let Some(pose) = self.odometry.at(scan.header.stamp_ns) else {
            self.errors.unposed += 1;
            return;
        };
        self.tracker.offer_scan(scan, pose.odometry);
        if let Some(mut icp) = self.scan_odometry.offer(scan, state) {
            icp.header = next_header(icp.header.stamp_ns.min(now), &mut self.seq.icp);
            self.outputs.icp = Some(icp);
        }
        self.scan = Some((*scan, pose.base()));
    }

    fn on_camera(&mut self, now: u64, frame: &CameraFrame) {
        let Some(pose) = self.odometry.at(frame.header.stamp_ns) else {
            self.errors.unposed += 1;
            return;
        };
        let input = FrameInput {
            stamp_ns: frame.header.stamp_ns,
            odometry: pose.sample(),
            camera_angle: pose.camera_angle,
            camera: frame,
            scan: self.scan.as_ref().map(|(s, p)| (s, *p)),
        };
        match self.slam.offer(&input) {
            Ok(outcome) if outcome.accepted > 0 => self.send_fix(now),
            Ok(_) => {}
            Err(e) => self.stage_error(|x| &mut x.slam, e.to_string()),
        }
    }

    /// `loc/fix`: where the map puts the base now.
    fn send_fix(&mut self, now: u64) {
        let Some(latest) = self.odometry.latest() else {
            return;
        };
        let map = self.map_pose(&latest);
        if !(map.x.abs() < MAX_COORD && map.y.abs() < MAX_COORD) {
            return;
        }
        let variance = self.fix_sigma * self.fix_sigma;
        let mut fix: LocFix = bytemuck::Zeroable::zeroed();
        fix.header = next_header(now, &mut self.seq.fix);
        fix.position = [map.x, map.y];
        fix.position_cov = [variance, 0.0, 0.0, variance];
        self.outputs.fix = Some(fix);
        self.odometry.fix_sent(now);
        self.fixes_sent += 1;
    }

    /// The base pose in the map frame.
    fn map_pose(&self, pose: &FramePose) -> Pose2 {
        self.slam.map_from_odometry().compose(&pose.base())
    }

    /// The transform from the map frame into the control node's frame at `pose`: E ∘ M⁻¹.
    fn estimate_from_map(&self, pose: &FramePose) -> Pose2 {
        let [x, y, theta] = pose.estimate;
        Pose2::new(x, y, theta).compose(&self.map_pose(pose).inverse())
    }

    fn explore(&mut self, now: u64, status: Option<&ControlStatus>) {
        if self.finished.is_some() {
            return;
        }
        let Some(latest) = self.odometry.latest() else {
            return;
        };
        let robot = self.map_pose(&latest);
        let wants_map = self.explorer.wants_map(now, status);
        let revisit: Vec<RevisitCandidate> = if wants_map {
            self.slam
                .keyframes()
                .filter(|k| k.words >= self.revisit_min_words as usize)
                .map(|k| RevisitCandidate {
                    id: k.id,
                    position: [k.pose.x, k.pose.y],
                    camera_heading: k.pose.theta,
                    words: u32::try_from(k.words).unwrap_or(u32::MAX),
                })
                .collect()
        } else {
            Vec::new()
        };
        // The costmap's laser layer: the latest scan's returns in the map frame.
        let laser: Vec<[f64; 2]> = match (&self.scan, wants_map) {
            (Some((scan, pose)), true) => {
                let at = self.slam.map_from_odometry().compose(pose);
                ScanPoints::from_scan(scan)
                    .as_slice()
                    .iter()
                    .map(|p| crate::loops::rigid::apply(&at, *p))
                    .collect()
            }
            _ => Vec::new(),
        };
        let grid = if wants_map {
            match self.slam.grid(now, false) {
                Ok(grid) => grid,
                Err(e) => {
                    self.stage_error(|x| &mut x.slam, e.to_string());
                    return;
                }
            }
        } else {
            self.slam.current_grid()
        };
        let inputs = ExplorerInputs {
            now_ns: now,
            grid,
            robot: [robot.x, robot.y, robot.theta],
            camera_heading: model::angle::wrap(robot.theta + latest.camera_angle),
            status,
            revisit: &revisit,
            laser: &laser,
        };
        match self.explorer.step(&inputs) {
            Ok(out) => {
                if let Some(request) = out.plan {
                    self.send_plan(now, &latest, request);
                }
                if let Some(finished) = out.finished {
                    self.finished = Some(finished);
                }
            }
            Err(e) => self.stage_error(|x| &mut x.explorer, e.to_string()),
        }
    }

    fn send_plan(&mut self, now: u64, latest: &FramePose, request: PlanRequest) {
        let to_estimate = self.estimate_from_map(latest);
        let mut plan: Plan = bytemuck::Zeroable::zeroed();
        let n = request.waypoints.len().min(PLAN_MAX_WAYPOINTS);
        if n == 0 {
            return;
        }
        for (slot, w) in plan.waypoints.iter_mut().zip(&request.waypoints[..n]) {
            let p = to_estimate.compose(&Pose2::new(w.position[0], w.position[1], w.heading));
            *slot = Waypoint {
                position: [p.x, p.y],
                heading: model::angle::wrap(p.theta),
                must_reach_heading: w.must_reach_heading,
                reserved: 0,
            };
        }
        self.plan_id += 1;
        plan.plan_id = self.plan_id;
        plan.count = n as u32;
        plan.header = next_header(now, &mut self.seq.plan);
        if plan.validate().is_err() {
            self.stage_error(|x| &mut x.explorer, "a plan failed validation".to_owned());
            return;
        }
        self.explorer.plan_sent(self.plan_id);
        let robot = self.map_pose(latest);
        self.plan_log.push(PlanLogEntry {
            stamp_ns: now,
            plan_id: self.plan_id,
            reason: request.reason,
            goal: request.goal,
            robot: [robot.x, robot.y, robot.theta],
            waypoints: n as u32,
        });
        self.plan = Some(SentPlan {
            id: self.plan_id,
            waypoints: request.waypoints[..n].to_vec(),
            index: 0,
        });
        self.outputs.plan = Some(plan);
    }

    fn level3_headings(&mut self) -> Headings {
        let empty: Headings = bytemuck::Zeroable::zeroed();
        let (Some(plan), Some(latest)) = (&self.plan, self.odometry.latest()) else {
            return empty;
        };
        let Some(target) = plan.waypoints.get(plan.index) else {
            return empty;
        };
        let features: Vec<MappedFeature> = self.slam.last_keyframe_features().collect();
        if features.is_empty() {
            return empty;
        }
        let rotation = self.estimate_from_map(&latest).theta;
        match feature_headings(
            target.position,
            &features,
            self.slam.current_grid(),
            self.feature_params,
        ) {
            Ok(mut msg) => {
                let n = (msg.count as usize).min(MAX_HEADINGS);
                for h in &mut msg.headings[..n] {
                    *h = model::angle::wrap(*h + rotation);
                }
                msg
            }
            Err(e) => {
                self.stage_error(|x| &mut x.headings, e.to_string());
                empty
            }
        }
    }

    fn sample_map(&mut self, now: u64) {
        let grid = self.slam.current_grid();
        let (visual, proximity) = self.slam.accepted_closures();
        self.series.push(MapSample {
            stamp_ns: now,
            known_area_m2: grid.known_area_m2(),
            entropy_bits: grid.entropy_sum(),
            normalized_entropy: grid.normalized_entropy(),
            keyframes: self.slam.keyframes().count() as u32,
            closures: visual + proximity,
        });
    }

    fn stage_error(&mut self, counter: impl FnOnce(&mut StageErrors) -> &mut u64, message: String) {
        *counter(&mut self.errors) += 1;
        self.last_error = Some(message);
    }

    /// What the last [`step`](Self::step) returned.
    pub fn outputs(&self) -> &PlannerOutputs {
        &self.outputs
    }

    /// Why exploration ended, once it has.
    pub fn finished(&self) -> Option<Finished> {
        self.finished
    }

    /// Every plan sent.
    pub fn plan_log(&self) -> &[PlanLogEntry] {
        &self.plan_log
    }

    /// The map statistics, one per second.
    pub fn series(&self) -> &[MapSample] {
        &self.series
    }

    pub fn slam(&self) -> &SlamBackend {
        &self.slam
    }

    /// The SLAM back end, e.g. to force a final re-assembly of the map.
    pub fn slam_mut(&mut self) -> &mut SlamBackend {
        &mut self.slam
    }

    pub fn explorer(&self) -> &Explorer {
        &self.explorer
    }

    pub fn counters(&self) -> InputCounters {
        self.counters
    }

    pub fn stage_errors(&self) -> StageErrors {
        self.errors
    }

    /// The message of the last stage error, if any.
    pub fn last_error(&self) -> Option<&str> {
        self.last_error.as_deref()
    }

    /// Plans sent so far.
    pub fn plans_sent(&self) -> u64 {
        self.plan_id
    }

    /// Times the no-progress watchdog reported a stall to the explorer.
    pub fn stalls(&self) -> u64 {
        self.stalls
    }

    /// `loc/fix` messages sent so far.
    pub fn fixes_sent(&self) -> u64 {
        self.fixes_sent
    }
}
