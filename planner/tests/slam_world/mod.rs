//! A synthetic world for the SLAM back end's tests: walls as line segments carrying visual words,
//! a robot driven through a script of straight runs and turns, odometry with injected heading
//! drift, and the camera frames and scans the sensors would give.

#![allow(dead_code)] // each test file uses a different part

use bytemuck::Zeroable;
use planner::graph::Pose2;
use planner::slam::{FrameInput, FrameOutcome, OdometrySample, SlamBackend};
use publishers::msg::camera::{CAMERA_MAX_FEATURES, CAMERA_MAX_RAYS, CameraFrame};
use publishers::msg::scan::{SCAN_BEAMS, Scan};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

pub const FOV: f64 = 69.4 * std::f64::consts::PI / 180.0;
pub const DEPTH_MIN: f64 = 0.4;
pub const DEPTH_MAX: f64 = 4.0;
/// Simulation step: camera frames every 2 steps (15 Hz), scans every 3 (10 Hz).
pub const STEP_NS: u64 = 33_333_333;

/// Walls and the features on them.
#[derive(Debug, Clone, Default)]
pub struct World {
    pub walls: Vec<[[f64; 2]; 2]>,
    pub features: Vec<(u32, [f64; 2])>,
}

impl World {
    /// The four walls of the rectangle `[min, max]`.
    pub fn room(min: [f64; 2], max: [f64; 2]) -> Self {
        let c = [min, [max[0], min[1]], max, [min[0], max[1]]];
        World {
            walls: (0..4).map(|i| [c[i], c[(i + 1) % 4]]).collect(),
            features: Vec::new(),
        }
    }

    /// Features every `spacing` m along the segment `a`–`b` (which should lie on a wall), the
    /// k-th with word `word(k)`.
    pub fn features_along(
        &mut self,
        a: [f64; 2],
        b: [f64; 2],
        spacing: f64,
        mut word: impl FnMut(usize) -> u32,
    ) {
        let len = (b[0] - a[0]).hypot(b[1] - a[1]);
        let n = (len / spacing).floor() as usize;
        for k in 0..=n {
            let s = (k as f64 * spacing + 0.5 * (len - n as f64 * spacing)) / len;
            let p = [a[0] + s * (b[0] - a[0]), a[1] + s * (b[1] - a[1])];
            self.features.push((word(k), p));
        }
    }

    /// Distance along the ray from `origin` at `angle` to the nearest wall.
    pub fn cast(&self, origin: [f64; 2], angle: f64) -> Option<f64> {
        let (dy, dx) = angle.sin_cos();
        let mut best: Option<f64> = None;
        for [a, b] in &self.walls {
            let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
            let den = dx * ey - dy * ex;
            if den.abs() < 1e-12 {
                continue;
            }
            let (wx, wy) = (a[0] - origin[0], a[1] - origin[1]);
            let t = (wx * ey - wy * ex) / den;
            let u = (wx * dy - wy * dx) / den;
            if t > 1e-9 && (-1e-9..=1.0 + 1e-9).contains(&u) && best.is_none_or(|b| t < b) {
                best = Some(t);
            }
        }
        best
    }

    /// The camera frame at camera pose `camera` (world frame): features in view and range with a
    /// line of sight, with σ = `noise` m per axis, and 256 depth rays across the field of view.
    pub fn camera_frame(
        &self,
        camera: Pose2,
        stamp_ns: u64,
        noise: f64,
        rng: &mut ChaCha8Rng,
    ) -> CameraFrame {
        let mut f = CameraFrame::zeroed();
        f.header.stamp_ns = stamp_ns;
        f.fov = FOV;
        f.depth_min = DEPTH_MIN;
        f.depth_max = DEPTH_MAX;
        f.ray_angle_min = -0.5 * FOV;
        f.ray_angle_increment = FOV / (CAMERA_MAX_RAYS - 1) as f64;
        f.ray_count = CAMERA_MAX_RAYS as u32;
        for i in 0..CAMERA_MAX_RAYS {
            let a = camera.theta + f.ray_angle_min + i as f64 * f.ray_angle_increment;
            f.ray_depth[i] = match self.cast([camera.x, camera.y], a) {
                Some(d) if (DEPTH_MIN..=DEPTH_MAX).contains(&d) => d,
                _ => f64::INFINITY,
            };
        }
        let normal = Normal::new(0.0, noise.max(1e-12)).unwrap();
        let inv = camera.inverse();
        let mut n = 0;
        for &(word, w) in &self.features {
            let c = inv.compose(&Pose2::new(w[0], w[1], 0.0));
            let (bearing, depth) = (c.y.atan2(c.x), c.x.hypot(c.y));
            if bearing.abs() > 0.5 * FOV || !(DEPTH_MIN..=DEPTH_MAX).contains(&depth) {
                continue;
            }
            let a = camera.theta + bearing;
            if self
                .cast([camera.x, camera.y], a)
                .is_some_and(|d| d < depth - 1e-3)
            {
                continue;
            }
            let (x, y) = (c.x + normal.sample(rng), c.y + normal.sample(rng));
            let (bearing, depth) = (y.atan2(x), x.hypot(y));
            if n < CAMERA_MAX_FEATURES
                && bearing.abs() <= 0.5 * FOV
                && (DEPTH_MIN..=DEPTH_MAX).contains(&depth)
            {
                f.feature_word[n] = word;
                f.feature_bearing[n] = bearing;
                f.feature_depth[n] = depth;
                n += 1;
            }
        }
        f.feature_count = n as u32;
        f
    }

