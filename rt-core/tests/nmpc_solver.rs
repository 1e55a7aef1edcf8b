//! The persistent QP solver: after `update_*` it solves a QP as a freshly built solver does
//! (Clarabel's own data-updating test, nmpc-notes §2.1), and it reports failures as failures.

mod nmpc_common;

use model::config::Scenario;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rt_core::nmpc::dynamics::{Vec4, rk4};
use rt_core::nmpc::layout::Layout;
use rt_core::nmpc::plan::Plan;
use rt_core::nmpc::problem::{COST_SCALE, QpData, Targets};
use rt_core::nmpc::qp::{QpSolver, QpStatus};
use rt_core::nmpc::residuals::yaw_ramp;
use rt_core::nmpc::{NmpcSettings, ObstaclePoint};

/// A rolled-out plan from x₀ under random feasible controls.
fn rollout(rng: &mut ChaCha8Rng, s: &NmpcSettings, x0: [f64; 4]) -> Plan {
    let n = s.horizon();
    let mut plan = Plan::new(n);
    plan.cold_start(x0);
    let mut x = x0;
    for k in 0..n {
        let u = s
            .limits()
            .clamp(std::array::from_fn(|_| rng.random_range(-1.0..1.0)));
        plan.controls_mut()[k] = u;
        x = rk4(&Vec4::from(x), &Vec4::from(u), s.dt()).into();
        // Gaps, as a shifted warm start has.
        plan.states_mut()[k + 1] = std::array::from_fn(|i| x[i] + rng.random_range(-0.02..0.02));
    }
    plan
}

fn qp(
    rng: &mut ChaCha8Rng,
    s: &NmpcSettings,
    layout: &Layout,
    obstacles: &[ObstaclePoint],
) -> QpData {
    let x0 = [
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
        rng.random_range(-3.0..3.0),
        rng.random_range(-3.0..3.0),
    ];
    let plan = rollout(rng, s, x0);
    let goal = [rng.random_range(-3.0..3.0), rng.random_range(-3.0..3.0)];
    let mut ramp = vec![0.0; s.horizon() + 1];
    yaw_ramp([x0[0], x0[1]], x0[2], goal, &mut ramp);
    let targets = Targets {
        goal,
        heading: rng.random_range(-3.0..3.0),
        yaw_ramp: &ramp,
        obstacles,
        min_dists: &vec![0.22; obstacles.len()],
        min_dist: 0.22,
        half_plane_stages: usize::MAX,
        q_obs: 3.0,
    };
    let mut data = QpData::new(layout);
    data.fill(layout, s, &plan, &targets);
    data
}

fn max_difference(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn updated_solver_matches_a_freshly_built_one() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    // Far enough from every rollout (|p| ≤ 3 m) to keep each QP feasible.
    let obstacles: Vec<ObstaclePoint> = (0..7)
        .map(|i| {
            let a = i as f64;
            ObstaclePoint {
                position: [6.0 * a.cos(), 6.0 * a.sin()],
                velocity: [0.1, 0.0],
            }
        })
        .collect();
    for scenario in [Scenario::Hh, Scenario::A, Scenario::Oc, Scenario::Y0] {
        for equilibrate in [true, false] {
            let s = NmpcSettings::from_config(&nmpc_common::config(scenario))
                .unwrap()
                .with_equilibration(equilibrate);
            // Clarabel's own tight tolerance: this compares how updates carry over, not where a
            // loose tolerance happens to stop.
            let tight = rt_core::nmpc::settings::QpOptions {
                tolerance: 1e-8,
                ..*s.qp()
            };
            let s = s.with_qp_options(tight);
            let layout = Layout::new(s.horizon(), s.limits());
            let first = qp(&mut rng, &s, &layout, &obstacles);
            let mut persistent = QpSolver::new(&layout, &first, s.qp()).unwrap();
            assert_eq!(persistent.solve(None, None).status, QpStatus::Solved);
            for _ in 0..5 {
                let next = qp(&mut rng, &s, &layout, &obstacles);
                persistent.update(&next).unwrap();
                let a = persistent.solve(None, None);
                let mut fresh = QpSolver::new(&layout, &next, s.qp()).unwrap();
                let b = fresh.solve(None, None);
                assert_eq!((a.status, b.status), (QpStatus::Solved, QpStatus::Solved));
                let diff = max_difference(persistent.primal(), fresh.primal());
                // Without equilibration both run the same arithmetic on the same data. With it, the
                // persistent solver keeps the scaling of the QP it was built with (nmpc-notes
                // §2.1), so the two stop at different points within the solver's tolerance ...
                let tolerance = if equilibrate { 1e-4 } else { 1e-7 };
                assert!(
                    diff <= tolerance,
                    "{scenario} equilibrate={equilibrate}: differ by {diff}"
                );
                // ... and a fresh solver with that same scaling, updated once, agrees with the one
                // updated many times: nothing but the scaling carries over between solves.
                let mut same_scaling = QpSolver::new(&layout, &first, s.qp()).unwrap();
                same_scaling.update(&next).unwrap();
                same_scaling.solve(None, None);
                let diff = max_difference(persistent.primal(), same_scaling.primal());
                assert!(
                    diff <= 1e-7,
                    "{scenario} equilibrate={equilibrate}: differ by {diff}"
                );
            }
        }
    }
}

#[test]
fn an_infeasible_qp_is_a_failure() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    // A: ω_r has its own box rows (no joint budget rows imply them).
    let s = NmpcSettings::from_config(&nmpc_common::config(Scenario::A)).unwrap();
    assert!(s.limits().box_rows[2]);
    let layout = Layout::new(s.horizon(), s.limits());
    let mut data = qp(&mut rng, &s, &layout, &[]);
    let mut solver = QpSolver::new(&layout, &data, s.qp()).unwrap();
    // ω_r ≤ −2 and ω_r ≥ −1 at once: the box rows of stage 0 contradict each other. The rows are
    // relative to ū₀, which q holds as COST_SCALE·w·ū₀.
    let r = layout.box_row(0, 2);
    let u0 = data.q[layout.u_col(0, 2)] / (COST_SCALE * s.weights().velocity[2]);
    data.b[r] = -2.0 - u0;
    data.b[r + 1] = 1.0 + u0;
    solver.update(&data).unwrap();
    let out = solver.solve(None, None);
    assert!(matches!(out.status, QpStatus::Failed(_)), "{out:?}");
}
