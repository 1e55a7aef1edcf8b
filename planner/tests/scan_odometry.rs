//! Scan-matching odometry on simulator-like scans of a room and a corridor under known motions:
//! twist accuracy, the size of the normalised error under the scaled covariance, the corridor
//! flagged, the outcome counters and determinism.

mod synthetic;

use bytemuck::Zeroable;
use model::config::{Config, Scenario};
use planner::scan_odometry::{ScanOdometry, ScanOdometryCounters};
use publishers::msg::localization::IcpOdometry;
use publishers::msg::state::State;
use synthetic::{World, allocations, compose};

thread_local! {
    /// Time spent in `offer` by this thread's test, ns.
    static COST_NS: std::cell::Cell<u64> = const { std::cell::Cell::new(0) };
}

const DT: f64 = 0.1;
const DT_NS: u64 = 100_000_000;

fn config() -> Config {
    Config::default_for(Scenario::Hh)
}

/// The pose reached by holding the body twist `v` for `dt` from `p`.
fn advance(p: [f64; 3], v: [f64; 3], dt: f64) -> [f64; 3] {
    let (vx, vy, w) = (v[0] * dt, v[1] * dt, v[2] * dt);
    let (a, b) = if w.abs() < 1e-9 {
        (1.0, 0.0)
    } else {
        (w.sin() / w, (1.0 - w.cos()) / w)
    };
    compose(p, [a * vx - b * vy, b * vx + a * vy, w])
}

fn state_with_twist(twist: [f64; 3]) -> State {
    let mut s = State::zeroed();
    s.robot_twist = twist;
    s
}

/// Drives `steps` intervals at the constant body twist `truth` from `start`, offering each scan
/// with a state whose twist is the truth plus `prior_error`; returns the offered outputs.
fn drive(
    world: &World,
    odo: &mut ScanOdometry,
    start: [f64; 3],
    truth: [f64; 3],
    prior_error: [f64; 3],
    steps: usize,
    seed: u64,
) -> Vec<Option<IcpOdometry>> {
    let state = state_with_twist([
        truth[0] + prior_error[0],
        truth[1] + prior_error[1],
        truth[2] + prior_error[2],
    ]);
    let mut pose = start;
    let mut out = Vec::with_capacity(steps + 1);
    for k in 0..=steps {
        let scan = world.scan(pose, 1_000_000_000 + k as u64 * DT_NS, seed + k as u64);
        let before = allocations();
        let started = std::time::Instant::now();
        let msg = odo.offer(&scan, Some(&state));
        let cost = started.elapsed();
        assert_eq!(allocations(), before, "offer allocated");
        COST_NS.with(|c| c.set(c.get() + cost.as_nanos() as u64));
        out.push(msg);
        pose = advance(pose, truth, DT);
    }
    out
}

/// Twist error of `msg` against `truth`, and its squared Mahalanobis norm under the message's
/// covariance.
fn error_and_nees(msg: &IcpOdometry, truth: [f64; 3]) -> ([f64; 3], f64, [f64; 3]) {
    let e = [
        msg.twist[0] - truth[0],
        msg.twist[1] - truth[1],
        msg.twist[2] - truth[2],
    ];
    let cov = nalgebra::Matrix3::from_row_slice(&msg.twist_cov);
    let v = nalgebra::Vector3::from(e);
    let nees = (v.transpose() * cov.try_inverse().expect("invertible covariance") * v)[0];
    let z = [0, 1, 2].map(|a| e[a].abs() / msg.twist_cov[a * 4].sqrt());
    (e, nees, z)
}

fn motions() -> Vec<[f64; 3]> {
    vec![
        [0.0, 0.0, 0.0],
        [0.3, 0.0, 0.0],
        [0.0, -0.3, 0.0],
        [0.0, 0.0, 1.0],
        [0.4, 0.2, 0.5],
        [-0.25, 0.25, -0.8],
        [0.2, -0.1, 1.5],
    ]
}

