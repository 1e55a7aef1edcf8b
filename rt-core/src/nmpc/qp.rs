//! The persistent Clarabel solver over the NMPC's QP: built once on the fixed patterns, then fed new
//! values with `update_*` and stopped early through its termination callback.
//!
//! Clarabel facts this relies on (nmpc-notes §2.1–§2.2): P is passed upper-triangular; matrices are
//! built with `CscMatrix::new` so that stored zeros stay in the pattern; presolve and zero dropping
//! are off, otherwise `update_*` is refused; equilibration is computed once, in `new`; there is no
//! warm start, each `solve` starts from its own initial point; `solve_time`/`time_limit` are wrong
//! for a reused solver, so the wall deadline goes through the callback instead.

use std::sync::{Arc, Mutex, MutexGuard};

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultInfo, DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus,
};

use super::budget::{Gate, Stop, WallDeadline};
use super::layout::Layout;
use super::problem::QpData;
use super::settings::{NmpcError, QpOptions};

/// How one QP solve ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum QpStatus {
    /// Solved (or solved to Clarabel's reduced accuracy): the step is usable.
    Solved,
    /// Stopped by the deadline or the iteration budget: the iterate is not a solution.
    Stopped(Stop),
    /// Anything else (infeasible, iteration cap, numerical trouble); Clarabel's status says which.
    Failed(SolverStatus),
}

/// Result of one QP solve.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct QpOutcome {
    pub status: QpStatus,
    /// Interior-point iterations performed.
    pub iterations: u32,
}

/// A Clarabel solver kept for the NMPC's lifetime.
pub struct QpSolver {
    solver: DefaultSolver<f64>,
    /// Shared with the termination callback, which must be `FnMut + Send + Sync + 'static`.
    gate: Arc<Mutex<Gate>>,
}

fn lock(gate: &Mutex<Gate>) -> MutexGuard<'_, Gate> {
    // Only this thread ever holds the lock and nothing panics while holding it; a poisoned gate
    // still holds plain data.
    gate.lock().unwrap_or_else(|e| e.into_inner())
}

impl QpSolver {
    /// Builds the solver on `layout`'s patterns with `data`'s values, which also fix Clarabel's
    /// equilibration: pass a representative QP, not an all-zero one.
    pub fn new(layout: &Layout, data: &QpData, options: &QpOptions) -> Result<Self, NmpcError> {
        let (pc, pr) = layout.p_pattern();
        let p = CscMatrix::new(
            layout.n(),
            layout.n(),
            pc.to_vec(),
            pr.to_vec(),
            data.p.clone(),
        );
        let (ac, ar) = layout.a_pattern();
        let a = CscMatrix::new(
            layout.m(),
            layout.n(),
            ac.to_vec(),
            ar.to_vec(),
            data.a.clone(),
        );
        let settings = DefaultSettingsBuilder::default()
            .verbose(false)
            .presolve_enable(false)
            .input_sparse_dropzeros(false)
            .max_iter(options.max_iterations)
            .equilibrate_enable(options.equilibrate)
            .iterative_refinement_enable(options.refinement_steps > 0)
            .iterative_refinement_max_iter(options.refinement_steps)
            .tol_gap_abs(options.tolerance)
            .tol_gap_rel(options.tolerance)
            .tol_feas(options.tolerance)
            .build()
            .map_err(|e| NmpcError::SolverSetup(e.to_string()))?;
        let mut solver = DefaultSolver::new(&p, &data.q, &a, &data.b, layout.cones(), settings)
            .map_err(|e| NmpcError::SolverSetup(e.to_string()))?;
        if !solver.is_data_update_allowed() {
            return Err(NmpcError::SolverSetup(
                "Clarabel changed the problem structure; data updates are refused".into(),
            ));
        }
        let gate = Arc::new(Mutex::new(Gate::default()));
        let shared = Arc::clone(&gate);
        solver.set_termination_callback(move |info: &DefaultInfo<f64>| {
            lock(&shared).should_stop(info.iterations)
        });
        Ok(QpSolver { solver, gate })
    }

    /// Overwrites P, q, A and b with `data`'s values (same patterns); no allocation of ours.
    pub fn update(&mut self, data: &QpData) -> Result<(), NmpcError> {
        let fail = |e: clarabel::solver::DataUpdateError| NmpcError::SolverSetup(e.to_string());
        self.solver.update_P(&data.p).map_err(fail)?;
        self.solver.update_q(&data.q).map_err(fail)?;
        self.solver.update_A(&data.a).map_err(fail)?;
        self.solver.update_b(&data.b).map_err(fail)
    }

    /// Solves the current QP. `remaining` (≥ 1) caps this QP's iterations, `wall` stops it once the
    /// deadline passed (after at least one iteration; see [`Gate::should_stop`]).
    pub fn solve(&mut self, remaining: Option<u32>, wall: Option<WallDeadline>) -> QpOutcome {
        *lock(&self.gate) = Gate {
            remaining,
            wall,
            stopped: None,
        };
        self.solver.solve();
        let stopped = lock(&self.gate).stopped;
        let solution = &self.solver.solution;
        let status = match solution.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => QpStatus::Solved,
            SolverStatus::CallbackTerminated => {
                QpStatus::Stopped(stopped.unwrap_or(Stop::Deadline))
            }
            other => QpStatus::Failed(other),
        };
        QpOutcome {
            status,
            iterations: solution.iterations,
        }
    }

    /// Nonzeros of the KKT matrix and of its LDLᵀ factor (for diagnostics and sizing).
    pub fn kkt_nonzeros(&self) -> (usize, usize) {
        let info = &self.solver.info.linsolver;
        (info.nnzA, info.nnzL)
    }

    /// Clarabel's status of the last solve (for diagnostics).
    pub fn clarabel_status(&self) -> SolverStatus {
        self.solver.solution.status
    }

    /// The primal solution Δz of the last solve.
    pub fn primal(&self) -> &[f64] {
        &self.solver.solution.x
    }

    /// The constraint multipliers of the last solve (Clarabel's z, one per row).
    pub fn dual(&self) -> &[f64] {
        &self.solver.solution.z
    }
}

/// Heap allocations Clarabel 0.11 makes per `solve()` on a persistent solver (it rebuilds its timer
/// tree); its `update_*` calls make none. The only allocation a control tick is allowed, per QP
/// started; `tests/nmpc_alloc.rs` measures it against a bare solver and fails if Clarabel changes.
pub const CLARABEL_ALLOCATIONS_PER_SOLVE: u64 = 1;
