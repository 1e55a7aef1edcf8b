//! The NMPC itself: the Gauss-Newton SQP/RTI loop over the persistent QP solver, the warm start
//! from the shifted previous plan, and the fallback when a solve fails or runs out of time.
//!
//! One `solve` (reference §2.2): shift the plan by one solve period; linearise around it with x₀
//! the measurement; solve the QP; take its step, shortened by a line search; repeat up to
//! `max_sqp_iterations` times, stopping once the KKT value ([`kkt`](super::kkt)) is below
//! `kkt_tolerance`. One iteration is the real-time iteration (RTI).
//!
//! The line search departs from the reference, whose ACADO RTI took the full Gauss-Newton step
//! (§2.1–2.2). Full steps do not converge when the residuals are large: Gauss-Newton drops the
//! residuals' curvature, here that of the positions in the robot yaw θ (driving at 1 m/s while θ
//! turns by up to 2 rad over the horizon). When a waypoint 6.4 m away with ψ* = −π/2 arrived in
//! `apartment_tour` (12.33 s), the iterates cycled between two plans, one turning the base
//! (ω_r = −1, ω_c = 0) and one the camera (ω_r = 0, ω_c = −1), the KKT value ≈ 1.6e4 at every
//! iteration; with 5 iterations per tick each solve ended on the other plan and warm-started the
//! next tick from it, so `cmd/motors` alternated every tick for 2.5 s (`tests/nmpc_chatter.rs`).
//! So each step is α·Δz with the largest α in 1, ½, ¼, … that decreases the ℓ1 exact-penalty merit
//! function ([`merit`](super::problem::merit): the cost plus the penalty times the gaps and
//! obstacle violations) by Armijo's rule (Nocedal & Wright, *Numerical Optimization*, §18.3). Near
//! convergence the full step passes, so a converging solve is the reference's RTI.
//!
//! Failures never panic and always give a finite control within the limits (`Fallback`). As the
//! reference (original-implementation.md §2.2 "Solve": on NaN or status ≠ 0 it re-initialises and
//! **publishes zero**), a failure commands zero unless this tick produced a usable plan:
//! - A non-finite input commands zero and leaves the plan as shifted (the next good input warm
//!   starts from it).
//! - A failed QP (infeasible, `qp_max_iterations` reached, numerical trouble) commands zero, and
//!   the next solve starts cold (u = 0, all states x₀; the reference re-initialised the same way),
//!   since the plan may be what made the QP fail. The shifted previous plan is not applied: it was
//!   solved against older obstacles and may be what drives the robot into one (issue 16 measured
//!   the old rule, "previous plan's first control for up to 1 s", among the causes of contacts).
//! - A deadline or a spent iteration budget interrupts a QP: its iterate is discarded (an early
//!   interior-point iterate is not feasible), but the SQP iterations completed before it become
//!   the plan, and the command is that plan's first control: a QP solved this tick, against this
//!   tick's obstacles, is a usable plan. With no completed iteration the command is zero. Keeping
//!   the completed iterations lets a cold start that needs more than one tick's deadline finish
//!   over several ticks instead of starting over at each. A replay under the iteration budget
//!   stops at the same place and so reproduces the command and everything carried into later
//!   solves bit for bit ([`budget`](super::budget)).

use super::budget::{SolveBudget, Stop};
use super::dynamics::{NX, Vec4, rk4};
use super::kkt::kkt_value;
use super::layout::Layout;
use super::limits::Limits;
use super::plan::Plan;
use super::problem::{COST_SCALE, QpData, Targets, merit};
use super::qp::{QpSolver, QpStatus};
use super::residuals::yaw_ramp;
use super::settings::{MAX_OBSTACLES, NmpcError, NmpcSettings};

/// Halvings of the step the line search tries before it takes the smallest one, α = 2⁻⁶.
const LINE_SEARCH_HALVINGS: u32 = 6;

/// Armijo's constant: the fraction of the predicted merit decrease a step must achieve.
const ARMIJO: f64 = 1e-4;

/// An obstacle point in the world (odom) frame; moving ones are predicted p + v·k·dt at stage k.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ObstaclePoint {
    /// m.
    pub position: [f64; 2],
    /// m/s.
    pub velocity: [f64; 2],
}

