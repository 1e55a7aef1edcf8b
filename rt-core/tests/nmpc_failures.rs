//! Failed solves never panic and always command something finite within the limits: unusable
//! inputs, infeasible and capped QPs, and a plan used up by consecutive failures.

mod nmpc_common;

use model::config::Scenario;
use nmpc_common::{nmpc_with, plant};
use rt_core::nmpc::{
    FailureKind, Nmpc, NmpcInput, NmpcSolution, ObstaclePoint, SolveBudget, SolveStatus,
};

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

fn assert_usable(nmpc: &Nmpc, s: &NmpcSolution) {
    assert!(s.u0.iter().all(|v| v.is_finite()), "{s:?}");
    assert!(nmpc.settings().limits().violation(s.u0) <= 1e-9, "{s:?}");
    assert!(s.kkt.is_finite() && s.kkt >= 0.0, "{s:?}");
}

#[test]
fn unusable_inputs_fall_back_to_the_shifted_plan() {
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
        assert_usable(&nmpc, &s);
        // The command is the first control of the plan as it stands after the shift.
        let planned = nmpc.predicted_controls()[0];
        assert_eq!(s.u0, nmpc.settings().limits().clamp(planned));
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
fn an_infeasible_qp_falls_back_then_the_plan_expires() {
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
    assert_usable(&nmpc, &s);
    // Half a stage later the old plan's average over the next interval (u₀ and u₁ of it).
    assert!(
        s.u0.iter().zip(before).all(|(a, b)| (a - b).abs() < 0.2),
        "{s:?}"
    );
    // 2 s of consecutive failures use the plan up: 40 solves of half a stage each.
    for tick in 2..=40 {
        let s = nmpc.solve(&input(x, &trap), &SolveBudget::default());
        assert_usable(&nmpc, &s);
        let expected = if tick < 40 {
            FailureKind::QpFailed
        } else {
            FailureKind::NoPreviousPlan
        };
        assert_eq!(s.status, SolveStatus::Fallback(expected), "tick {tick}");
        if expected == FailureKind::NoPreviousPlan {
            assert_eq!(s.u0, [0.0; 4]);
        }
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
