//! How long one solve may run: a total interior-point iteration budget (for deterministic replay)
//! and a wall-clock deadline read through a caller-given clock, and the stop rule the QP solver's
//! termination callback applies.
//!
//! The NMPC reads no clock itself (DESIGN §2): the caller hands in `now_ns`, and only the
//! termination callback calls it, once per interior-point iteration.
//!
//! Replay contract: a run whose deadline fired after k interior-point iterations in total, replayed
//! with `max_ipm_iterations = Some(k)`, stops at the same iteration of the same QP. Clarabel calls
//! the callback at the top of each iteration, before its own convergence test; so the rule below
//! never stops a QP at iteration 0 on the deadline, and a budget never leaves a QP 0 iterations
//! (the SQP loop then stops before starting it). Without those two rules a deadline at the very
//! start of QP j and a budget ending exactly at QP j−1's last iteration would count the same k
//! but stop in different places.

/// The wall-clock deadline of one solve.
#[derive(Clone, Copy, Debug)]
pub struct WallDeadline {
    /// The caller's monotonic clock, ns.
    pub now_ns: fn() -> u64,
    /// Stop once `now_ns()` reaches this.
    pub deadline_ns: u64,
}

/// Limits on one solve; both `None` = run every SQP iteration and QP to its own caps.
#[derive(Clone, Copy, Debug, Default)]
pub struct SolveBudget {
    /// Interior-point iterations in total across the solve's QPs.
    pub max_ipm_iterations: Option<u32>,
    /// Wall-clock deadline.
    pub wall: Option<WallDeadline>,
    /// The iteration budget replays a solve the wall deadline cut: a stop at the budget is
    /// reported as that deadline's (`FailureKind::Deadline`, `deadline_cut`), so that the replayed
    /// solution is bit-identical to the recorded one, status included.
    pub replays_deadline: bool,
}

impl SolveBudget {
    /// No limits beyond the settings' iteration caps.
    pub const UNLIMITED: SolveBudget = SolveBudget {
        max_ipm_iterations: None,
        wall: None,
        replays_deadline: false,
    };
}

/// Why the callback stopped a QP.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stop {
    /// The wall deadline passed.
    Deadline,
    /// The interior-point iteration budget is used up.
    IpmBudget,
}

/// What the termination callback knows for the QP being solved; set before each QP.
#[derive(Clone, Copy, Debug, Default)]
pub struct Gate {
    /// Iterations this QP may still take (≥ 1 when set).
    pub remaining: Option<u32>,
    /// The solve's wall deadline.
    pub wall: Option<WallDeadline>,
    /// Set by the callback when it stops the QP.
    pub stopped: Option<Stop>,
}

impl Gate {
    /// The callback's rule at the top of iteration `iterations + 1`: stop when the budget is spent,
    /// or, once at least one iteration ran, when the deadline has passed.
    pub fn should_stop(&mut self, iterations: u32) -> bool {
        if let Some(remaining) = self.remaining
            && iterations >= remaining
        {
            self.stopped = Some(Stop::IpmBudget);
            return true;
        }
        if let Some(wall) = self.wall
            && iterations >= 1
            && (wall.now_ns)() >= wall.deadline_ns
        {
            self.stopped = Some(Stop::Deadline);
            return true;
        }
        false
    }
}
