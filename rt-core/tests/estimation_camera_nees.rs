//! Consistency of the camera EKF on a synthetic joint motion, from quantised encoder ticks and
//! two jittered IMU streams paired by the differential IMU: Monte-Carlo NEES against the
//! chi-square band.
//!
//! The truth's joint rate is a smooth nominal motion plus a random walk with the configured
//! process-noise intensity; the base turns on its own at the same time. The encoder quantises the
//! true angle to 1000 ticks/rev; the IMUs sample the true rates at 150 Hz and stamp them with
//! ±0.5 ms jitter. The differential IMU's variance is fixed at the paper's 0.01, so for the rate
//! to be consistent the IMUs' noise here sums to exactly that (σ_base = 0.002 as configured, the
//! camera's the rest; the simulator's camera gyro is quieter, σ 0.01).
//!
//! What must hold: the angle is the integral of the rates; the filter adds γ process noise the
//! truth does not have, and the windowed encoder rates' errors cancel in their sum, so the angle's
//! NEES must stay below the band's upper end. The rate is fused at the sensor's own variance
//! (1e-4, the reference's), not at the windowed rate's quantisation variance (4.1e-3), precisely
//! because those errors cancel: so the rate alone is overconfident (its NEES is reported, not
//! bounded), and in exchange a bias between the two IMUs barely moves γ̂, which the second test
//! checks (issue 17).

mod estimation_support;

use estimation_support::{MS, S, nees_band};
use model::config::estimation::CameraEkf as CameraEkfConfig;
use model::config::{Config, Scenario};
use publishers::Header;
use publishers::msg::encoders::CameraEncoder;
use publishers::msg::imu::Imu;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use rt_core::estimation::{CameraEkf, CameraEncoderRate, DifferentialImu, FuseOutcome};

const RUNS: usize = 50;
const DURATION_S: u64 = 10;
const STEP_NS: u64 = 250_000;
const JITTER_NS: i64 = 500_000;
const TICKS_PER_REV: u32 = 1000;

/// The nominal joint rate: starting at rest, as the filter does (its initial variance is 1e-9),
/// with accelerations (≤ 0.09 rad/s²) that a constant-rate model tracks with a lag well below its
/// σ.
fn nominal_rate(t: f64) -> f64 {
    0.6 * (0.15 * t).sin()
}

fn base_rate(t: f64) -> f64 {
    0.5 * (0.3 * t).sin()
}

struct Outcome {
    /// (rate NEES, angle NEES) at each evaluation second.
    nees: Vec<(f64, f64)>,
    /// The angle's error at the end, rad.
    final_angle_error: f64,
    outcomes: Vec<FuseOutcome>,
    pairs: u64,
    unpaired: u64,
}

fn imu(stamp_ns: u64, rate_z: f64) -> Imu {
    Imu {
        header: Header { stamp_ns, seq: 0 },
        gyro: [0.0, 0.0, rate_z],
        accel: [0.0; 3],
    }
}

fn run(cfg: &CameraEkfConfig, camera_gyro_sigma: f64, camera_gyro_bias: f64, seed: u64) -> Outcome {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut ekf = CameraEkf::new(cfg, 0.0);
    let mut encoder = CameraEncoderRate::new(TICKS_PER_REV, 2.0);
    let mut pairing = DifferentialImu::from_config(cfg);
    let tick = std::f64::consts::TAU / f64::from(TICKS_PER_REV);
    let base_noise = Normal::new(0.0, 0.002).unwrap();
    let cam_noise = Normal::new(0.0, camera_gyro_sigma).unwrap();
    let walk = Normal::new(0.0, (cfg.process_noise.vyaw * STEP_NS as f64 * 1e-9).sqrt()).unwrap();

    let (mut angle, mut offset) = (0.0_f64, 0.0_f64);
    let mut nees = Vec::new();
    let mut final_angle_error = 0.0;
    let mut outcomes = Vec::new();
    let mut pairs = 0;
    let (mut k_enc, mut k_base, mut k_cam) = (1u64, 1u64, 1u64);
    let mut t_ns = 0;
    let jitter =
        |rng: &mut ChaCha8Rng, t: u64| (t as i64 + rng.random_range(-JITTER_NS..=JITTER_NS)) as u64;
    while t_ns < DURATION_S * S {
        let t = t_ns as f64 * 1e-9;
        let dt = STEP_NS as f64 * 1e-9;
        angle += (nominal_rate(t) + offset) * dt;
        offset += walk.sample(&mut rng);
        t_ns += STEP_NS;
        let t = t_ns as f64 * 1e-9;
        let rate = nominal_rate(t) + offset;

        if k_enc * 10 * MS == t_ns {
            let ticks = (angle / tick).floor() as i64;
            let msg = CameraEncoder {
                header: Header {
                    stamp_ns: t_ns,
                    seq: k_enc,
                },
                ticks,
            };
            if let Some(sample) = encoder.update(&msg) {
                outcomes.push(ekf.fuse_encoder(&sample));
            }
            k_enc += 1;
        }
        // The IMUs sample at k/150 s (rounded to the step) and stamp with jitter.
        if on_step(k_base) == t_ns {
            let z = base_rate(t) + base_noise.sample(&mut rng);
            pairing.push_base(&imu(jitter(&mut rng, t_ns), z));
            k_base += 1;
        }
        if on_step(k_cam) == t_ns {
            let z = base_rate(t) + rate + camera_gyro_bias + cam_noise.sample(&mut rng);
            pairing.push_camera(&imu(jitter(&mut rng, t_ns), z));
            k_cam += 1;
        }
        while let Some((stamp, diff)) = pairing.pop_pair() {
            pairs += 1;
            outcomes.push(ekf.fuse_differential_rate(stamp, diff));
        }
        if t_ns % S == 0 {
            let e = ekf.estimate_at(t_ns);
            let rate_err = e.rate - rate;
            let angle_err = e.angle - angle;
            final_angle_error = angle_err;
            nees.push((
                rate_err * rate_err / e.rate_var,
                angle_err * angle_err / e.angle_var,
            ));
        }
    }
    Outcome {
        nees,
        final_angle_error,
        outcomes,
        pairs,
        unpaired: pairing.unpaired(),
    }
}

