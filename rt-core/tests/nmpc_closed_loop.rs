//! Closed loops on the exact model (integrated here with small RK4 substeps) for every variant:
//! each is a set of limits, and each limit must show in the motion. Every command of every run is
//! checked against the configured limits to 1e-9, and every solve must succeed.

mod nmpc_common;

use model::config::Scenario;
use nmpc_common::{nmpc_with, plant, wrap};
use rt_core::nmpc::{Nmpc, NmpcInput, NmpcSolution, ObstaclePoint, SolveBudget, SolveStatus};

/// Time between solves in these loops, s (the config's solve_period is set to it).
const PERIOD: f64 = 0.05;

struct Tick {
    /// Plant state when the command was computed.
    x: [f64; 4],
    solution: NmpcSolution,
}

/// What the loop steers to at a tick: goal, ψ*.
type Reference = dyn Fn(usize) -> ([f64; 2], f64);

fn run(
    scenario: Scenario,
    x0: [f64; 4],
    ticks: usize,
    reference: &Reference,
    obstacles: &[ObstaclePoint],
    q_obs: f64,
    report_wrapped: bool,
) -> Vec<Tick> {
    let mut nmpc: Nmpc = nmpc_with(scenario, |c| c.solve_period = PERIOD);
    let limits = *nmpc.settings().limits();
    let mut x = x0;
    let mut out = Vec::with_capacity(ticks);
    for step in 0..ticks {
        let (goal, heading_ref) = reference(step);
        // The estimator may report either angle on any branch.
        let state = if report_wrapped {
            [x[0], x[1], wrap(x[2]), wrap(x[3])]
        } else {
            x
        };
        let input = NmpcInput {
            state,
            goal,
            heading_ref,
            obstacles,
            min_dist: 0.22,
            q_obs,
        };
        let solution = nmpc.solve(&input, &SolveBudget::default());
        assert!(
            matches!(
                solution.status,
                SolveStatus::Converged | SolveStatus::SqpIterationCap
            ),
            "{scenario} tick {step}: {:?} ({:?}) at {x:?}",
            solution.status,
            nmpc.last_qp_status()
        );
        let v = limits.violation(solution.u0);
        assert!(
            v <= 1e-9,
            "{scenario} tick {step}: {:?} breaks a limit by {v}",
            solution.u0
        );
        out.push(Tick { x, solution });
        x = plant(x, solution.u0, PERIOD, 10);
    }
    out
}

fn last_state(ticks: &[Tick]) -> [f64; 4] {
    let last = ticks.last().unwrap();
    plant(last.x, last.solution.u0, PERIOD, 10)
}

fn distance(x: [f64; 4], goal: [f64; 2]) -> f64 {
    (x[0] - goal[0]).hypot(x[1] - goal[1])
}

const GOAL: [f64; 2] = [2.0, 1.0];
const HEADING: f64 = 2.5;

fn fixed_target(_: usize) -> ([f64; 2], f64) {
    (GOAL, HEADING)
}

#[test]
fn a_keeps_the_camera_locked_to_the_base() {
    let ticks = run(Scenario::A, [0.0; 4], 200, &fixed_target, &[], 3.0, false);
    for t in &ticks {
        assert_eq!(t.solution.u0[3], 0.0);
        // ψ_c and θ receive bit-identical increments: γ stays exactly 0.
        assert_eq!(t.x[3], t.x[2]);
    }
    let x = last_state(&ticks);
    assert!(distance(x, GOAL) < 0.01, "{x:?}");
    assert!(wrap(x[3] - HEADING).abs() < 0.05, "{x:?}");
}

#[test]
fn oc_turns_only_the_camera() {
    let ticks = run(
        Scenario::Oc,
        [0.0, 0.0, 0.3, 0.3],
        200,
        &fixed_target,
        &[],
        3.0,
        false,
    );
    for t in &ticks {
        assert_eq!(t.solution.u0[2], 0.0);
        assert_eq!(t.x[2], 0.3);
    }
    let x = last_state(&ticks);
    assert!(distance(x, GOAL) < 0.01, "{x:?}");
    assert!(wrap(x[3] - HEADING).abs() < 0.05, "{x:?}");
}

#[test]
fn y0_never_moves_sideways() {
    let ticks = run(Scenario::Y0, [0.0; 4], 200, &fixed_target, &[], 3.0, false);
    for t in &ticks {
        assert_eq!(t.solution.u0[1], 0.0);
    }
    let x = last_state(&ticks);
    let dist_tolerance = nmpc_common::config(Scenario::Y0).dist_tolerance;
    assert!(distance(x, GOAL) < dist_tolerance, "{x:?}");
    // The base keeps turning towards the goal's bearing; the joint rate cost lets the camera lag.
    assert!(wrap(x[3] - HEADING).abs() < 0.1, "{x:?}");
    // The ramp turned the base towards the path: it drove mostly forwards.
    assert!(ticks[5].solution.u0[0] > 0.5, "{:?}", ticks[5].solution.u0);
}