    /// The 360-beam scan at base pose `base`, σ = `noise` m on each range.
    pub fn scan(&self, base: Pose2, stamp_ns: u64, noise: f64, rng: &mut ChaCha8Rng) -> Scan {
        let mut s = Scan::zeroed();
        s.header.stamp_ns = stamp_ns;
        s.angle_min = -std::f64::consts::PI;
        s.angle_increment = 2.0 * std::f64::consts::PI / SCAN_BEAMS as f64;
        s.range_min = 0.1;
        s.range_max = 50.0;
        s.count = SCAN_BEAMS as u32;
        let normal = Normal::new(0.0, noise.max(1e-12)).unwrap();
        for i in 0..SCAN_BEAMS {
            let a = base.theta + s.bearing(i);
            s.ranges[i] = match self.cast([base.x, base.y], a) {
                Some(d) => (d + normal.sample(rng)).clamp(0.1, 50.0),
                None => f64::INFINITY,
            };
        }
        s
    }
}

/// One piece of the robot's motion: for `seconds`, forward speed `v` (m/s), base yaw rate `w`
/// (rad/s) and camera joint rate `wc` (rad/s). A piece moves or turns, never both, so the
/// per-step integration is exact.
#[derive(Debug, Clone, Copy)]
pub struct Move {
    pub seconds: f64,
    pub v: f64,
    pub w: f64,
    pub wc: f64,
}

pub fn straight(distance: f64, v: f64) -> Move {
    Move {
        seconds: distance / v,
        v,
        w: 0.0,
        wc: 0.0,
    }
}

pub fn turn(angle: f64, w: f64) -> Move {
    Move {
        seconds: angle.abs() / w,
        v: 0.0,
        w: w * angle.signum(),
        wc: 0.0,
    }
}

/// How the odometry handed to SLAM is made.
#[derive(Debug, Clone, Copy)]
pub struct Odometry {
    /// Heading bias integrated into the odometry, rad/s.
    pub heading_drift: f64,
    /// Growth of the absolute covariance: position variance per second on each axis (m²/s), the
    /// robot's yaw variance per second (rad²/s), and the camera joint's (rad²/s), which the
    /// merged estimate adds and `_NC` leaves out.
    pub q_xy: f64,
    pub q_yaw: f64,
    pub q_camera: f64,
    /// Whether the camera's variance is in the yaw (merged, x_sum) or not (`_NC`).
    pub merged: bool,
    /// Whether frames come with the latest scan (else no proximity closures).
    pub scans: bool,
}

impl Default for Odometry {
    fn default() -> Self {
        Odometry {
            heading_drift: 0.0,
            q_xy: 2e-4,
            q_yaw: 2e-5,
            q_camera: 1e-5,
            merged: true,
            scans: true,
        }
    }
}

/// A keyframe the run made, with what was true and what odometry said at it.
#[derive(Debug, Clone, Copy)]
pub struct KeyframeTruth {
    pub id: u32,
    pub stamp_ns: u64,
    /// True and odometry camera poses.
    pub truth: Pose2,
    pub odometry: Pose2,
    pub outcome: FrameOutcome,
}