fn on_step(k: u64) -> u64 {
    (k * S / 150 + STEP_NS / 2) / STEP_NS * STEP_NS
}

/// Pooled rate NEES, run-averaged angle NEES per instant, all outcomes, pairs and unpaired.
fn monte_carlo(
    cfg: &CameraEkfConfig,
    camera_gyro_sigma: f64,
) -> (f64, Vec<f64>, Vec<FuseOutcome>, u64, u64) {
    let mut rate = 0.0;
    let mut angle = vec![0.0; DURATION_S as usize];
    let mut outcomes = Vec::new();
    let (mut pairs, mut unpaired) = (0, 0);
    for seed in 0..RUNS as u64 {
        let r = run(cfg, camera_gyro_sigma, 0.0, seed);
        assert_eq!(r.nees.len(), DURATION_S as usize);
        for (acc, (ra, an)) in angle.iter_mut().zip(r.nees) {
            rate += ra / (RUNS as f64 * DURATION_S as f64);
            *acc += an / RUNS as f64;
        }
        outcomes.extend(r.outcomes);
        pairs += r.pairs;
        unpaired += r.unpaired;
    }
    (rate, angle, outcomes, pairs, unpaired)
}

#[test]
fn the_angle_is_not_overconfident_and_every_sample_is_fused() {
    let cfg = Config::default_for(Scenario::Hh).estimation.camera_ekf;
    let sigma_cam = (cfg.differential_imu_variance - 0.002_f64.powi(2)).sqrt();
    let (rate, angle, outcomes, pairs, unpaired) = monte_carlo(&cfg, sigma_cam);
    let (low, high) = nees_band(1, RUNS * DURATION_S as usize);
    eprintln!("rate NEES {rate:.3}, band [{low:.3}, {high:.3}]");
    let (_, angle_high) = nees_band(1, RUNS);
    for (i, an) in angle.iter().enumerate() {
        eprintln!("t = {} s: angle NEES {an:.3} (< {angle_high:.3})", i + 1);
    }
    let count = |o| outcomes.iter().filter(|&&x| x == o).count();
    eprintln!(
        "fused {} late {} gated {} pairs {pairs} unpaired {unpaired}",
        count(FuseOutcome::Fused),
        count(FuseOutcome::Late),
        count(FuseOutcome::Gated)
    );
    // Reported, not bounded: the rate is fused at the sensor's variance (see the module doc).
    eprintln!("rate NEES {rate:.1} (the χ² band would be [{low:.2}, {high:.2}])");
    // ±0.5 ms jitter is inside the 2 ms tolerance: every IMU sample pairs, and every pair and
    // encoder sample is fused (pairs are decided after the base moved on, so they come late).
    assert_eq!(unpaired, 0);
    assert_eq!(pairs, (RUNS as u64) * (DURATION_S * 150 - 1));
    assert_eq!(
        count(FuseOutcome::Fused) + count(FuseOutcome::Late),
        outcomes.len()
    );
    assert!(count(FuseOutcome::Late) > 0);
    for (i, an) in angle.iter().enumerate() {
        assert!(*an < angle_high, "t = {} s: angle NEES {an}", i + 1);
    }
}

#[test]
fn a_bias_between_the_imus_barely_moves_the_angle() {
    // 0.02 rad/s between the two gyros (200 times the simulator's stationary σ, so that 10 s
    // show it): integrated alone it is 0.2 rad. The encoder's rate, fused at its own variance,
    // carries ~98 % of the weight, so the bias moves γ̂ by a few mrad; fused at the windowed
    // rate's quantisation variance it carried ~61 % and moved γ̂ by 0.08 rad. The same seed with
    // and without the bias draws the same noise, so the difference is the bias's effect alone
    // (the rest, about 13 mrad here, is the window's 20 ms lag at 0.6 rad/s and the ticks'
    // rounding down, which do not grow).
    let cfg = Config::default_for(Scenario::Hh).estimation.camera_ekf;
    let sigma_cam = (cfg.differential_imu_variance - 0.002_f64.powi(2)).sqrt();
    for seed in 0..10 {
        let biased = run(&cfg, sigma_cam, 0.02, seed).final_angle_error;
        let unbiased = run(&cfg, sigma_cam, 0.0, seed).final_angle_error;
        assert!(
            (biased - unbiased).abs() < 0.01,
            "seed {seed}: the bias moved γ̂ by {} rad in 10 s",
            biased - unbiased
        );
    }
}
