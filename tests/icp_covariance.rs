//! The scan matcher's covariance against the truth on the simulator's own lidar scans (issue 17,
//! item 5): where `planner.slam.icp_covariance_scale` comes from, reproduced.
//!
//! Pairs of scans of the shipped apartment, cast by sim-bridge's lidar model (360 beams through
//! the 5 cm grid, σ 1 cm range noise, 1 cm resolution), from random free poses and one scan
//! interval of motion apart, go through the planner's scan odometry exactly as `odom/icp` is made.
//! The published twist is compared with the true one (the motion's logarithm over the interval)
//! and normalised by the published covariance: NEES, χ² with 3 degrees of freedom. The matcher's
//! own σ²(JᵀJ)⁻¹ (scale 1) treats the residuals as independent, but the walls are rasterised into
//! cells, so neighbouring beams' residuals share one cell edge's error: it is overconfident, by a
//! factor of about 3.4 in variance here. The configured scale (25, from an earlier measurement on
//! analytic synthetic scans) must at least cover that; it is 7× more cautious than these scans
//! need, which is left for a change measured by the paper's sweep (issue 17).

use glam::DVec2;
use model::config::Config;
use model::grid::Cell;
use model::world::World;
use planner::icp::Se2;
use planner::scan_odometry::ScanOdometry;
use publishers::msg::scan::Scan;
use publishers::msg::state::State;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sim_bridge::cast::Caster;
use sim_bridge::movers::Movers;
use sim_bridge::sensors::lidar::LidarModel;

const PAIRS: usize = 300;

/// The motion of a constant body twist over `dt`.
fn exp(twist: [f64; 3], dt: f64) -> Se2 {
    let [vx, vy, w] = twist.map(|v| v * dt);
    let (a, b) = if w.abs() < 1e-9 {
        (1.0, 0.5 * w)
    } else {
        (w.sin() / w, (1.0 - w.cos()) / w)
    };
    Se2::new(a * vx - b * vy, b * vx + a * vy, w)
}

/// Mean NEES of the published twists and the share inside the 95 % band, at `scale`.
fn twist_nees(scale: f64) -> (f64, f64, usize) {
    let mut config = Config::default();
    config.planner.slam.icp_covariance_scale = scale;
    let world = World::load("apartment").unwrap();
    let grid = &world.map.grid;
    let caster = Caster::new(grid);
    let movers = Movers::new(&[]);
    let interval = 1.0 / config.sensors.lidar.rate_hz;
    let mut lidar = LidarModel::new(&config.sensors.lidar, ChaCha8Rng::seed_from_u64(3));
    let mut rng = ChaCha8Rng::seed_from_u64(17);
    let clear = |p: [f64; 2]| {
        (0..16).all(|k| {
            let a = k as f64 * std::f64::consts::TAU / 16.0;
            grid.cell_at([p[0] + 0.35 * a.cos(), p[1] + 0.35 * a.sin()]) == Cell::Free
        }) && grid.cell_at(p) == Cell::Free
    };
    let lo = grid.origin();
    let hi = [
        lo[0] + grid.width() as f64 * grid.resolution(),
        lo[1] + grid.height() as f64 * grid.resolution(),
    ];
    let (mut sum, mut inside, mut n) = (0.0, 0usize, 0usize);
    let mut scan: Scan = bytemuck::Zeroable::zeroed();
    let mut all = Vec::new();
    while n < PAIRS {
        let p = [
            rng.random_range(lo[0]..hi[0]),
            rng.random_range(lo[1]..hi[1]),
        ];
        if !clear(p) {
            continue;
        }
        let yaw = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
        // One scan interval at up to 0.5 m/s and 1 rad/s (the robot's limits, DESIGN §4).
        let twist = [
            rng.random_range(-0.5..0.5),
            rng.random_range(-0.5..0.5),
            rng.random_range(-1.0..1.0),
        ];
        let motion = exp(twist, interval);
        let start = Se2::new(p[0], p[1], yaw);
        let end = start.compose(&motion);
        if !clear([end.x, end.y]) {
            continue;
        }
        let mut odometry = ScanOdometry::new(&config).unwrap();
        let mut state: State = bytemuck::Zeroable::zeroed();
        // The EKF's twist as the prior, off by a typical estimate error.
        state.robot_twist = [twist[0] + 0.02, twist[1] - 0.02, twist[2] + 0.02];
        let stamp0 = 1_000_000_000u64;
        let stamp1 = stamp0 + (interval * 1e9).round() as u64;
        lidar.scan(
            &mut scan,
            stamp0,
            &caster,
            &movers,
            DVec2::new(p[0], p[1]),
            yaw,
        );
        assert!(odometry.offer(&scan, Some(&state)).is_none());
        lidar.scan(
            &mut scan,
            stamp1,
            &caster,
            &movers,
            DVec2::new(end.x, end.y),
            end.theta,
        );
        let Some(msg) = odometry.offer(&scan, Some(&state)) else {
            continue;
        };
        let truth = motion.log();
        let e = nalgebra::Vector3::from_fn(|i, _| msg.twist[i] - truth[i] / msg.interval);
        let cov = nalgebra::Matrix3::from_row_slice(&msg.twist_cov);
        let nees = e.dot(&cov.cholesky().expect("positive-definite").solve(&e));
        sum += nees;
        if (0.2158..=9.3484).contains(&nees) {
            inside += 1;
        }
        all.push(nees);
        n += 1;
    }
    all.sort_by(f64::total_cmp);
    eprintln!(
        "scale {scale}: NEES median {:.2}, p90 {:.1}, p99 {:.1}, max {:.1}, below band {:.0} %",
        all[n / 2],
        all[n * 9 / 10],
        all[n * 99 / 100],
        all[n - 1],
        100.0 * all.iter().filter(|v| **v < 0.2158).count() as f64 / n as f64
    );
    (sum / n as f64, inside as f64 / n as f64, n)
}

#[test]
fn the_scan_matchers_covariance_is_overconfident_and_the_configured_scale_covers_it() {
    let configured = Config::default().planner.slam.icp_covariance_scale;
    let (raw, raw_in, _) = twist_nees(1.0);
    let (scaled, scaled_in, n) = twist_nees(configured);
    eprintln!(
        "{n} scan pairs: mean NEES {raw:.1} ({:.0} % in the 95 % band) unscaled, {scaled:.2} \
         ({:.0} %) at scale {configured}; the scale that would give 3: {:.1}",
        100.0 * raw_in,
        100.0 * scaled_in,
        raw / 3.0
    );
    // Measured: 10.1 unscaled (median 7.8, p99 44: overconfident throughout, not a tail of bad
    // matches), so a scale of about 3.4 would be consistent; at 25 the mean is 0.40.
    assert!(
        raw > 9.35,
        "the unscaled matcher is no longer overconfident: mean NEES {raw}"
    );
    assert!(
        scaled <= 6.0,
        "scale {configured} leaves the matcher overconfident: mean NEES {scaled}, consistent is 3 \
         (the scale that would give it: {:.1})",
        raw / 3.0
    );
}
