//! Consistency of the robot EKF on synthetic sensor streams: Monte-Carlo NEES against the
//! chi-square band.
//!
//! The truth follows the stochastic model the filter assumes around a smooth nominal curve: the
//! specific force that would keep the body twist on the nominal path (so the IMUs read the
//! centripetal ω×v too), plus random walks of the acceleration and yaw rate and white velocity
//! noise with the configured process-noise intensities. The sensors have exactly the noise the
//! filter assumes: wheel odometry at 100 Hz, both IMUs at 150 Hz (the camera's already in the base
//! frame), ICP at 10 Hz with a correlated covariance.
//!
//! Which states can be consistent: the twist is measured directly, so its NEES must lie in the
//! band. The pose is only integrated: θ is known to a fraction of a milliradian, so the
//! first-order Δt·Q discretisation (which drops the in-step integral of the yaw-rate noise) and
//! the lag of a constant-rate model would show as overconfidence; the configured pose process
//! noise covers that, with margin. Its NEES must therefore stay below the band's upper end (never
//! overconfident). The accelerations lag the nominal curve's jerk (a constant-acceleration model)
//! and are not tested for consistency.

mod estimation_support;

use estimation_support::{MS, S, angle_diff, nees, nees_band};
use model::config::estimation::RobotEkf as RobotEkfConfig;
use model::config::{Config, Scenario};
use nalgebra::{Cholesky, Matrix3, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use rt_core::estimation::{FuseOutcome, RobotEkf};

const RUNS: usize = 50;
const DURATION_S: u64 = 10;
/// Truth integration step, ns.
const STEP_NS: u64 = 250_000;

/// The truth: pose, body twist and the specific force, and the random-walk offsets.
#[derive(Clone, Copy)]
struct Truth {
    x: f64,
    y: f64,
    theta: f64,
    vx: f64,
    vy: f64,
    omega_offset: f64,
    accel_offset: [f64; 2],
}

/// The nominal body velocity, its derivative and the nominal yaw rate: starting at rest with zero
/// acceleration, as the filter does (its initial covariance is 1e-9).
fn nominal_twist(t: f64) -> ([f64; 2], [f64; 2], f64) {
    let v = [
        0.3 * (1.0 - (0.5 * t).cos()),
        0.15 * (1.0 - (0.3 * t).cos()),
    ];
    let dv = [0.15 * (0.5 * t).sin(), 0.045 * (0.3 * t).sin()];
    (v, dv, 0.8 * (0.4 * t).sin() * (0.2 * t).sin())
}

impl Truth {
    fn omega(&self, t: f64) -> f64 {
        nominal_twist(t).2 + self.omega_offset
    }

    /// The specific force: what would keep the nominal twist (v̇_nom + ω_nom×v_nom), plus the
    /// random-walk offset. The truth's twist wanders off the nominal by the process noise.
    fn accel(&self, t: f64) -> [f64; 2] {
        let (v, dv, w) = nominal_twist(t);
        [
            dv[0] - w * v[1] + self.accel_offset[0],
            dv[1] + w * v[0] + self.accel_offset[1],
        ]
    }

    fn step(&mut self, t: f64, dt: f64, q: &[f64; 8], rng: &mut ChaCha8Rng) {
        let a = self.accel(t);
        let w = self.omega(t);
        let (s, c) = self.theta.sin_cos();
        self.x += (c * self.vx - s * self.vy) * dt;
        self.y += (s * self.vx + c * self.vy) * dt;
        self.theta += w * dt;
        // v̇ = a − ω×v, plus white velocity noise.
        let gauss = |var: f64, rng: &mut ChaCha8Rng| {
            Normal::new(0.0, (var * dt).sqrt()).unwrap().sample(rng)
        };
        let (vx, vy) = (self.vx, self.vy);
        self.vx += (a[0] + w * vy) * dt + gauss(q[3], rng);
        self.vy += (a[1] - w * vx) * dt + gauss(q[4], rng);
        self.omega_offset += gauss(q[5], rng);
        self.accel_offset[0] += gauss(q[6], rng);
        self.accel_offset[1] += gauss(q[7], rng);
    }
}

/// One run's result.
struct Run {
    /// NEES of the twist and of the pose at each evaluation second.
    nees: Vec<(f64, f64)>,
    /// Every fusion's outcome.
    outcomes: Vec<FuseOutcome>,
}

fn run(cfg: &RobotEkfConfig, seed: u64) -> Run {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let pn = &cfg.process_noise;
    let q = [pn.x, pn.y, pn.yaw, pn.vx, pn.vy, pn.vyaw, pn.ax, pn.ay];
    let (v0, _, _) = nominal_twist(0.0);
    let mut truth = Truth {
        x: 1.0,
        y: -0.5,
        theta: 0.3,
        vx: v0[0],
        vy: v0[1],
        omega_offset: 0.0,
        accel_offset: [0.0; 2],
    };
    let mut ekf = RobotEkf::new(cfg, [truth.x, truth.y, truth.theta]);

    let noise = |var: f64| Normal::new(0.0, var.sqrt()).unwrap();
    let wheel = noise(cfg.wheel_odom_variance);
    let gyro = noise(cfg.imu_gyro_variance);
    let accel = noise(cfg.imu_accel_variance);
    let icp_cov = Matrix3::new(4e-4, 1.5e-4, 0.0, 1.5e-4, 3e-4, -2e-5, 0.0, -2e-5, 1e-4);
    let icp_l = Cholesky::new(icp_cov).unwrap().l();
    let std = Normal::new(0.0, 1.0).unwrap();

    let mut out = Vec::new();
    let mut outcomes = Vec::new();
    let end = DURATION_S * S;
    let mut t_ns = 0;
    // Next sample index of each stream: wheel 100 Hz, base IMU 150 Hz, camera IMU 150 Hz
    // offset by 2 ms, ICP 10 Hz offset by 5 ms.
    let (mut k_wheel, mut k_imu, mut k_cam, mut k_icp) = (1u64, 1u64, 0u64, 0u64);
    while t_ns < end {
        t_ns += STEP_NS;
        let t = t_ns as f64 * 1e-9;
        truth.step(
            t - STEP_NS as f64 * 1e-9,
            STEP_NS as f64 * 1e-9,
            &q,
            &mut rng,
        );
        // Sensors whose sample instant lies in this step sample the truth at its end (stamps
        // are exact multiples of the step).
        if k_wheel * 10 * MS == t_ns {
            let z = [
                truth.vx + wheel.sample(&mut rng),
                truth.vy + wheel.sample(&mut rng),
                truth.omega(t) + wheel.sample(&mut rng),
            ];
            outcomes.push(ekf.fuse_wheel_odometry(t_ns, z));
            k_wheel += 1;
        }
        if imu_stamp(k_imu, 0) == t_ns {
            let a = truth.accel(t);
            let z = [a[0] + accel.sample(&mut rng), a[1] + accel.sample(&mut rng)];
            let w = truth.omega(t) + gyro.sample(&mut rng);
            outcomes.push(ekf.fuse_imu_base(t_ns, w, z));
            k_imu += 1;
        }
        if imu_stamp(k_cam, 2 * MS) == t_ns {
            let a = truth.accel(t);
            let z = [a[0] + accel.sample(&mut rng), a[1] + accel.sample(&mut rng)];
            outcomes.push(ekf.fuse_imu_camera(t_ns, z));
            k_cam += 1;
        }
        if 5 * MS + k_icp * 100 * MS == t_ns {
            let n = icp_l * Vector3::from_fn(|_, _| std.sample(&mut rng));
            let z = [truth.vx + n.x, truth.vy + n.y, truth.omega(t) + n.z];
            let cov: [f64; 9] = icp_cov.transpose().as_slice().try_into().unwrap();
            outcomes.push(ekf.fuse_icp_odometry(t_ns, z, &cov));
            k_icp += 1;
        }
        if t_ns % S == 0 {
            let e = ekf.estimate_at(t_ns);
            let twist_err = [
                e.twist[0] - truth.vx,
                e.twist[1] - truth.vy,
                e.twist[2] - truth.omega(t),
            ];
            let pose_err = [
                e.pose[0] - truth.x,
                e.pose[1] - truth.y,
                angle_diff(e.pose[2], truth.theta),
            ];
            out.push((nees(twist_err, &e.twist_cov), nees(pose_err, &e.pose_cov)));
        }
    }
    Run {
        nees: out,
        outcomes,
    }
}

/// IMU stamps at 150 Hz, rounded to the truth step so that they fall on it.
fn imu_stamp(k: u64, offset_ns: u64) -> u64 {
    let exact = offset_ns + k * S / 150;
    (exact + STEP_NS / 2) / STEP_NS * STEP_NS
}

/// Over all runs: the twist NEES pooled over runs and evaluation instants, the run-averaged pose
/// NEES at each instant, and the outcomes of every fusion.
fn monte_carlo(cfg: &RobotEkfConfig) -> (f64, Vec<f64>, Vec<FuseOutcome>) {
    let mut twist = 0.0;
    let mut pose = vec![0.0; DURATION_S as usize];
    let mut outcomes = Vec::new();
    for seed in 0..RUNS as u64 {
        let r = run(cfg, seed);
        assert_eq!(r.nees.len(), DURATION_S as usize);
        for (acc, (tw, po)) in pose.iter_mut().zip(r.nees) {
            twist += tw / (RUNS as f64 * DURATION_S as f64);
            *acc += po / RUNS as f64;
        }
        outcomes.extend(r.outcomes);
    }
    (twist, pose, outcomes)
}

#[test]
fn twist_nees_is_in_the_chi_square_band_and_pose_is_not_overconfident() {
    let cfg = Config::default_for(Scenario::Hh).estimation.robot_ekf;
    let (twist, pose, outcomes) = monte_carlo(&cfg);
    // The instants are 1 s apart, far beyond the twist errors' correlation time (≈ 0.1 s), so
    // the pooled samples are independent: runs·instants·3 degrees of freedom.
    let (low, high) = nees_band(3, RUNS * DURATION_S as usize);
    eprintln!("twist NEES {twist:.3}, band [{low:.3}, {high:.3}]");
    assert!(twist > low && twist < high, "twist NEES {twist}");
    let (_, pose_high) = nees_band(3, RUNS);
    for (i, po) in pose.iter().enumerate() {
        eprintln!("t = {} s: pose NEES {po:.3} (< {pose_high:.3})", i + 1);
        assert!(*po < pose_high, "t = {} s: pose NEES {po}", i + 1);
    }
    // In-order streams: everything is fused, but for the few honest samples beyond 5σ that the
    // gate must reject (≈ 2 expected of 200 000 with consistent noise).
    let gated = outcomes
        .iter()
        .filter(|&&o| o == FuseOutcome::Gated)
        .count();
    let fused = outcomes
        .iter()
        .filter(|&&o| o == FuseOutcome::Fused)
        .count();
    eprintln!("{fused} fused, {gated} gated");
    assert!(gated <= 10, "{gated} gated");
    assert_eq!(fused + gated, outcomes.len());
}

#[test]
fn robot_localizations_velocity_model_is_overconfident_when_the_imu_reads_centripetal_force() {
    // The same physical truth, filtered with v̇ = a: the model mistakes ω×v for a change of
    // velocity, which the wheel odometry then keeps correcting.
    let mut cfg = Config::default_for(Scenario::Hh).estimation.robot_ekf;
    cfg.rotating_frame_coupling = false;
    let (twist, _, _) = monte_carlo(&cfg);
    let (_, high) = nees_band(3, RUNS * DURATION_S as usize);
    eprintln!("twist NEES without coupling {twist:.3}");
    assert!(twist > high, "twist NEES {twist}");
}
