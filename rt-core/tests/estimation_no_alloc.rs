//! No heap allocation on the estimation hot path: every per-measurement and per-tick method is
//! run under a counting allocator after construction.

mod estimation_support;

use estimation_support::{MS, config, imu};
use model::kinematics::OmniKinematics;
use publishers::Header;
use publishers::msg::encoders::{CameraEncoder, WheelEncoders};
use publishers::msg::state::SlamSource;
use rt_core::estimation::merged::state_message;
use rt_core::estimation::{CameraEkf, CameraEncoderRate, DifferentialImu, RobotEkf, WheelOdometry};
use test_support::alloc::{CountingAllocator, on_this_thread};

/// Counts allocations made by this thread (other test threads are not counted).
#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

fn allocations_in(f: impl FnOnce()) -> u64 {
    on_this_thread(f).1.allocations
}

#[test]
fn the_counter_sees_an_allocation() {
    assert_eq!(
        allocations_in(|| drop(std::hint::black_box(vec![1u8; 16]))),
        1
    );
}

#[test]
fn fusing_predicting_pairing_and_building_the_message_allocate_nothing() {
    let cfg = config();
    let est = &cfg.estimation;
    let kin = OmniKinematics::from_config(&cfg.robot);
    let mut robot = RobotEkf::new(&est.robot_ekf, [0.0; 3]);
    let mut camera = CameraEkf::new(&est.camera_ekf, 0.0);
    let mut wheels = WheelOdometry::new(kin, 2048, 0.01, 80.0);
    let mut joint = CameraEncoderRate::new(1000, 2.0);
    let mut pairing = DifferentialImu::from_config(&est.camera_ekf);
    let cov = [4e-4, 0.0, 0.0, 0.0, 4e-4, 0.0, 0.0, 0.0, 1e-4];

    let n = allocations_in(|| {
        for k in 1..=300u64 {
            let t = k * 10 * MS;
            let ticks = [k as i64, -(k as i64), 2 * k as i64];
            let w = WheelEncoders {
                header: Header {
                    stamp_ns: t,
                    seq: k,
                },
                ticks,
            };
            if let Some((stamp, twist)) = wheels.update(&w) {
                robot.fuse_wheel_odometry(stamp, twist);
            }
            let _ = wheels.twist_covariance();
            let c = CameraEncoder {
                header: Header {
                    stamp_ns: t,
                    seq: k,
                },
                ticks: k as i64,
            };
            if let Some(sample) = joint.update(&c) {
                camera.fuse_encoder(&sample);
            }
            pairing.push_base(&imu(t, 0.01, [0.0; 2]));
            pairing.push_camera(&imu(t + 100_000, 0.5, [0.0; 2]));
            while let Some((stamp, rate)) = pairing.pop_pair() {
                camera.fuse_differential_rate(stamp, rate);
            }
            robot.fuse_imu_base(t, 0.01, [0.0, 0.0]);
            robot.fuse_imu_camera(t, [0.0, 0.0]);
            if k % 10 == 0 {
                robot.fuse_icp_odometry(t - 30 * MS, [0.1, 0.0, 0.0], &cov);
                robot.fuse_loc_fix(
                    t.saturating_sub(800 * MS),
                    [0.0, 0.0],
                    &[0.01, 0.0, 0.0, 0.01],
                );
                robot.fuse_wheel_odometry(t, [f64::NAN, 0.0, 0.0]);
            }
            let r = robot.estimate_at(t + 5 * MS);
            let e = camera.estimate_at(t + 5 * MS);
            std::hint::black_box(state_message(&r, &e, SlamSource::Merged));
            std::hint::black_box((robot.counters(), camera.counters(), robot.state()));
        }
        pairing.flush();
    });
    assert_eq!(n, 0, "{n} allocations on the hot path");
    // The loop did work: fusions of every kind happened.
    let c = robot.counters();
    assert!(
        c.fused > 500 && c.late > 0 && c.too_old > 0 && c.invalid > 0,
        "{c:?}"
    );
    assert!(camera.counters().fused > 200);
}
