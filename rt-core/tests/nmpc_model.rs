//! The prediction model and the QP it is linearised into: RK4 sensitivities against central finite
//! differences, and the filled QP's gradient, dynamics and obstacle rows against the nonlinear
//! cost and constraints evaluated independently here.

#![allow(clippy::needless_range_loop)]

mod nmpc_common;

use model::config::Scenario;
use nalgebra::Vector4;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rt_core::nmpc::dynamics::{Vec4, rk4_step};
use rt_core::nmpc::layout::Layout;
use rt_core::nmpc::plan::Plan;
use rt_core::nmpc::problem::{COST_SCALE, QpData, Targets};
use rt_core::nmpc::residuals::yaw_ramp;
use rt_core::nmpc::{NmpcSettings, ObstaclePoint};

#[test]
fn rk4_sensitivities_match_central_differences() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let h = 1e-6;
    for _ in 0..200 {
        let x = Vec4::from_fn(|_, _| rng.random_range(-4.0..4.0));
        let u = Vec4::from_fn(|_, _| rng.random_range(-1.0..1.0));
        let dt = rng.random_range(0.01..0.3);
        let step = rk4_step(&x, &u, dt);
        for c in 0..4 {
            let e = Vector4::from_fn(|i, _| if i == c { h } else { 0.0 });
            let fd_x =
                (rk4_step(&(x + e), &u, dt).x_next - rk4_step(&(x - e), &u, dt).x_next) / (2.0 * h);
            let fd_u =
                (rk4_step(&x, &(u + e), dt).x_next - rk4_step(&x, &(u - e), dt).x_next) / (2.0 * h);
            let err_a = (fd_x - step.a.column(c)).amax();
            let err_b = (fd_u - step.b.column(c)).amax();
            assert!(err_a <= 1e-6, "∂x⁺/∂x[{c}] off by {err_a}");
            assert!(err_b <= 1e-6, "∂x⁺/∂u[{c}] off by {err_b}");
        }
    }
}

/// ½Σ w·r² of a plan, written out independently of `problem.rs` (no wrapping needed: the test
/// keeps every angle error well inside (−π, π)).
fn cost(s: &NmpcSettings, plan: &Plan, t: &Targets) -> f64 {
    let w = s.weights();
    let n = s.horizon();
    let mut c = 0.0;
    for u in plan.controls() {
        for j in 0..4 {
            c += 0.5 * w.velocity[j] * u[j] * u[j];
        }
    }
    for (k, x) in plan.states().iter().enumerate().skip(1) {
        c += 0.5 * w.position[0] * (x[0] - t.goal[0]).powi(2);
        c += 0.5 * w.position[1] * (x[1] - t.goal[1]).powi(2);
        c += 0.5 * w.heading * (x[3] - t.heading).powi(2);
        c += 0.5 * w.gamma * (x[3] - x[2]).powi(2);
        c += 0.5 * w.yaw_robot * (x[2] - t.yaw_ramp[k]).powi(2);
        if k < n {
            for o in t.obstacles {
                let time = k as f64 * s.dt();
                let (ox, oy) = (
                    o.position[0] + o.velocity[0] * time,
                    o.position[1] + o.velocity[1] * time,
                );
                let d2 = (x[0] - ox).powi(2) + (x[1] - oy).powi(2) + 1e-5;
                let r = (s.obstacle_residual_scale() / d2).exp() - 1.0;
                c += 0.5 * t.q_obs * r * r;
            }
        }
    }
    c
}

fn random_plan(rng: &mut ChaCha8Rng, n: usize) -> Plan {
    let mut plan = Plan::new(n);
    plan.cold_start([0.0; 4]);
    for u in plan.controls_mut() {
        *u = std::array::from_fn(|_| rng.random_range(-0.5..0.5));
    }
    for (k, x) in plan.states_mut().iter_mut().enumerate() {
        let s = k as f64 * 0.05;
        *x = [s + rng.random_range(-0.1..0.1), 0.5 * s, 0.3 * s, 0.6 * s];
    }
    plan
}

