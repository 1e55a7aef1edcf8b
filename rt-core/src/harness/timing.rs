//! One timed closed-loop run of the control node per scenario variant: the node against the exact
//! plant on the standard course, every tick's estimation and control halves timed, with the
//! solver's iteration counts. The `nmpc-timing` bench and the latency suite's `nmpc` bench both
//! report from this.

use model::config::{Config, Scenario};

use super::closed_loop::ClosedLoop;
use super::course::Course;
use crate::nmpc::{SolveBudget, SolveStatus};
use crate::node::ControlNodeError;

/// Laps of the standard course the plan asks for: more than any timing run drives.
const LAPS: usize = 10;

/// The timings of one tick that ran the NMPC.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SolveTiming {
    /// The estimation half, ns.
    pub estimate_ns: u64,
    /// The control half (plan following, obstacle selection, the SQP/RTI solve, the motor
    /// mapping), ns.
    pub control_ns: u64,
    /// SQP iterations of the solve.
    pub sqp_iterations: u32,
    /// Interior-point iterations of the solve.
    pub ipm_iterations: u32,
    /// The solver fell back to the previous solution.
    pub fallback: bool,
    /// Obstacles the NMPC saw.
    pub active_obstacles: usize,
}

impl SolveTiming {
    /// The whole control step (estimation + control), ns.
    pub fn step_ns(&self) -> u64 {
        self.estimate_ns + self.control_ns
    }
}

/// A timed closed-loop run.
#[derive(Debug, Clone)]
pub struct TimedRun {
    pub scenario: Scenario,
    /// Ticks run (some may not solve: no plan yet, stale inputs).
    pub ticks: usize,
    /// One entry per tick that ran the NMPC, in tick order.
    pub solves: Vec<SolveTiming>,
    /// Waypoint index of the plan reached at the end.
    pub waypoint_index_reached: u32,
}

/// What to run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimingOptions {
    /// Simulated seconds (ticks = duration × the control rate).
    pub duration_s: f64,
    /// Replaces `nmpc.max_sqp_iterations` (1 = pure RTI).
    pub max_sqp: Option<u32>,
}

/// Runs `scenario`'s default configuration in closed loop for `options.duration_s` and times
/// every tick (lockstep at the control rate, as fast as the machine goes; no wall budget on the
/// solver, so every solve runs to its iteration limits). `between_ticks` is called after each
/// tick with its wall time (estimation + control, ns): a caller on a SCHED_FIFO thread rests
/// there, since a thread that never sleeps is throttled by the kernel.
pub fn time_closed_loop(
    scenario: Scenario,
    options: &TimingOptions,
    mut between_ticks: impl FnMut(u64),
) -> Result<TimedRun, ControlNodeError> {
    let mut config = Config::default_for(scenario);
    if let Some(k) = options.max_sqp {
        config.nmpc.max_sqp_iterations = k;
    }
    let mut lp = ClosedLoop::new(&config, Course::standard(), LAPS)?.timed(true);
    let ticks = (options.duration_s * config.rt.loop_rate_hz).round() as usize;
    let budget = SolveBudget::UNLIMITED;
    let mut solves = Vec::with_capacity(ticks);
    let mut waypoint_index_reached = 0;
    for _ in 0..ticks {
        let r = lp.tick(&budget);
        between_ticks(r.estimate_ns + r.control_ns);
        let Some(s) = r.outputs.solve else { continue };
        solves.push(SolveTiming {
            estimate_ns: r.estimate_ns,
            control_ns: r.control_ns,
            sqp_iterations: s.sqp_iterations,
            ipm_iterations: s.ipm_iterations,
            fallback: matches!(s.status, SolveStatus::Fallback(_)),
            active_obstacles: r.outputs.active_obstacles,
        });
        waypoint_index_reached = r.outputs.status.waypoint_index;
    }
    Ok(TimedRun {
        scenario,
        ticks,
        solves,
        waypoint_index_reached,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_short_run_times_every_solve_and_counts_its_ticks() {
        let run = time_closed_loop(
            Scenario::Hh,
            &TimingOptions {
                duration_s: 0.3,
                max_sqp: Some(1),
            },
            |_| {},
        )
        .unwrap();
        assert_eq!(run.ticks, 30);
        assert!(!run.solves.is_empty() && run.solves.len() <= run.ticks);
        for s in &run.solves {
            assert!(s.control_ns > 0, "an untimed solve: {s:?}");
            assert_eq!(s.step_ns(), s.estimate_ns + s.control_ns);
            assert!(s.sqp_iterations <= 1, "--max-sqp 1 is pure RTI: {s:?}");
        }
    }
}
