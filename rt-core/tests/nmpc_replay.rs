//! Determinism and deadline replay: the same inputs give the same bits, and a solve cut by the
//! wall deadline after k interior-point iterations is reproduced bit for bit by a replay with
//! `max_ipm_iterations = Some(k)`, including everything the NMPC carries into later solves.

mod nmpc_common;

use std::cell::Cell;

use model::config::Scenario;
use nmpc_common::{nmpc_with, plant};
use rt_core::nmpc::{
    FailureKind, Nmpc, NmpcInput, NmpcSolution, ObstaclePoint, SolveBudget, SolveStatus,
    WallDeadline,
};

const PERIOD: f64 = 0.05;

thread_local! {
    /// A fake monotonic clock: every reading advances it by 1 ns. Per thread, since the tests of
    /// this file run in parallel.
    static NOW: Cell<u64> = const { Cell::new(0) };
}

fn fake_now() -> u64 {
    NOW.with(|c| {
        let t = c.get();
        c.set(t + 1);
        t
    })
}

/// A budget whose deadline passes at the `calls`-th reading from now.
fn deadline_after(calls: u64) -> SolveBudget {
    SolveBudget {
        max_ipm_iterations: None,
        wall: Some(WallDeadline {
            now_ns: fake_now,
            deadline_ns: NOW.with(|c| c.get()) + calls,
        }),
        replays_deadline: false,
    }
}

fn obstacles() -> [ObstaclePoint; 3] {
    [
        ObstaclePoint {
            position: [1.0, 0.2],
            velocity: [0.0, 0.0],
        },
        ObstaclePoint {
            position: [1.6, 1.4],
            velocity: [-0.2, 0.0],
        },
        ObstaclePoint {
            position: [0.4, -0.6],
            velocity: [0.0, 0.1],
        },
    ]
}

fn input(x: [f64; 4], obstacles: &[ObstaclePoint]) -> NmpcInput<'_> {
    NmpcInput {
        state: x,
        goal: [2.0, 1.0],
        heading_ref: -2.8,
        obstacles,
        min_dist: 0.22,
        q_obs: 3.0,
    }
}

fn nmpc() -> Nmpc {
    nmpc_with(Scenario::Hh, |c| c.solve_period = PERIOD)
}

/// Every field's bits, and the plan's.
fn fingerprint(s: &NmpcSolution, nmpc: &Nmpc) -> Vec<u64> {
    let mut v: Vec<u64> = s.u0.iter().map(|x| x.to_bits()).collect();
    v.extend([
        s.sqp_iterations as u64,
        s.ipm_iterations as u64,
        s.kkt.to_bits(),
    ]);
    for x in nmpc
        .predicted_states()
        .iter()
        .chain(nmpc.predicted_controls())
    {
        v.extend(x.iter().map(|x| x.to_bits()));
    }
    v
}

#[test]
fn the_same_inputs_give_the_same_bits() {
    let obstacles = obstacles();
    let run = |nmpc: &mut Nmpc| {
        let mut x = [0.0, 0.0, 0.3, -0.2];
        let mut prints = Vec::new();
        for tick in 0..60 {
            let state = if tick == 30 { [f64::NAN; 4] } else { x };
            let s = nmpc.solve(&input(state, &obstacles), &SolveBudget::default());
            prints.push(fingerprint(&s, nmpc));
            x = plant(x, s.u0, PERIOD, 10);
        }
        prints
    };
    let mut first = nmpc();
    let a = run(&mut first);
    let b = run(&mut nmpc());
    assert_eq!(a, b);
    // A reset instance behaves as a new one.
    first.reset();
    assert_eq!(run(&mut first), a);
}

/// Runs `warm` good ticks, then one tick under `budget`, then `after` good ticks; returns the
/// solution of the budgeted tick and the fingerprints of it and every later tick.
fn with_cut(
    warm: usize,
    budget: impl Fn() -> SolveBudget,
    after: usize,
) -> (NmpcSolution, Vec<Vec<u64>>) {
    let obstacles = obstacles();
    let mut nmpc = nmpc();
    let mut x = [0.0; 4];
    for _ in 0..warm {
        let s = nmpc.solve(&input(x, &obstacles), &SolveBudget::default());
        x = plant(x, s.u0, PERIOD, 10);
    }
    let cut = nmpc.solve(&input(x, &obstacles), &budget());
    let mut prints = vec![fingerprint(&cut, &nmpc)];
    x = plant(x, cut.u0, PERIOD, 10);
    for _ in 0..after {
        let s = nmpc.solve(&input(x, &obstacles), &SolveBudget::default());
        prints.push(fingerprint(&s, &nmpc));
        x = plant(x, s.u0, PERIOD, 10);
    }
    (cut, prints)
}

#[test]
fn a_deadline_mid_solve_falls_back_and_replays_bit_for_bit() {
    // Cold first tick (five QPs, no plan yet) and a warm tick; every cut point, QP boundaries
    // included, until the deadline no longer fires.
    for warm in [0, 4] {
        let mut fired = 0;
        for calls in 0..200 {
            let (real, real_prints) = with_cut(warm, || deadline_after(calls), 3);
            let SolveStatus::Fallback(kind) = real.status else {
                break;
            };
            fired += 1;
            assert!(real.deadline_cut, "a deadline stop must be flagged as one");
            let expected = if warm == 0 {
                FailureKind::NoPreviousPlan
            } else {
                FailureKind::Deadline
            };
            assert_eq!(
                kind, expected,
                "warm {warm}, deadline after {calls} readings"
            );
            // One clock reading per iteration from the first on; the one that fired included.
            assert_eq!(real.ipm_iterations as u64, calls + 1);
            let limits =
                *rt_core::nmpc::NmpcSettings::from_config(&nmpc_common::config(Scenario::Hh))
                    .unwrap()
                    .limits();
            assert!(limits.violation(real.u0) <= 1e-9, "{real:?}");

            let replay_budget = SolveBudget {
                max_ipm_iterations: Some(real.ipm_iterations),
                wall: None,
                replays_deadline: false,
            };
            let (replay, replay_prints) = with_cut(warm, || replay_budget, 3);
            let replay_kind = if warm == 0 {
                FailureKind::NoPreviousPlan
            } else {
                FailureKind::IpmIterationBudget
            };
            assert_eq!(replay.status, SolveStatus::Fallback(replay_kind));
            assert_eq!(
                replay_prints, real_prints,
                "warm {warm}, deadline after {calls} readings"
            );
        }
        assert!(fired >= 5, "the deadline fired only {fired} times");
    }
}

#[test]
fn a_late_deadline_changes_nothing() {
    let (cut, prints) = with_cut(4, || deadline_after(1_000_000), 2);
    assert!(!matches!(cut.status, SolveStatus::Fallback(_)));
    let (_, free) = with_cut(4, SolveBudget::default, 2);
    assert_eq!(prints, free);
}