#[test]
fn scan_odometry_recovers_known_twists_in_a_room_with_a_covariance_that_bounds_the_error() {
    let world = World::room();
    let (mut worst_t, mut worst_r, mut worst_z) = (0.0f64, 0.0f64, 0.0f64);
    let (mut nees_sum, mut n) = (0.0, 0);
    for (m, truth) in motions().into_iter().enumerate() {
        // The state's twist off by an EKF-sized error (5 cm/s, 3°/s), alternating in sign.
        let sign = if m % 2 == 0 { 1.0 } else { -1.0 };
        let prior_error = [0.05 * sign, -0.05, 0.05 * sign];
        let start = [0.2 * m as f64 - 0.6, 0.1, 0.3 * m as f64];
        let mut odo = ScanOdometry::new(&config()).unwrap();
        let outputs = drive(
            &world,
            &mut odo,
            start,
            truth,
            prior_error,
            10,
            100 * m as u64,
        );
        assert!(outputs[0].is_none(), "the first scan has no reference");
        for (k, out) in outputs.iter().enumerate().skip(1) {
            let msg = out
                .unwrap_or_else(|| panic!("motion {m} step {k}: no twist; {:?}", odo.counters()));
            assert_eq!(msg.header.stamp_ns, 1_000_000_000 + k as u64 * DT_NS);
            assert!((msg.interval - DT).abs() < 1e-12);
            let (e, nees, z) = error_and_nees(&msg, truth);
            let (et, er) = (e[0].hypot(e[1]) * DT, e[2].abs() * DT);
            worst_t = worst_t.max(et);
            worst_r = worst_r.max(er);
            worst_z = worst_z.max(z[0]).max(z[1]).max(z[2]);
            nees_sum += nees;
            n += 1;
            assert!(et < 0.01, "motion {m} step {k}: {et} m per interval");
            assert!(
                er < 0.5f64.to_radians(),
                "motion {m} step {k}: {er} rad per interval"
            );
        }
        let c = odo.counters();
        assert_eq!(c.published, 10, "motion {m}: {c:?}");
        assert_eq!(c.no_reference, 1);
    }
    let mean_nees = nees_sum / n as f64;
    let scans = motions().len() as f64 * 11.0;
    eprintln!(
        "worst error per interval {:.2} mm, {:.4}°; worst |e|/σ {:.2}; mean NEES {:.3} (3 if \
         exact) over {n}; {:.0} µs per scan",
        worst_t * 1e3,
        worst_r.to_degrees(),
        worst_z,
        mean_nees,
        COST_NS.with(|c| c.get()) as f64 / scans / 1e3
    );
    // The scaled covariance bounds every error within 3σ on each axis, and is not so loose that
    // the EKF would ignore it (an NEES of 0.03 would mean σ ten times too large).
    assert!(worst_z < 3.0, "an error beyond 3σ: {worst_z}");
    assert!(
        (0.03..3.0).contains(&mean_nees),
        "mean NEES {mean_nees} out of range"
    );
}

#[test]
fn scan_odometry_refuses_a_featureless_corridor_along_its_axis() {
    let world = World::corridor();
    let mut odo = ScanOdometry::new(&config()).unwrap();
    let outputs = drive(
        &world,
        &mut odo,
        [0.0, 0.05, 0.0],
        [0.3, 0.0, 0.0],
        [0.0; 3],
        10,
        5,
    );
    assert!(outputs.iter().all(Option::is_none), "{outputs:?}");
    let c = odo.counters();
    eprintln!("corridor: {c:?}");
    assert_eq!(c.published, 0);
    assert_eq!(c.degenerate, 10, "{c:?}");
}

#[test]
fn scan_odometry_counts_first_scan_bad_intervals_and_invalid_scans() {
    let world = World::room();
    let mut odo = ScanOdometry::new(&config()).unwrap();
    let still = state_with_twist([0.0; 3]);
    let pose = [0.0, 0.0, 0.0];
    assert!(
        odo.offer(&world.scan(pose, 1_000, 1), Some(&still))
            .is_none()
    );
    // Too long (0.5 s > 3.5 periods at 10 Hz), then back in time, then the same stamp.
    assert!(
        odo.offer(&world.scan(pose, 500_001_000, 2), Some(&still))
            .is_none()
    );
    assert!(
        odo.offer(&world.scan(pose, 1_000, 3), Some(&still))
            .is_none()
    );
    assert!(
        odo.offer(&world.scan(pose, 1_000, 4), Some(&still))
            .is_none()
    );
    // NaN in a range fails validation and leaves the reference in place.
    let mut bad = world.scan(pose, 100_001_000, 5);
    bad.ranges[7] = f64::NAN;
    assert!(odo.offer(&bad, Some(&still)).is_none());
    // The next good scan is matched against the one at 1 µs, without a state (no motion prior).
    let msg = odo
        .offer(&world.scan(pose, 100_001_000, 6), None)
        .expect("a twist");
    assert!(msg.twist.iter().all(|v| v.abs() < 0.05), "{msg:?}");
    assert_eq!(
        odo.counters(),
        ScanOdometryCounters {
            scans: 6,
            published: 1,
            no_reference: 1,
            invalid_scan: 1,
            interval_out_of_range: 3,
            ..ScanOdometryCounters::default()
        }
    );
}

#[test]
fn scan_odometry_is_bit_identical_between_runs() {
    let world = World::room();
    let run = || {
        let mut odo = ScanOdometry::new(&config()).unwrap();
        let outputs = drive(
            &world,
            &mut odo,
            [0.3, -0.2, 0.1],
            [0.3, 0.1, 0.4],
            [0.02, 0.0, -0.03],
            5,
            77,
        );
        outputs
            .iter()
            .flatten()
            .flat_map(|m| m.twist.iter().chain(&m.twist_cov).map(|v| v.to_bits()))
            .collect::<Vec<_>>()
    };
    let a = run();
    assert_eq!(a.len(), 5 * 12);
    assert_eq!(a, run());
}