#[test]
fn hh_shares_the_joint_rotation_budget() {
    let ticks = run(Scenario::Hh, [0.0; 4], 200, &fixed_target, &[], 3.0, false);
    let v_rot = nmpc_common::config(Scenario::Hh).v_rot_max;
    let mut both = false;
    for t in &ticks {
        let u = t.solution.u0;
        assert!(u[2].abs() + u[3].abs() <= v_rot + 1e-9, "{u:?}");
        both |= u[2].abs() > 0.1 && u[3].abs() > 0.1;
    }
    assert!(both, "base and camera never turned together");
    // The budget binds in the transient: the heading turns at the full 1 rad/s.
    let u = ticks[2].solution.u0;
    assert!((u[2].abs() + u[3].abs() - v_rot).abs() < 1e-6, "{u:?}");
    let x = last_state(&ticks);
    assert!(distance(x, GOAL) < 0.01, "{x:?}");
    assert!(wrap(x[3] - HEADING).abs() < 0.05, "{x:?}");
}

/// ψ* steps across ±π and back while the robot stands; states are reported wrapped.
fn crossing(step: usize) -> ([f64; 2], f64) {
    let heading = match step {
        0..40 => 2.9,
        40..100 => -2.9,
        100..160 => 3.05,
        _ => -3.1,
    };
    ([0.0, 0.0], heading)
}

#[test]
fn a_heading_reference_crossing_pi_is_tracked_the_short_way() {
    for scenario in [Scenario::Hh, Scenario::A, Scenario::Oc] {
        let ticks = run(
            scenario,
            [0.0, 0.0, 2.9, 2.9],
            220,
            &crossing,
            &[],
            3.0,
            true,
        );
        for settled in [39, 99, 159, 219] {
            let t = &ticks[settled];
            let (_, heading) = crossing(settled);
            let e = wrap(t.x[3] - heading);
            assert!(e.abs() < 0.05, "{scenario} tick {settled}: error {e}");
        }
        // Short ways: +0.48 rad, −0.34, +0.13; the unwrapped heading never left (2.8, 3.5).
        for t in &ticks {
            assert!(
                t.x[3] > 2.8 && t.x[3] < 3.5,
                "{scenario}: went the long way, {:?}",
                t.x
            );
        }
    }
}

/// Ten points around a straight 4 m path: walls at ±0.8 m and three points near the line.
fn slalom() -> Vec<ObstaclePoint> {
    [
        (0.5, 0.8),
        (1.5, 0.8),
        (2.5, 0.8),
        (0.5, -0.8),
        (1.5, -0.8),
        (2.5, -0.8),
        (1.0, 0.1),
        (2.0, -0.15),
        (3.0, 0.15),
        (3.6, 0.7),
    ]
    .iter()
    .map(|&(x, y)| ObstaclePoint {
        position: [x, y],
        velocity: [0.0, 0.0],
    })
    .collect()
}

#[test]
fn ten_obstacles_are_kept_at_min_dist_on_the_way_to_the_goal() {
    let obstacles = slalom();
    let goal = [4.0, 0.0];
    let target = move |_: usize| (goal, 0.5);
    // With the reference's obstacle cost, and with the constraint alone, which then binds.
    for (scenario, q_obs) in [(Scenario::Hh, 3.0), (Scenario::A, 3.0), (Scenario::Hh, 0.0)] {
        let ticks = run(scenario, [0.0; 4], 200, &target, &obstacles, q_obs, false);
        let mut closest = f64::INFINITY;
        for t in &ticks {
            // Between the ticks, too.
            for sub in 0..=10 {
                let x = plant(t.x, t.solution.u0, PERIOD * sub as f64 / 10.0, 10);
                for o in &obstacles {
                    closest = closest.min((x[0] - o.position[0]).hypot(x[1] - o.position[1]));
                }
            }
        }
        // The constraint holds at the knots, 0.1 s apart; between them the path cuts the disc by
        // the chord's sagitta (≈ 6 mm at 1 m/s), and x₀ itself is never constrained.
        assert!(
            closest >= 0.22 - 0.015,
            "{scenario}, q_obs {q_obs}: came within {closest} m"
        );
        if q_obs == 0.0 {
            // The constraint alone binds: the robot skims the point on its line.
            assert!(
                closest < 0.225,
                "{scenario}: kept {closest} m, never near the bound"
            );
        }
        let x = last_state(&ticks);
        assert!(distance(x, goal) < 0.02, "{scenario}: ended at {x:?}");
    }
}
