//! Valid, non-trivial messages of every type, for the transport tests.
#![allow(dead_code)]

use bytemuck::Zeroable;
use publishers::Header;
use publishers::msg::camera::CameraFrame;
use publishers::msg::control::{ControlStatus, MotorCommand};
use publishers::msg::diagnostics::Diagnostics;
use publishers::msg::encoders::{CameraEncoder, WheelEncoders};
use publishers::msg::ground_truth::GroundTruth;
use publishers::msg::imu::Imu;
use publishers::msg::localization::{IcpOdometry, LocFix};
use publishers::msg::plan::{Headings, Obstacles, Plan};
use publishers::msg::scan::Scan;
use publishers::msg::state::State;

/// A deterministic value in [lo, hi) that differs per (k, i), with all mantissa bits in play.
pub fn value(k: u64, i: usize, lo: f64, hi: f64) -> f64 {
    let mut x = k
        .wrapping_mul(0x9E37_79B9_7F4A_7C15)
        .wrapping_add((i as u64).wrapping_mul(0xBF58_476D_1CE4_E5B9));
    x ^= x >> 31;
    x = x.wrapping_mul(0x94D0_49BB_1331_11EB);
    x ^= x >> 29;
    lo + (hi - lo) * ((x >> 11) as f64 / (1u64 << 53) as f64)
}

pub fn header(k: u64) -> Header {
    Header {
        stamp_ns: 1_000_000 * (k + 1),
        seq: k,
    }
}

fn diag_cov<const N: usize>(k: u64, n: usize) -> [f64; N] {
    let mut c = [0.0; N];
    for i in 0..n {
        c[i * n + i] = value(k, i, 1e-6, 0.5);
    }
    if n > 1 {
        let off = value(k, 99, -1e-7, 1e-7);
        c[1] = off;
        c[n] = off;
    }
    c
}

pub fn imu(k: u64) -> Imu {
    Imu {
        header: header(k),
        gyro: [
            value(k, 0, -3.0, 3.0),
            value(k, 1, -3.0, 3.0),
            value(k, 2, -3.0, 3.0),
        ],
        accel: [
            value(k, 3, -9.0, 9.0),
            value(k, 4, -9.0, 9.0),
            value(k, 5, -9.0, 9.0),
        ],
    }
}

pub fn wheel_encoders(k: u64) -> WheelEncoders {
    WheelEncoders {
        header: header(k),
        ticks: [k as i64 * 17, -(k as i64) * 5, 1 << 40],
    }
}

pub fn camera_encoder(k: u64) -> CameraEncoder {
    CameraEncoder {
        header: header(k),
        ticks: -(k as i64) * 3,
    }
}

pub fn scan(k: u64) -> Scan {
    let mut s = Scan::zeroed();
    s.header = header(k);
    s.angle_min = -std::f64::consts::PI;
    s.angle_increment = std::f64::consts::PI / 180.0;
    s.range_min = 0.1;
    s.range_max = 50.0;
    s.count = 360;
    for (i, r) in s.ranges.iter_mut().enumerate() {
        *r = if i % 7 == 0 {
            f64::INFINITY
        } else {
            value(k, i, 0.1, 50.0)
        };
    }
    s
}

pub fn camera(k: u64) -> CameraFrame {
    let mut c = CameraFrame::zeroed();
    c.header = header(k);
    c.fov = 69.4_f64.to_radians();
    c.depth_min = 0.4;
    c.depth_max = 4.0;
    c.ray_count = 140;
    c.ray_angle_increment = c.fov / 140.0;
    c.ray_angle_min = -0.5 * c.fov + 0.5 * c.ray_angle_increment;
    c.feature_count = 500;
    for i in 0..500 {
        c.feature_word[i] = (k as u32).wrapping_mul(2654435761).wrapping_add(i as u32) % 1000;
        c.feature_bearing[i] = value(k, i, -0.5 * c.fov, 0.5 * c.fov);
        c.feature_depth[i] = value(k, i + 1000, 0.4, 4.0);
    }
    for i in 0..140 {
        c.ray_depth[i] = if i % 11 == 0 {
            f64::INFINITY
        } else {
            value(k, i + 2000, 0.4, 4.0)
        };
    }
    c
}

pub fn ground_truth(k: u64) -> GroundTruth {
    GroundTruth {
        header: header(k),
        pose: [
            value(k, 0, -10.0, 10.0),
            value(k, 1, -10.0, 10.0),
            value(k, 2, -3.1, 3.1),
        ],
        twist: [
            value(k, 3, -1.0, 1.0),
            value(k, 4, -1.0, 1.0),
            value(k, 5, -1.0, 1.0),
        ],
        camera_angle: value(k, 6, -3.1, 3.1),
        camera_rate: value(k, 7, -1.0, 1.0),
        wheel_rotation: [
            value(k, 8, 0.0, 900.0),
            value(k, 9, 0.0, 900.0),
            value(k, 10, 0.0, 900.0),
        ],
        joint_rotation: value(k, 11, 0.0, 100.0),
        collisions: k,
    }
}

