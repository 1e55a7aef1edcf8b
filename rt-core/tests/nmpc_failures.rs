//! Failed solves never panic and command zero, as the reference (original-implementation.md §2.2):
//! unusable inputs, infeasible and capped QPs, and a plan used up by consecutive failures.

mod nmpc_common;

use model::config::Scenario;
use nmpc_common::{nmpc_with, plant};
use rt_core::nmpc::{FailureKind, Nmpc, NmpcInput, ObstaclePoint, SolveBudget, SolveStatus};

const PERIOD: f64 = 0.05;

fn input(state: [f64; 4], obstacles: &[ObstaclePoint]) -> NmpcInput<'_> {
    NmpcInput {
        state,
        goal: [2.0, 1.0],
        heading_ref: 1.5,
        obstacles,
        min_dist: 0.22,
        q_obs: 3.0,
    }
}

fn nmpc() -> Nmpc {
    nmpc_with(Scenario::Hh, |c| c.solve_period = PERIOD)
}

/// A few good ticks from the origin, so that a plan exists; returns the plant state.
fn warm_up(nmpc: &mut Nmpc, ticks: usize) -> [f64; 4] {
    let mut x = [0.0; 4];
    for _ in 0..ticks {
        let s = nmpc.solve(&input(x, &[]), &SolveBudget::default());
        assert!(!matches!(s.status, SolveStatus::Fallback(_)));
        x = plant(x, s.u0, PERIOD, 10);
    }
    x
}

#[test]
fn unusable_inputs_command_zero_and_keep_the_shifted_plan() {
    let mut nmpc = nmpc();
    let x = warm_up(&mut nmpc, 5);
    let nan_obstacle = [ObstaclePoint {
        position: [1.0, f64::NAN],
        velocity: [0.0, 0.0],
    }];
    let many = [ObstaclePoint {
        position: [5.0, 5.0],
        velocity: [0.0, 0.0],
    }; 11];
    let cases: Vec<NmpcInput> = vec![
        input([x[0], f64::NAN, x[2], x[3]], &[]),
        input([x[0], x[1], f64::INFINITY, x[3]], &[]),
        input(x, &nan_obstacle),
        input(x, &many),
        NmpcInput {
            heading_ref: f64::NAN,
            ..input(x, &[])
        },
        NmpcInput {
            goal: [f64::NEG_INFINITY, 0.0],
            ..input(x, &[])
        },
        NmpcInput {
            min_dist: 0.0,
            ..input(x, &[])
        },
        NmpcInput {
            q_obs: -1.0,
            ..input(x, &[])
        },
    ];
    for case in &cases {
        let s = nmpc.solve(case, &SolveBudget::default());
        assert_eq!(
            s.status,
            SolveStatus::Fallback(FailureKind::NonFiniteInput),
            "{case:?}"
        );
        // Reference §2.2: a failure publishes zero; the plan stays for the next warm start.
        assert_eq!(s.u0, [0.0; 4], "{case:?}");
        assert_eq!(nmpc.predicted_controls().len(), 20);
        assert_eq!(s.ipm_iterations, 0);
    }
    // A good input afterwards solves again, from the kept plan.
    let s = nmpc.solve(&input(x, &[]), &SolveBudget::default());
    assert!(!matches!(s.status, SolveStatus::Fallback(_)), "{s:?}");
}

#[test]
fn nan_state_without_a_plan_commands_zero() {
    let mut nmpc = nmpc();
    let s = nmpc.solve(&input([f64::NAN; 4], &[]), &SolveBudget::default());
    assert_eq!(s.status, SolveStatus::Fallback(FailureKind::NonFiniteInput));
    assert_eq!(s.u0, [0.0; 4]);
    assert!(nmpc.predicted_states().is_empty());
}

#[test]
fn an_infeasible_qp_commands_zero_then_the_plan_expires() {
    let mut nmpc = nmpc();
    let x = warm_up(&mut nmpc, 5);
    // A point 5 cm away: the first knot cannot get 0.22 m away within 0.1 s at 1 m/s.
    let trap = [ObstaclePoint {
        position: [x[0] + 0.05, x[1]],
        velocity: [0.0, 0.0],
    }];
    let before = nmpc.predicted_controls()[1];
    let s = nmpc.solve(&input(x, &trap), &SolveBudget::default());
    assert_eq!(
        s.status,
        SolveStatus::Fallback(FailureKind::QpFailed),
        "{:?}",
        nmpc.last_qp_status()
    );
    // Reference §2.2: a failed QP publishes zero, not the old plan's next control (which was
    // moving: the warm-up drove towards the goal).
    assert!(before.iter().any(|v| v.abs() > 0.05), "{before:?}");
    assert_eq!(s.u0, [0.0; 4]);
    // 2 s of consecutive failures use the plan up: 40 solves of half a stage each.
    for tick in 2..=40 {
        let s = nmpc.solve(&input(x, &trap), &SolveBudget::default());
        assert_eq!(s.u0, [0.0; 4], "tick {tick}");
        let expected = if tick < 40 {
            FailureKind::QpFailed
        } else {
            FailureKind::NoPreviousPlan
        };
        assert_eq!(s.status, SolveStatus::Fallback(expected), "tick {tick}");
    }
    // Without the trap it solves again (cold).
    let s = nmpc.solve(&input(x, &[]), &SolveBudget::default());
    assert!(!matches!(s.status, SolveStatus::Fallback(_)), "{s:?}");
}

#[test]
fn a_qp_that_cannot_finish_is_a_failure() {
    // One interior-point iteration per QP never solves it.
    let mut nmpc = nmpc_with(Scenario::Hh, |c| c.qp_max_iterations = 1);
    for _ in 0..3 {
        let s = nmpc.solve(&input([0.0; 4], &[]), &SolveBudget::default());
        assert_eq!(s.status, SolveStatus::Fallback(FailureKind::NoPreviousPlan));
        assert_eq!((s.u0, s.sqp_iterations, s.ipm_iterations), ([0.0; 4], 1, 1));
    }
}

#[test]
fn reset_forgets_the_plan() {
    let mut nmpc = nmpc();
    let x = warm_up(&mut nmpc, 3);
    assert_eq!(nmpc.predicted_states().len(), 20);
    assert_eq!(nmpc.predicted_controls().len(), 20);
    nmpc.reset();
    assert!(nmpc.predicted_states().is_empty());
    let s = nmpc.solve(&input([f64::NAN; 4], &[]), &SolveBudget::default());
    assert_eq!(s.u0, [0.0; 4]);
    let s = nmpc.solve(&input(x, &[]), &SolveBudget::default());
    assert!(!matches!(s.status, SolveStatus::Fallback(_)));
}