/// What one solve steers from and to.
#[derive(Clone, Copy, Debug)]
pub struct NmpcInput<'a> {
    /// x, y, θ (robot yaw), ψ_c = θ + γ (camera world yaw); any 2π branch.
    pub state: [f64; 4],
    /// The current waypoint's position.
    pub goal: [f64; 2],
    /// ψ*, the camera world-heading reference; any branch (the residual is wrapped).
    pub heading_ref: f64,
    /// At most [`MAX_OBSTACLES`] points, selected by the caller; fewer = the rest inactive.
    pub obstacles: &'a [ObstaclePoint],
    /// Current minimum obstacle distance, m (> 0).
    pub min_dist: f64,
    /// Current obstacle weight (≥ 0).
    pub q_obs: f64,
}

/// Why a solve failed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum FailureKind {
    /// A QP was infeasible, hit `qp_max_iterations`, or failed numerically.
    QpFailed,
    /// The wall deadline passed during a QP.
    Deadline,
    /// The interior-point iteration budget ran out.
    IpmIterationBudget,
    /// The input is unusable: a NaN or infinity, min_dist ≤ 0, q_obs < 0, or more than
    /// [`MAX_OBSTACLES`] obstacles.
    NonFiniteInput,
    /// The solve failed (any reason but the input) and there is no plan to fall back on: after
    /// `new`/`reset`, or once N stages of consecutive fallbacks used the plan up. u0 is zero.
    NoPreviousPlan,
}

/// How a solve ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum SolveStatus {
    /// The KKT value fell below the tolerance.
    Converged,
    /// Every SQP iteration ran and all QPs solved; the last iterate is used.
    SqpIterationCap,
    /// The solve failed: u0 is zero, or, for a deadline or budget stop after completed SQP
    /// iterations, the first control of the plan they made (see the module doc).
    Fallback(FailureKind),
}

/// The result of one solve.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct NmpcSolution {
    /// v_x, v_y (body, m/s), ω_r, ω_c (joint rate relative to the base, rad/s); always finite and
    /// within the limits.
    pub u0: [f64; 4],
    pub status: SolveStatus,
    /// QPs started in this solve.
    pub sqp_iterations: u32,
    /// Interior-point iterations performed in total, including a stopped QP's.
    pub ipm_iterations: u32,
    /// KKT value of the last completed SQP iteration (0 if none completed); finite, ≥ 0.
    pub kkt: f64,
    /// The wall deadline stopped the solve. The status does not always say so: without a previous
    /// plan a stopped solve reports `NoPreviousPlan`.
    pub deadline_cut: bool,
}

/// The camera-heading NMPC.
pub struct Nmpc {
    settings: NmpcSettings,
    layout: Layout,
    data: QpData,
    qp: QpSolver,
    /// The plan of the last successful solve, shifted at the start of each solve.
    plan: Plan,
    /// The SQP iterate of the solve in progress.
    work: Plan,
    /// Start the next solve cold even if a plan exists.
    cold_next: bool,
    /// Robot-yaw reference per stage.
    ramp: Vec<f64>,
    /// The line search's trial iterate (scratch; nothing carried between solves).
    trial: Plan,
}

/// What an [`Nmpc`] carries from one solve to the next (the warm start), borrowed for a snapshot.
/// Everything else in it is rebuilt from the settings: the layout, the Clarabel solver (which
/// keeps no iterate between solves) and the QP values (refilled before every QP).
#[derive(serde::Serialize)]
pub struct NmpcWarmRef<'a> {
    plan: &'a Plan,
    work: &'a Plan,
    cold_next: bool,
    ramp: &'a [f64],
}

/// An owned [`NmpcWarmRef`], read back from a snapshot.
#[derive(serde::Deserialize)]
pub struct NmpcWarm {
    plan: Plan,
    work: Plan,
    cold_next: bool,
    ramp: Vec<f64>,
}

/// How much nearer than it is now a point already inside min_dist may come over the horizon, m:
/// 0.1 mm, so that a plan that keeps still is strictly inside the linearised constraint. Every
/// solve measures "now" again, so this is also the creep allowed towards such a point per 0.1 s
/// stage: 1 mm/s. At 1 mm (1 cm/s) a robot working back and forth along a wall for 20 s crept
/// from min_dist into contact (issue 16, small house oc seed 6; docs/motion.md).
pub const CLEARANCE_GIVE: f64 = 1e-4;