pub fn motor_command(k: u64) -> MotorCommand {
    MotorCommand {
        header: header(k),
        wheel_rates: [
            value(k, 0, -25.0, 25.0),
            value(k, 1, -25.0, 25.0),
            value(k, 2, -25.0, 25.0),
        ],
        joint_rate: value(k, 3, -1.0, 1.0),
        // A sample taken up to 1 ms before the command.
        source_stamp_ns: header(k).stamp_ns - k % 1_000_000,
    }
}

pub fn state(k: u64) -> State {
    State {
        header: header(k),
        robot_pose: [
            value(k, 0, -5.0, 5.0),
            value(k, 1, -5.0, 5.0),
            value(k, 2, -3.0, 3.0),
        ],
        robot_pose_cov: diag_cov(k, 3),
        robot_twist: [
            value(k, 3, -1.0, 1.0),
            value(k, 4, -1.0, 1.0),
            value(k, 5, -1.0, 1.0),
        ],
        robot_twist_cov: diag_cov(k + 1, 3),
        camera_angle: value(k, 6, -3.0, 3.0),
        camera_angle_var: value(k, 7, 0.0, 0.1),
        camera_rate: value(k, 8, -1.0, 1.0),
        camera_rate_var: value(k, 9, 0.0, 0.1),
        merged_pose: [
            value(k, 10, -5.0, 5.0),
            value(k, 11, -5.0, 5.0),
            value(k, 12, -3.0, 3.0),
        ],
        merged_pose_cov: diag_cov(k + 2, 3),
        merged_twist: [
            value(k, 13, -1.0, 1.0),
            value(k, 14, -1.0, 1.0),
            value(k, 15, -2.0, 2.0),
        ],
        merged_twist_cov: diag_cov(k + 3, 3),
        slam_source: (k % 2) as u32,
        fixes: k as u32,
    }
}

pub fn control_status(k: u64) -> ControlStatus {
    ControlStatus {
        header: header(k),
        plan_id: k + 7,
        waypoint_index: (k % 5) as u32,
        state: (k % 6) as u32,
        solver_iterations: 3,
        consecutive_failures: 0,
        kkt: value(k, 0, 0.0, 0.01),
        distance_to_waypoint: value(k, 1, 0.0, 3.0),
    }
}

pub fn icp_odometry(k: u64) -> IcpOdometry {
    IcpOdometry {
        header: header(k),
        twist: [
            value(k, 0, -1.0, 1.0),
            value(k, 1, -1.0, 1.0),
            value(k, 2, -1.0, 1.0),
        ],
        twist_cov: diag_cov(k, 3),
        interval: 0.1,
        inlier_ratio: value(k, 3, 0.5, 1.0),
    }
}

pub fn loc_fix(k: u64) -> LocFix {
    LocFix {
        header: header(k),
        position: [value(k, 0, -5.0, 5.0), value(k, 1, -5.0, 5.0)],
        position_cov: diag_cov(k, 2),
    }
}

pub fn plan(k: u64) -> Plan {
    let mut p = Plan::zeroed();
    p.header = header(k);
    p.plan_id = k + 1;
    p.count = 100;
    for (i, w) in p.waypoints[..100].iter_mut().enumerate() {
        w.position = [value(k, 2 * i, -5.0, 5.0), value(k, 2 * i + 1, -5.0, 5.0)];
        w.heading = value(k, 500 + i, -3.1, 3.1);
        w.must_reach_heading = (i % 2) as u32;
    }
    p
}

pub fn headings(k: u64) -> Headings {
    let mut h = Headings::zeroed();
    h.header = header(k);
    h.count = 3;
    for i in 0..3 {
        h.headings[i] = value(k, i, -3.1, 3.1);
        h.scores[i] = 40.0 + i as f64;
    }
    h
}

pub fn obstacles(k: u64) -> Obstacles {
    let mut o = Obstacles::zeroed();
    o.header = header(k);
    o.count = 10;
    for (i, ob) in o.obstacles.iter_mut().enumerate() {
        ob.position = [value(k, 2 * i, -5.0, 5.0), value(k, 2 * i + 1, -5.0, 5.0)];
        ob.velocity = [value(k, 40 + i, -0.5, 0.5), 0.0];
        ob.tracked = (i % 2) as u32;
    }
    o
}

pub fn diagnostics(k: u64) -> Diagnostics {
    Diagnostics {
        header: header(k),
        node: (k % 3) as u32,
        reserved: 0,
        received: k * 100,
        rejected: k,
        dropped: 2,
        gated: 3,
        deadline_misses: 4,
        solver_failures: 5,
        stale_inputs: 6,
        restarts: 0,
        safety_scaled: 7,
        safety_stopped: 8,
        command_ticks: k * 100,
        command_reversals: 9,
        command_variation: 0.25 * k as f64,
    }
}
