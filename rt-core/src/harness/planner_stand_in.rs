//! What the harness sends in place of the planner: the course's plan once, its obstacles and
//! feature headings at 10 Hz, and true position fixes at 1 Hz standing in for SLAM's loop closures.

use publishers::Header;
use publishers::msg::localization::LocFix;
use publishers::msg::plan::{Headings, Obstacles, Plan};

use super::course::Course;

/// Period of the headings and obstacles, ns (10 Hz, the planner's rate).
const PLANNER_PERIOD_NS: u64 = 100_000_000;

/// Period of the position fixes, ns (1 Hz).
const FIX_PERIOD_NS: u64 = 1_000_000_000;

/// Standard deviation the fixes claim, m: what a good loop closure gives.
const FIX_SIGMA: f64 = 0.02;

/// Without SLAM the odometry-only pose covariance grows without bound, and the control node pulls
/// obstacles towards the robot by it (the reference's covariance radius): the planner's
/// loop-closure fixes are what bound it in a real run, so the stand-in sends true positions.
pub struct PlannerStandIn {
    course: Course,
    plan: Plan,
    plan_sent: bool,
    headings: Headings,
    obstacles: Obstacles,
    planner_seq: u64,
    next_planner_ns: u64,
    fix: LocFix,
    next_fix_ns: u64,
}

/// The messages due at one instant.
#[derive(Debug, Clone, Copy, Default)]
pub struct StandInMessages<'a> {
    pub plan: Option<&'a Plan>,
    pub headings: Option<&'a Headings>,
    pub obstacles: Option<&'a Obstacles>,
    pub fix: Option<&'a LocFix>,
}

impl PlannerStandIn {
    /// Follows `laps` laps of `course`'s route, a waypoint every 2 m.
    pub fn new(course: Course, laps: usize) -> Self {
        let plan = course.plan(1, laps, 2.0);
        Self {
            course,
            plan,
            plan_sent: false,
            headings: bytemuck::Zeroable::zeroed(),
            obstacles: bytemuck::Zeroable::zeroed(),
            planner_seq: 0,
            next_planner_ns: 0,
            fix: bytemuck::Zeroable::zeroed(),
            next_fix_ns: FIX_PERIOD_NS,
        }
    }

    pub fn course(&self) -> &Course {
        &self.course
    }

    /// What is due at schedule time `t_ns` (time since the start), stamped `stamp_ns`, for a robot
    /// truly at `robot_xy`.
    pub fn step(&mut self, t_ns: u64, stamp_ns: u64, robot_xy: [f64; 2]) -> StandInMessages<'_> {
        let plan_due = !self.plan_sent;
        if plan_due {
            self.plan_sent = true;
            self.plan.header = Header { stamp_ns, seq: 1 };
        }
        let planner_due = t_ns >= self.next_planner_ns;
        if planner_due {
            self.next_planner_ns = t_ns + PLANNER_PERIOD_NS;
            self.planner_seq += 1;
            let header = Header {
                stamp_ns,
                seq: self.planner_seq,
            };
            self.obstacles = self.course.obstacles(header, robot_xy);
            self.headings = self.course.headings(header, robot_xy);
        }
        let fix_due = t_ns >= self.next_fix_ns;
        if fix_due {
            self.next_fix_ns = t_ns + FIX_PERIOD_NS;
            self.fix.header = Header {
                stamp_ns,
                seq: self.fix.header.seq + 1,
            };
            self.fix.position = robot_xy;
            self.fix.position_cov = [FIX_SIGMA * FIX_SIGMA, 0.0, 0.0, FIX_SIGMA * FIX_SIGMA];
        }
        // The posts are in the world frame, which the fixes pull the estimate to, so they are in
        // the estimate's frame after every fix sent so far: name that one (State::fixes counts
        // fused fixes, and the node takes a tick's fix before its obstacles).
        self.obstacles.fixes = self.fix.header.seq as u32;
        StandInMessages {
            plan: plan_due.then_some(&self.plan),
            headings: planner_due.then_some(&self.headings),
            obstacles: planner_due.then_some(&self.obstacles),
            fix: fix_due.then_some(&self.fix),
        }
    }
}