/// The smallest distance each obstacle point of `input` may come to, m: `min_dist`, or, for a
/// point the robot is already nearer to than that, its current distance less [`CLEARANCE_GIVE`]
/// ("no nearer than now").
///
/// A departure from the reference (`original-implementation.md` §2.2 `computeObsPos`), which
/// drops points within 0.25 m (3 cm beyond its min_dist) instead, so its NMPC stops seeing a
/// wall just where it matters. Issue 16 measured that on the small house (hh, seed 0): in a
/// 0.525 m door both jambs were inside our drop distance, the NMPC planned straight through the
/// near one and the robot touched it. Keeping the point with the constraint at its current
/// distance is feasible at stage 0 (the QP stays solvable), forbids any approach, and leaves the
/// soft obstacle cost to push the robot back out.
pub fn obstacle_clearances(input: &NmpcInput) -> [f64; MAX_OBSTACLES] {
    let mut out = [input.min_dist; MAX_OBSTACLES];
    let p = [input.state[0], input.state[1]];
    for (c, o) in out.iter_mut().zip(input.obstacles) {
        let now = super::residuals::distance(p, o.position).d;
        *c = input.min_dist.min(now - CLEARANCE_GIVE);
    }
    out
}

fn input_is_usable(input: &NmpcInput) -> bool {
    input.state.iter().all(|v| v.is_finite())
        && input.goal.iter().all(|v| v.is_finite())
        && input.heading_ref.is_finite()
        && input.min_dist.is_finite()
        && input.min_dist > 0.0
        && input.q_obs.is_finite()
        && input.q_obs >= 0.0
        && input.obstacles.len() <= MAX_OBSTACLES
        && input.obstacles.iter().all(|o| {
            o.position.iter().all(|v| v.is_finite()) && o.velocity.iter().all(|v| v.is_finite())
        })
}

/// A QP with typical magnitudes (moving at half the limits, a goal and obstacles at a distance),
/// so that Clarabel's one-time equilibration fits the QPs it will see.
fn representative_qp(layout: &Layout, settings: &NmpcSettings, data: &mut QpData) {
    let n = layout.horizon();
    let mut plan = Plan::new(n);
    let u = settings
        .limits()
        .clamp(settings.limits().bound.map(|b| 0.5 * b));
    let mut x = [0.0; NX];
    plan.cold_start(x);
    for k in 0..n {
        plan.controls_mut()[k] = u;
        x = rk4(&Vec4::from(x), &Vec4::from(u), settings.dt()).into();
        plan.states_mut()[k + 1] = x;
    }
    let obstacles: [ObstaclePoint; MAX_OBSTACLES] = std::array::from_fn(|i| {
        let a = i as f64 * std::f64::consts::TAU / MAX_OBSTACLES as f64;
        ObstaclePoint {
            position: [3.0 * a.cos(), 3.0 * a.sin()],
            velocity: [0.0, 0.0],
        }
    });
    let mut ramp = vec![0.0; n + 1];
    let goal = [1.0, 0.5];
    yaw_ramp([0.0, 0.0], 0.0, goal, &mut ramp);
    let targets = Targets {
        goal,
        heading: 1.0,
        yaw_ramp: &ramp,
        obstacles: &obstacles,
        min_dists: &[settings.min_dist(); MAX_OBSTACLES],
        min_dist: settings.min_dist(),
        half_plane_stages: usize::MAX,
        q_obs: settings.q_obs(),
    };
    data.fill(layout, settings, &plan, &targets);
}

/// z̄ += α·Δz, then the controls clamped into the limits (the IPM's solution is feasible only to its
/// tolerance; the next linearisation point and the fallback must be exactly feasible).
fn apply_step(plan: &mut Plan, dz: &[f64], alpha: f64, layout: &Layout, limits: &Limits) {
    let n = layout.horizon();
    for (k, uk) in plan.controls_mut().iter_mut().enumerate() {
        for (j, v) in uk.iter_mut().enumerate() {
            *v += alpha * dz[layout.u_col(k, j)];
        }
    }
    for (k, xk) in plan.states_mut().iter_mut().enumerate().take(n + 1).skip(1) {
        for (i, v) in xk.iter_mut().enumerate() {
            *v += alpha * dz[layout.x_col(k, i)];
        }
    }
    plan.clamp_controls(limits);
}