/// Where a drive stands: continue a drive from the state the previous one ended in.
#[derive(Debug, Clone, Copy)]
pub struct DriveState {
    /// True and odometry base poses, camera angle.
    pub truth: Pose2,
    pub odometry: Pose2,
    pub gamma: f64,
    /// Simulation steps so far and their duration, s.
    pub step: u64,
    pub elapsed: f64,
}

impl DriveState {
    /// At rest at `start` with camera angle `gamma`, time 0.
    pub fn at(start: Pose2, gamma: f64) -> Self {
        DriveState {
            truth: start,
            odometry: start,
            gamma,
            step: 0,
            elapsed: 0.0,
        }
    }
}

/// What a drive produced.
pub struct Drive {
    pub keyframes: Vec<KeyframeTruth>,
    /// The last frame's true and odometry camera poses and stamp.
    pub last_truth: Pose2,
    pub last_odometry: Pose2,
    pub last_stamp_ns: u64,
    pub end: DriveState,
}

/// Drives `backend` through `world` along `script` from `start` (base pose, camera angle `gamma`),
/// offering every camera frame. Deterministic: the sensor noise comes from `seed`.
pub fn drive(
    backend: &mut SlamBackend,
    world: &World,
    start: Pose2,
    gamma: f64,
    script: &[Move],
    odometry: Odometry,
    seed: u64,
) -> Drive {
    drive_from(
        backend,
        world,
        DriveState::at(start, gamma),
        script,
        odometry,
        seed,
    )
}

/// [`drive`] from a given state (stamps continue from its step).
pub fn drive_from(
    backend: &mut SlamBackend,
    world: &World,
    from: DriveState,
    script: &[Move],
    odometry: Odometry,
    seed: u64,
) -> Drive {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let dt = STEP_NS as f64 * 1e-9;
    let mut st = from;
    let mut last_scan: Option<(Scan, Pose2)> = None;
    let mut out = Drive {
        keyframes: Vec::new(),
        last_truth: st.truth,
        last_odometry: st.odometry,
        last_stamp_ns: st.step * STEP_NS,
        end: st,
    };
    for m in script {
        let steps = (m.seconds / dt).round() as u64;
        for _ in 0..steps {
            let inc = Pose2::new(m.v * dt, 0.0, m.w * dt);
            st.truth = st.truth.compose(&inc);
            st.odometry = st.odometry.compose(&inc).compose(&Pose2::new(
                0.0,
                0.0,
                odometry.heading_drift * dt,
            ));
            st.gamma = model::angle::wrap(st.gamma + m.wc * dt);
            st.elapsed += dt;
            st.step += 1;
            let stamp = st.step * STEP_NS;
            if odometry.scans && st.step.is_multiple_of(3) {
                last_scan = Some((world.scan(st.truth, stamp, 0.005, &mut rng), st.odometry));
            }
            if !st.step.is_multiple_of(2) {
                continue;
            }
            let cam_truth = st.truth.compose(&Pose2::new(0.0, 0.0, st.gamma));
            let cam_odom = st.odometry.compose(&Pose2::new(0.0, 0.0, st.gamma));
            let frame = world.camera_frame(cam_truth, stamp, 0.003, &mut rng);
            let camera_var = if odometry.merged {
                odometry.q_camera * st.elapsed
            } else {
                0.0
            };
            let yaw = odometry.q_yaw * st.elapsed + camera_var + 1e-6;
            let xy = odometry.q_xy * st.elapsed + 1e-6;
            let input = FrameInput {
                stamp_ns: stamp,
                odometry: OdometrySample {
                    camera: cam_odom,
                    covariance: [xy, 0.0, 0.0, 0.0, xy, 0.0, 0.0, 0.0, yaw],
                },
                camera_angle: st.gamma,
                camera: &frame,
                scan: last_scan.as_ref().map(|(s, p)| (s, *p)),
            };
            let outcome = backend.offer(&input).expect("a valid frame");
            if let Some(id) = outcome.keyframe {
                out.keyframes.push(KeyframeTruth {
                    id,
                    stamp_ns: stamp,
                    truth: cam_truth,
                    odometry: cam_odom,
                    outcome,
                });
            }
            out.last_truth = cam_truth;
            out.last_odometry = cam_odom;
            out.last_stamp_ns = stamp;
        }
    }
    out.end = st;
    out
}

/// Position distance and absolute heading difference.
pub fn pose_error(a: &Pose2, b: &Pose2) -> (f64, f64) {
    (a.distance(b), model::angle::wrap(a.theta - b.theta).abs())
}
