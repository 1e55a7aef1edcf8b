//! NMPC timing: criterion on fixed QPs (a saturated transient and a steady state) for one RTI step,
//! one full tick (≤ 5 SQP iterations) and the linearisation + fill alone; then a closed-loop run
//! at the configured 100 Hz that prints per-tick percentiles and iteration counts.
//!
//! `cargo bench -p rt-core --bench nmpc_qp` (add `-- --quick` for a short run). Numbers from a
//! shared machine: compare medians, not maxima.

use std::hint::black_box;
use std::time::Instant;

use criterion::Criterion;
use model::config::{Config, Scenario};
use rt_core::nmpc::{Nmpc, NmpcInput, NmpcSettings, ObstaclePoint, SolveBudget};

fn nmpc(max_sqp_iterations: u32) -> Nmpc {
    let mut c = Config::default_for(Scenario::Hh).nmpc;
    c.max_sqp_iterations = max_sqp_iterations;
    Nmpc::new(NmpcSettings::from_config(&c).unwrap()).unwrap()
}

/// Ten points around the way from the origin to (3, 1).
fn obstacles() -> Vec<ObstaclePoint> {
    [
        (0.5, 0.8),
        (1.5, 1.6),
        (2.5, 1.8),
        (0.8, -0.6),
        (1.8, -0.2),
        (2.6, 0.2),
        (1.2, 0.2),
        (2.0, 0.9),
        (3.4, 1.5),
        (3.5, 0.4),
    ]
    .iter()
    .map(|&(x, y)| ObstaclePoint {
        position: [x, y],
        velocity: [0.0, 0.0],
    })
    .collect()
}

fn input<'a>(state: [f64; 4], obstacles: &'a [ObstaclePoint]) -> NmpcInput<'a> {
    NmpcInput {
        state,
        goal: [3.0, 1.0],
        heading_ref: 2.5,
        obstacles,
        min_dist: 0.22,
        q_obs: 3.0,
    }
}

/// At the goal with the heading reached, after the loop settled there.
fn settled(nmpc: &mut Nmpc, obstacles: &[ObstaclePoint]) -> [f64; 4] {
    let x = [3.0, 1.0, 1.25, 2.5];
    for _ in 0..300 {
        nmpc.solve(&input(x, obstacles), &SolveBudget::default());
    }
    x
}

fn benches(c: &mut Criterion) {
    let obstacles = obstacles();
    let start = [0.0, 0.0, 0.0, 0.0];

    // Transient: a cold start 3 m from the goal, 2.5 rad off the heading (saturated controls).
    let mut g = c.benchmark_group("transient");
    let mut rti = nmpc(1);
    g.bench_function("rti_step", |b| {
        b.iter(|| {
            rti.reset();
            black_box(rti.solve(&input(start, &obstacles), &SolveBudget::default()))
        })
    });
    let mut tick = nmpc(5);
    g.bench_function("full_tick", |b| {
        b.iter(|| {
            tick.reset();
            black_box(tick.solve(&input(start, &obstacles), &SolveBudget::default()))
        })
    });
    g.bench_function("linearize_fill", |b| {
        b.iter(|| black_box(rti.linearize(&input(start, &obstacles))))
    });
    g.finish();

    // Steady state: at the goal, the shifted plan is a fixed point and each solve the same QP.
    let mut g = c.benchmark_group("steady");
    let mut rti = nmpc(1);
    let x = settled(&mut rti, &obstacles);
    g.bench_function("rti_step", |b| {
        b.iter(|| black_box(rti.solve(&input(x, &obstacles), &SolveBudget::default())))
    });
    let mut tick = nmpc(5);
    let x = settled(&mut tick, &obstacles);
    g.bench_function("full_tick", |b| {
        b.iter(|| black_box(tick.solve(&input(x, &obstacles), &SolveBudget::default())))
    });
    g.bench_function("linearize_fill", |b| {
        b.iter(|| black_box(tick.linearize(&input(x, &obstacles))))
    });
    g.finish();
}

/// The exact kinematics over one period, 10 RK4 substeps.
fn plant(x: [f64; 4], u: [f64; 4], t: f64) -> [f64; 4] {
    let f = |x: [f64; 4]| {
        let (s, c) = x[2].sin_cos();
        [u[0] * c - u[1] * s, u[0] * s + u[1] * c, u[2], u[2] + u[3]]
    };
    let h = t / 10.0;
    let mut x = x;
    for _ in 0..10 {
        let add = |x: [f64; 4], k: [f64; 4], a: f64| std::array::from_fn(|i| x[i] + a * k[i]);
        let k1 = f(x);
        let k2 = f(add(x, k1, h / 2.0));
        let k3 = f(add(x, k2, h / 2.0));
        let k4 = f(add(x, k3, h));
        x = std::array::from_fn(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]));
    }
    x
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    sorted[((sorted.len() - 1) as f64 * p).round() as usize]
}

/// 60 s at the default 100 Hz (HH, default settings): a new goal and heading every 6 s.
fn closed_loop_report() {
    let config = Config::default_for(Scenario::Hh);
    let period = 1.0 / config.rt.loop_rate_hz;
    let mut nmpc = Nmpc::new(NmpcSettings::from_config(&config.nmpc).unwrap()).unwrap();
    let obstacles = obstacles();
    let goals = [
        ([3.0, 1.0], 2.5),
        ([0.5, 1.2], -2.9),
        ([2.2, -0.5], 0.3),
        ([0.0, 0.0], 3.1),
    ];
    let mut x = [0.0; 4];
    let (mut micros, mut ipm, mut sqp, mut per_qp) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut fallbacks = 0;
    for tick in 0..6000 {
        let (goal, heading_ref) = goals[(tick / 600) % goals.len()];
        let input = NmpcInput {
            goal,
            heading_ref,
            ..input(x, &obstacles)
        };
        let t0 = Instant::now();
        let s = nmpc.solve(&input, &SolveBudget::default());
        micros.push(t0.elapsed().as_secs_f64() * 1e6);
        ipm.push(s.ipm_iterations as f64);
        sqp.push(s.sqp_iterations as f64);
        per_qp.push(s.ipm_iterations as f64 / s.sqp_iterations.max(1) as f64);
        fallbacks += matches!(s.status, rt_core::nmpc::SolveStatus::Fallback(_)) as u32;
        x = plant(x, s.u0, period);
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let max = |v: &[f64]| v.iter().cloned().fold(0.0, f64::max);
    let (m_ipm, m_sqp, m_qp) = (mean(&ipm), mean(&sqp), mean(&per_qp));
    let (x_ipm, x_sqp, x_qp) = (max(&ipm), max(&sqp), max(&per_qp));
    micros.sort_by(f64::total_cmp);
    println!(
        "closed loop, {} ticks at {} Hz: per tick median {:.0} µs, p90 {:.0} µs, p99 {:.0} µs, \
         max {:.0} µs; IPM iterations per tick mean {m_ipm:.1} max {x_ipm}, per QP mean \
         {m_qp:.1} max {x_qp:.0}; SQP iterations per tick mean {m_sqp:.2} max {x_sqp}; \
         fallbacks {fallbacks}",
        micros.len(),
        config.rt.loop_rate_hz,
        percentile(&micros, 0.5),
        percentile(&micros, 0.9),
        percentile(&micros, 0.99),
        micros[micros.len() - 1],
    );
}

fn main() {
    let mut c = Criterion::default().configure_from_args();
    benches(&mut c);
    c.final_summary();
    // Only when benchmarking, not when `cargo test --benches` runs this once as a smoke test.
    if std::env::args().any(|a| a == "--bench") {
        closed_loop_report();
    }
}