/// Takes the step of the QP just solved (its data `data`) from `work`: the largest α in 1, ½, ¼, … (at most
/// [`LINE_SEARCH_HALVINGS`] halvings) whose iterate decreases the ℓ1 merit function
/// ([`merit`]) by Armijo's rule, and the smallest one tried if none does. See the module doc.
fn line_search(
    settings: &NmpcSettings,
    layout: &Layout,
    qp: &QpSolver,
    data: &QpData,
    work: &mut Plan,
    trial: &mut Plan,
    targets: &Targets,
) {
    let (dz, y) = (qp.primal(), qp.dual());
    let limits = settings.limits();
    // An exact penalty needs a weight above every constraint multiplier (in the NMPC's cost
    // units; Clarabel's are COST_SCALE times those). The cones' multipliers belong to control
    // limits, which every iterate satisfies exactly, so they do not enter.
    let linear = layout.cone_rows_at();
    let y_max = y[..linear].iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    let penalty = 2.0 * y_max / COST_SCALE + 1.0;
    let phi0 = merit(settings, work, targets, penalty);
    // The merit's directional derivative along the step: the cost's, qᵀΔz, plus the penalty
    // term's, −penalty·‖broken‖₁ (the QP's linearised constraints hold at the step's end).
    let gradient: f64 = data.q.iter().zip(dz).map(|(q, d)| q * d).sum::<f64>() / COST_SCALE;
    let broken0 = phi0 - merit(settings, work, targets, 0.0);
    let slope = gradient - broken0;
    let mut alpha = 1.0;
    for halving in 0..=LINE_SEARCH_HALVINGS {
        trial.copy_from(work);
        apply_step(trial, dz, alpha, layout, limits);
        // No descent direction to test against (a step at the optimum, or rounding): the full
        // step, as plain Gauss-Newton.
        if !slope.is_finite() || slope >= 0.0 || halving == LINE_SEARCH_HALVINGS {
            break;
        }
        let phi = merit(settings, trial, targets, penalty);
        if phi <= phi0 + ARMIJO * alpha * slope {
            break;
        }
        alpha *= 0.5;
    }
    std::mem::swap(work, trial);
}

impl Nmpc {
    /// Sets up the layout, the buffers and the Clarabel solver (built once, here).
    pub fn new(settings: NmpcSettings) -> Result<Self, NmpcError> {
        let n = settings.horizon();
        let layout = Layout::new(n, settings.limits());
        let mut data = QpData::new(&layout);
        representative_qp(&layout, &settings, &mut data);
        let qp = QpSolver::new(&layout, &data, settings.qp())?;
        Ok(Nmpc {
            settings,
            layout,
            data,
            qp,
            plan: Plan::new(n),
            work: Plan::new(n),
            cold_next: false,
            ramp: vec![0.0; n + 1],
            trial: Plan::new(n),
        })
    }