#[test]
fn filled_qp_is_the_gauss_newton_model_of_the_cost_and_constraints() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for scenario in [Scenario::Hh, Scenario::Y0, Scenario::A] {
        let s = NmpcSettings::from_config(&nmpc_common::config(scenario)).unwrap();
        let n = s.horizon();
        let layout = Layout::new(n, s.limits());
        let mut data = QpData::new(&layout);
        let plan = random_plan(&mut rng, n);
        let obstacles = [
            ObstaclePoint {
                position: [0.3, 0.6],
                velocity: [0.1, 0.2],
            },
            ObstaclePoint {
                position: [0.2, -0.3],
                velocity: [0.0, 0.0],
            },
            ObstaclePoint {
                position: [1.1, -0.2],
                velocity: [-0.3, 0.1],
            },
        ];
        let mut ramp = vec![0.0; n + 1];
        yaw_ramp([0.0, 0.0], 0.0, [1.5, 1.0], &mut ramp);
        let targets = Targets {
            goal: [1.5, 1.0],
            heading: 0.8,
            yaw_ramp: &ramp,
            obstacles: &obstacles,
            min_dists: &[0.1; 3],
            min_dist: 0.1,
            half_plane_stages: usize::MAX,
            q_obs: 3.0,
        };
        data.fill(&layout, &s, &plan, &targets);
        assert!(data.is_finite());

        // q = COST_SCALE·∇cost, by central differences in every decision variable.
        let h = 1e-6;
        for k in 0..n {
            for j in 0..4 {
                let mut p = plan.clone();
                p.controls_mut()[k][j] += h;
                let up = cost(&s, &p, &targets);
                p.controls_mut()[k][j] -= 2.0 * h;
                let fd = (up - cost(&s, &p, &targets)) / (2.0 * h);
                let q = data.q[layout.u_col(k, j)] / COST_SCALE;
                assert!(
                    (fd - q).abs() <= 1e-5 * (1.0 + q.abs()),
                    "u{k}[{j}]: {fd} vs {q}"
                );
            }
        }
        for k in 1..=n {
            for i in 0..4 {
                let mut p = plan.clone();
                p.states_mut()[k][i] += h;
                let up = cost(&s, &p, &targets);
                p.states_mut()[k][i] -= 2.0 * h;
                let fd = (up - cost(&s, &p, &targets)) / (2.0 * h);
                let q = data.q[layout.x_col(k, i)] / COST_SCALE;
                assert!(
                    (fd - q).abs() <= 1e-5 * (1.0 + q.abs()),
                    "x{k}[{i}]: {fd} vs {q}"
                );
            }
        }

        // The dynamics rows: A·Δz for a control perturbation reproduces the RK4 sensitivity, and
        // b holds the gaps Φ(x̄_k, ū_k) − x̄_{k+1}.
        let (colptr, rowval) = layout.a_pattern();
        for k in 0..n {
            let step = rk4_step(
                &Vec4::from(plan.states()[k]),
                &Vec4::from(plan.controls()[k]),
                s.dt(),
            );
            for i in 0..4 {
                let gap = step.x_next[i] - plan.states()[k + 1][i];
                assert_eq!(data.b[layout.dynamics_row(k, i)], gap);
            }
            for j in 0..4 {
                let col = layout.u_col(k, j);
                for nz in colptr[col]..colptr[col + 1] {
                    let row = rowval[nz];
                    if row >= layout.dynamics_row(k, 0) && row < layout.dynamics_row(k, 0) + 4 {
                        let i = row - layout.dynamics_row(k, 0);
                        assert_eq!(data.a[nz], -step.b[(i, j)]);
                    }
                }
            }
        }

        // Obstacle rows: the moving obstacle's prediction at stage k gives b = d − min_dist.
        for k in 1..=n {
            let x = plan.states()[k];
            let t = k as f64 * s.dt();
            let o = obstacles[0];
            let (ox, oy) = (
                o.position[0] + o.velocity[0] * t,
                o.position[1] + o.velocity[1] * t,
            );
            let d = ((x[0] - ox).powi(2) + (x[1] - oy).powi(2) + 1e-5).sqrt();
            let b = data.b[layout.obstacle_row(k, 0)];
            assert!((b - (d - 0.1)).abs() < 1e-12);
            // Away from the floor of the residual, so the cost above is the one filled.
            assert!(d > 0.15, "{d}");
            // Absent obstacles: 0·z ≤ 1.
            assert_eq!(data.b[layout.obstacle_row(k, 9)], 1.0);
        }
    }
}
