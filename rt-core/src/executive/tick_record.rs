//! What one executed tick did, as a plain `#[repr(C)]` record: the recorder writes it after the
//! tick's inputs and outputs (topic `rt/tick`), the test hook sees it, and a replay reads from it
//! the node's `now`, the mode and the NMPC's interior-point count (to reproduce a deadline cut with
//! `SolveBudget::max_ipm_iterations`).

use bytemuck::{Pod, Zeroable};

use crate::nmpc::{FailureKind, NmpcSolution, SolveStatus};

use super::latency::INPUT_COUNT;
use super::miss_policy::Mode;
use super::published::DiagnosticsCounts;

/// The recorder topic of tick records.
pub const TICK_TOPIC: &str = "rt/tick";
/// The recorder type name of [`TickRecord`].
pub const TICK_TYPE_NAME: &str = "swivel.rt.TickRecord";

/// [`TickRecord::solve_status`] when the NMPC did not run (no plan, stale inputs, holding still).
pub const SOLVE_NONE: u32 = 0;
/// [`TickRecord::solve_status`]: converged.
pub const SOLVE_CONVERGED: u32 = 1;
/// [`TickRecord::solve_status`]: every SQP iteration ran.
pub const SOLVE_SQP_CAP: u32 = 2;
/// [`TickRecord::solve_status`] of a fallback: this plus the [`FailureKind`]'s index
/// (QpFailed 0, Deadline 1, IpmIterationBudget 2, NonFiniteInput 3, NoPreviousPlan 4).
pub const SOLVE_FALLBACK: u32 = 10;

/// One executed tick. Times are `CLOCK_MONOTONIC` ns.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct TickRecord {
    /// Ticks executed before this one (0 for the first).
    pub tick: u64,
    /// Index of the release this tick ran for (t0 + index·period).
    pub release_index: u64,
    /// The release time.
    pub release_ns: u64,
    /// When the loop woke for it.
    pub wake_ns: u64,
    /// The `now` handed to the node (read once every subscriber was drained).
    pub node_now_ns: u64,
    /// The node's `estimate`, ns.
    pub estimation_ns: u64,
    /// The node's `control` (NMPC half), ns.
    pub nmpc_ns: u64,
    /// Wake-up to end of tick, ns.
    pub total_ns: u64,
    /// End of the tick's work (publish and record included).
    pub end_ns: u64,
    /// Releases skipped between the previous executed tick and this one.
    pub skipped_before: u64,
    /// Consecutive misses before this tick (what chose its mode).
    pub misses_before: u64,
    /// The NMPC's wall deadline this tick (0 if it did not run).
    pub nmpc_deadline_ns: u64,
    /// [`Mode`] as u32.
    pub mode: u32,
    /// 1 if the tick ended after the next release.
    pub missed: u32,
    /// QPs the NMPC started (0 if it did not run).
    pub sqp_iterations: u32,
    /// Interior-point iterations the NMPC performed in total.
    pub ipm_iterations: u32,
    /// How the NMPC ended: [`SOLVE_NONE`], [`SOLVE_CONVERGED`], [`SOLVE_SQP_CAP`] or
    /// [`SOLVE_FALLBACK`] + kind.
    pub solve_status: u32,
    /// 1 if the wall deadline stopped the NMPC.
    pub deadline_cut: u32,
    /// Messages taken per input, in `latency::INPUTS` order.
    pub taken: [u32; INPUT_COUNT],
    /// Messages the tick published (`cmd/motors`, `state`, `control/status`, and `diagnostics`
    /// once a second).
    pub sent: u32,
    /// The published command: three wheel rates and the joint rate, rad/s.
    pub command: [f64; 4],
    /// The executive's counts this tick's diagnostics carry (if it published diagnostics): they
    /// come from the transport and the clock, not from the node's inputs, so a replay takes them
    /// from here.
    pub counts: DiagnosticsCounts,
}

impl TickRecord {
    pub fn mode(&self) -> Mode {
        match self.mode {
            0 => Mode::Normal,
            1 => Mode::Hold,
            _ => Mode::SafeStop,
        }
    }

    /// The NMPC budget under which a replay of this tick stops where the recorded solve stopped: a
    /// solve the wall deadline cut after k interior-point iterations is given exactly k, reported
    /// as the deadline's stop (see [`budget`](crate::nmpc::budget)); any other runs unbounded, as
    /// lockstep ticks do.
    pub fn replay_budget(&self) -> crate::nmpc::SolveBudget {
        let cut = self.deadline_cut != 0;
        crate::nmpc::SolveBudget {
            max_ipm_iterations: cut.then_some(self.ipm_iterations),
            wall: None,
            replays_deadline: cut,
        }
    }

    /// Sets the NMPC fields from this tick's solve.
    pub fn set_solve(&mut self, solve: Option<&NmpcSolution>) {
        let Some(s) = solve else {
            self.solve_status = SOLVE_NONE;
            return;
        };
        self.sqp_iterations = s.sqp_iterations;
        self.ipm_iterations = s.ipm_iterations;
        self.solve_status = match s.status {
            SolveStatus::Converged => SOLVE_CONVERGED,
            SolveStatus::SqpIterationCap => SOLVE_SQP_CAP,
            SolveStatus::Fallback(kind) => {
                SOLVE_FALLBACK
                    + match kind {
                        FailureKind::QpFailed => 0,
                        FailureKind::Deadline => 1,
                        FailureKind::IpmIterationBudget => 2,
                        FailureKind::NonFiniteInput => 3,
                        FailureKind::NoPreviousPlan => 4,
                    }
            }
        };
        self.deadline_cut = u32::from(s.deadline_cut);
    }
}