    /// The state carried between solves, for a snapshot.
    pub fn warm_state(&self) -> NmpcWarmRef<'_> {
        // Exhaustive, so that a new field must be sorted into "carried" or "rebuilt" here.
        let Nmpc {
            settings: _,
            layout: _,
            data: _,
            qp: _,
            plan,
            work,
            cold_next,
            ramp,
            trial: _,
        } = self;
        NmpcWarmRef {
            plan,
            work,
            cold_next: *cold_next,
            ramp,
        }
    }

    /// Takes back a [`warm_state`](Self::warm_state) of an NMPC with the same settings; `false`
    /// (and nothing changed) if its horizon differs.
    pub fn restore_warm_state(&mut self, warm: NmpcWarm) -> bool {
        let fits = warm.plan.same_shape(&self.plan)
            && warm.work.same_shape(&self.work)
            && warm.ramp.len() == self.ramp.len();
        if fits {
            self.plan = warm.plan;
            self.work = warm.work;
            self.cold_next = warm.cold_next;
            self.ramp = warm.ramp;
        }
        fits
    }

    /// The settings this NMPC runs with.
    pub fn settings(&self) -> &NmpcSettings {
        &self.settings
    }

    /// The QP's layout.
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// Forgets the warm start: the next solve starts from x₀ with u = 0, and a failure before a
    /// successful solve reports `NoPreviousPlan`.
    pub fn reset(&mut self) {
        self.plan.invalidate();
        self.cold_next = false;
    }

    /// Nonzeros of the QP's KKT matrix and of its LDLᵀ factor.
    pub fn kkt_nonzeros(&self) -> (usize, usize) {
        self.qp.kkt_nonzeros()
    }

    /// Clarabel's status of the last QP solved (for diagnostics: which failure a `QpFailed` was).
    pub fn last_qp_status(&self) -> clarabel::solver::SolverStatus {
        self.qp.clarabel_status()
    }

    /// The current plan's states x₁..x_N (empty without a plan).
    pub fn predicted_states(&self) -> &[[f64; 4]] {
        if self.plan.is_valid() {
            &self.plan.states()[1..]
        } else {
            &[]
        }
    }

    /// The current plan's controls u₀..u_{N−1} (empty without a plan).
    pub fn predicted_controls(&self) -> &[[f64; 4]] {
        if self.plan.is_valid() {
            self.plan.controls()
        } else {
            &[]
        }
    }

    /// One control tick: shift, then SQP from the warm start (see the module doc). Pure: the same
    /// sequence of inputs and budgets (with the same clock readings) gives bit-identical results.
    pub fn solve(&mut self, input: &NmpcInput, budget: &SolveBudget) -> NmpcSolution {
        let dt = self.settings.dt();
        self.plan.shift(self.settings.solve_period() / dt, dt);
        if !input_is_usable(input) {
            return self.fallback(FailureKind::NonFiniteInput, 0, 0, 0.0);
        }
        self.start_from(input);
        let clearances = obstacle_clearances(input);
        let mut targets = Targets {
            goal: input.goal,
            heading: input.heading_ref,
            yaw_ramp: &self.ramp,
            obstacles: input.obstacles,
            min_dists: &clearances[..input.obstacles.len()],
            min_dist: input.min_dist,
            half_plane_stages: usize::MAX,
            q_obs: input.q_obs,
        };
        let inside_any = targets.min_dists.iter().any(|&c| c < input.min_dist);
        let iterations = self.settings.max_sqp_iterations();

        let budget_stop = if budget.replays_deadline {
            FailureKind::Deadline
        } else {
            FailureKind::IpmIterationBudget
        };
        let (mut sqp, mut ipm, mut kkt) = (0u32, 0u32, 0.0);
        let mut status = SolveStatus::SqpIterationCap;
        for iteration in 0..iterations {
            self.data
                .fill(&self.layout, &self.settings, &self.work, &targets);
            if !self.data.is_finite() || self.qp.update(&self.data).is_err() {
                return self.failed_qp(sqp, ipm, kkt);
            }
            let remaining = match budget.max_ipm_iterations {
                Some(total) => match total.saturating_sub(ipm) {
                    0 => {
                        return self.stopped(budget_stop, sqp, sqp, ipm, kkt);
                    }
                    r => Some(r),
                },
                None => None,
            };
            let outcome = self.qp.solve(remaining, budget.wall);
            sqp += 1;
            ipm = ipm.saturating_add(outcome.iterations);
            match outcome.status {
                QpStatus::Solved => {}
                QpStatus::Stopped(Stop::Deadline) => {
                    return self.stopped(FailureKind::Deadline, sqp, sqp - 1, ipm, kkt);
                }
                QpStatus::Stopped(Stop::IpmBudget) => {
                    return self.stopped(budget_stop, sqp, sqp - 1, ipm, kkt);
                }
                QpStatus::Failed(_)
                    if inside_any
                        && targets.half_plane_stages > 1
                        && iteration + 1 < iterations =>
                {
                    // A point the robot is inside of that the plan went round (a post, not a
                    // wall): its half-plane over the whole horizon contradicts the other points'
                    // rows, linearised around that plan (tests/nmpc_closed_loop.rs, the slalom).
                    // Hold it by its half-plane at stage 1 only, which x₀ satisfies.
                    targets.half_plane_stages = 1;
                    continue;
                }
                QpStatus::Failed(_) => return self.failed_qp(sqp, ipm, kkt),
            }
            let (dz, y) = (self.qp.primal(), self.qp.dual());
            let step_kkt = kkt_value(&self.layout, &self.data, dz, y);
            if !step_kkt.is_finite() || dz.iter().any(|v| !v.is_finite()) {
                return self.failed_qp(sqp, ipm, kkt);
            }
            line_search(
                &self.settings,
                &self.layout,
                &self.qp,
                &self.data,
                &mut self.work,
                &mut self.trial,
                &targets,
            );
            kkt = step_kkt;
            if kkt < self.settings.kkt_tolerance() {
                status = SolveStatus::Converged;
                break;
            }
        }

        std::mem::swap(&mut self.plan, &mut self.work);
        self.plan.mark_solved();
        self.cold_next = false;
        NmpcSolution {
            u0: self.settings.limits().clamp(self.plan.controls()[0]),
            status,
            sqp_iterations: sqp,
            ipm_iterations: ipm,
            kkt,
            deadline_cut: false,
        }
    }

    /// Linearises around the current plan for `input` and fills the QP values, as each SQP
    /// iteration does before its QP, without solving, shifting or changing the plan. Returns
    /// whether the input was usable. For benchmarks.
    pub fn linearize(&mut self, input: &NmpcInput) -> bool {
        if !input_is_usable(input) {
            return false;
        }
        self.start_from(input);
        let clearances = obstacle_clearances(input);
        let targets = Targets {
            goal: input.goal,
            heading: input.heading_ref,
            yaw_ramp: &self.ramp,
            obstacles: input.obstacles,
            min_dists: &clearances[..input.obstacles.len()],
            min_dist: input.min_dist,
            half_plane_stages: usize::MAX,
            q_obs: input.q_obs,
        };
        self.data
            .fill(&self.layout, &self.settings, &self.work, &targets);
        self.data.is_finite()
    }

    /// The SQP's first iterate: the (already shifted) plan, or a cold start, with x₀ the
    /// measurement on the plan's 2π branch; and the robot-yaw ramp from there.
    fn start_from(&mut self, input: &NmpcInput) {
        let x0 = self.plan.unwrap_measurement(input.state);
        if self.plan.is_valid() && !self.cold_next {
            self.work.copy_from(&self.plan);
        } else {
            self.work.cold_start(x0);
        }
        self.work.states_mut()[0] = x0;
        if self.settings.weights().yaw_robot > 0.0 {
            yaw_ramp([x0[0], x0[1]], x0[2], input.goal, &mut self.ramp);
        }
    }

    /// A deadline or budget stop with `started` QPs begun and `completed` of them applied: the
    /// fallback as for any
    /// failure, but the last completed iterate (if any) becomes the plan, so the next solve goes on
    /// from there. Without that, a cold start that needs more time than the deadline allows would
    /// start cold again at every tick and never finish. The stored iterate is the same in a replay
    /// under the iteration budget, since that stops at the same place (see `budget`).
    fn stopped(
        &mut self,
        kind: FailureKind,
        started: u32,
        completed: u32,
        ipm: u32,
        kkt: f64,
    ) -> NmpcSolution {
        let mut solution = self.fallback(kind, started, ipm, kkt);
        solution.deadline_cut = kind == FailureKind::Deadline;
        if completed > 0 {
            std::mem::swap(&mut self.plan, &mut self.work);
            self.plan.mark_solved();
            self.cold_next = false;
            solution.u0 = self.settings.limits().clamp(self.plan.controls()[0]);
        }
        solution
    }

    fn failed_qp(&mut self, sqp: u32, ipm: u32, kkt: f64) -> NmpcSolution {
        self.cold_next = true;
        self.fallback(FailureKind::QpFailed, sqp, ipm, kkt)
    }

    /// A failure's solution: zero command; `NoPreviousPlan` when there is no plan to warm start
    /// from (a non-finite input keeps its own kind).
    fn fallback(&mut self, kind: FailureKind, sqp: u32, ipm: u32, kkt: f64) -> NmpcSolution {
        let kind = if self.plan.is_valid() || kind == FailureKind::NonFiniteInput {
            kind
        } else {
            FailureKind::NoPreviousPlan
        };
        NmpcSolution {
            u0: [0.0; 4],
            status: SolveStatus::Fallback(kind),
            sqp_iterations: sqp,
            ipm_iterations: ipm,
            kkt,
            deadline_cut: false,
        }
    }
}
