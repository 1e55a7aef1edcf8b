//! The failure ladder of iRotate's `mpcStateCallback` (reference §3.5): what an OSCILLATING or
//! INVALID report leads to, from skipping a waypoint up to the emergency, as a pure function of
//! the counters.
//!
//! The reference's ladder, for failure number `failed` (counted until a plan is reached):
//! - `failed` < `max_failures`: a new goal with `filter_last` if the robot is at the plan's last
//!   waypoint; a skip to the next waypoint if it oscillates within 0.5 m of the current one; else
//!   a replan to the same goal, and a new goal once there have been more than `max_replans`.
//! - otherwise: a new goal with `filter_last`, or the emergency if `filter_last` is already set.
//!
//! The reference also cleared the costmaps and slept 3 s per failure; here the control node keeps
//! its own obstacles, and the plan interval limits how fast failures can follow each other.

/// The ladder's counters.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Ladder {
    /// Failures since a plan was last reached.
    pub failed: u32,
    /// Replans to the current goal.
    pub replans: u32,
    /// Replans to the current goal that found no path.
    pub failed_replans: u32,
    /// The next new goal keeps 1 m (not 0.5 m) from the previous plan's end; set, a further
    /// ladder-made new goal becomes the emergency.
    pub filter_last: bool,
}

/// What a failure leads to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rung {
    Skip,
    Replan,
    NewGoal,
    Emergency,
}

/// Where the robot was when it failed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FailureAt {
    /// It was heading to the plan's last waypoint.
    pub at_last: bool,
    /// It was within `SKIP_DISTANCE` of its current waypoint.
    pub near_waypoint: bool,
}

impl Ladder {
    /// The counters after one more failure, and what to do about it.
    pub fn on_failure(self, at: FailureAt, max_failures: u32, max_replans: u32) -> (Self, Rung) {
        let mut next = self;
        next.failed = next.failed.saturating_add(1);
        if next.failed < max_failures {
            if at.at_last {
                next.filter_last = true;
                (next, Rung::NewGoal)
            } else if at.near_waypoint {
                (next, Rung::Skip)
            } else {
                next.replans = next.replans.saturating_add(1);
                if next.replans > max_replans {
                    (next, Rung::NewGoal)
                } else {
                    (next, Rung::Replan)
                }
            }
        } else if next.filter_last {
            (next, Rung::Emergency)
        } else {
            next.filter_last = true;
            (next, Rung::NewGoal)
        }
    }

    /// The counters after a replan found no path, and whether to give the goal up (a new goal with
    /// `filter_last`, reference "5 failed replans trigger a new goal with `filter_last`").
    pub fn on_failed_replan(self, max_failures: u32) -> (Self, bool) {
        let mut next = self;
        next.failed_replans = next.failed_replans.saturating_add(1);
        if next.failed_replans >= max_failures {
            next.filter_last = true;
            (next, true)
        } else {
            (next, false)
        }
    }

    /// A new goal was planned: its replans start from zero; `failed` and `filter_last` remain, so
    /// that repeated failures still climb towards the emergency.
    pub fn on_new_goal(self) -> Self {
        Self {
            replans: 0,
            failed_replans: 0,
            ..self
        }
    }
}
