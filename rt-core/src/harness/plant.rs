//! A noise-free kinematic plant for closed-loop tests and the timing harness: it turns motor
//! commands into motion through `model::kinematics` and samples the control node's sensors (both
//! IMUs, wheel and joint encoders) at their configured rates, exactly. The simulator with noise,
//! PIDs, worlds and ray casting is sim-bridge; this exists so rt-core can be tested and timed
//! without it.

use nalgebra::Vector3;

use model::config::Config;
use model::kinematics::OmniKinematics;
use publishers::Header;
use publishers::msg::control::MotorCommand;
use publishers::msg::encoders::{CameraEncoder, WheelEncoders};
use publishers::msg::imu::Imu;

use std::f64::consts::TAU;

/// The sensor messages produced between two ticks, oldest first. Buffers are reused: after the
/// first ticks, filling them does not allocate.
#[derive(Debug, Default)]
pub struct SensorBatch {
    pub imu_base: Vec<Imu>,
    pub imu_camera: Vec<Imu>,
    pub wheel_encoders: Vec<WheelEncoders>,
    pub camera_encoder: Vec<CameraEncoder>,
}

impl SensorBatch {
    /// Empty buffers with room for `n` messages per stream.
    pub fn with_capacity(n: usize) -> Self {
        Self {
            imu_base: Vec::with_capacity(n),
            imu_camera: Vec::with_capacity(n),
            wheel_encoders: Vec::with_capacity(n),
            camera_encoder: Vec::with_capacity(n),
        }
    }

    pub fn clear(&mut self) {
        self.imu_base.clear();
        self.imu_camera.clear();
        self.wheel_encoders.clear();
        self.camera_encoder.clear();
    }
}

/// The true state of the plant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantState {
    /// x, y (m), θ (rad, unwrapped).
    pub pose: [f64; 3],
    /// Camera joint angle γ relative to the base, rad (unwrapped).
    pub camera_angle: f64,
    /// Body twist vx, vy (m/s), ω (rad/s) being applied.
    pub twist: [f64; 3],
    /// Joint rate γ̇ being applied, rad/s.
    pub joint_rate: f64,
    /// Cumulative angle of each wheel, rad.
    pub wheel_angles: [f64; 3],
}

/// Periodic sampler: stamps at round(k·period) ns.
#[derive(Debug, Clone, Copy)]
struct Sampler {
    rate_hz: f64,
    k: u64,
}

impl Sampler {
    fn next_ns(&self) -> u64 {
        (self.k as f64 * 1e9 / self.rate_hz).round() as u64
    }
}

/// The plant.
#[derive(Debug, Clone)]
pub struct ExactPlant {
    kinematics: OmniKinematics,
    state: PlantState,
    time_ns: u64,
    imu: Sampler,
    wheels: Sampler,
    joint: Sampler,
    wheel_ticks_per_rev: f64,
    joint_ticks_per_rev: f64,
    seq: [u64; 4],
}

impl ExactPlant {
    /// A plant at rest at `pose` (x, y, θ) with the camera at `camera_angle`, at time 0.
    pub fn new(config: &Config, pose: [f64; 3], camera_angle: f64) -> Self {
        let s = &config.sensors;
        Self {
            kinematics: OmniKinematics::from_config(&config.robot),
            state: PlantState {
                pose,
                camera_angle,
                twist: [0.0; 3],
                joint_rate: 0.0,
                wheel_angles: [0.0; 3],
            },
            time_ns: 0,
            imu: Sampler {
                rate_hz: s.imu.rate_hz,
                k: 0,
            },
            wheels: Sampler {
                rate_hz: s.wheel_encoders.rate_hz,
                k: 0,
            },
            joint: Sampler {
                rate_hz: s.camera_encoder.rate_hz,
                k: 0,
            },
            wheel_ticks_per_rev: f64::from(s.wheel_encoders.ticks_per_rev),
            joint_ticks_per_rev: f64::from(s.camera_encoder.ticks_per_rev),
            seq: [0; 4],
        }
    }

    pub fn state(&self) -> PlantState {
        self.state
    }

    pub fn time_ns(&self) -> u64 {
        self.time_ns
    }

    /// Applies a motor command from now on: the wheels and the joint turn at exactly the commanded
    /// rates (no motor dynamics), so the base moves with the forward kinematics of those rates.
    pub fn apply(&mut self, command: &MotorCommand) {
        let w = Vector3::from(command.wheel_rates);
        let twist = self.kinematics.body_twist_from_wheel_rates(&w);
        self.state.twist = [twist[0], twist[1], twist[2]];
        self.state.joint_rate = command.joint_rate;
    }

    /// Moves time forward to `t_ns`, appending every sensor sample stamped in (now, t_ns] to `out`.
    pub fn advance_to(&mut self, t_ns: u64, out: &mut SensorBatch) {
        loop {
            let next = self
                .imu
                .next_ns()
                .min(self.wheels.next_ns())
                .min(self.joint.next_ns());
            if next > t_ns {
                break;
            }
            self.integrate_to(next);
            if self.imu.next_ns() == next {
                self.imu.k += 1;
                self.sample_imus(next, out);
            }
            if self.wheels.next_ns() == next {
                self.wheels.k += 1;
                self.sample_wheels(next, out);
            }
            if self.joint.next_ns() == next {
                self.joint.k += 1;
                self.sample_joint(next, out);
            }
        }
        self.integrate_to(t_ns);
    }

    /// Exact motion under a constant body twist (an arc), and constant wheel and joint rates.
    fn integrate_to(&mut self, t_ns: u64) {
        if t_ns <= self.time_ns {
            return;
        }
        let dt = (t_ns - self.time_ns) as f64 * 1e-9;
        self.time_ns = t_ns;
        let [vx, vy, w] = self.state.twist;
        let th0 = self.state.pose[2];
        let th1 = th0 + w * dt;
        let (dx, dy) = if w.abs() < 1e-12 {
            let (s, c) = th0.sin_cos();
            ((vx * c - vy * s) * dt, (vx * s + vy * c) * dt)
        } else {
            let (s0, c0) = th0.sin_cos();
            let (s1, c1) = th1.sin_cos();
            (
                (vx * (s1 - s0) + vy * (c1 - c0)) / w,
                (vx * (c0 - c1) + vy * (s1 - s0)) / w,
            )
        };
        self.state.pose = [self.state.pose[0] + dx, self.state.pose[1] + dy, th1];
        self.state.camera_angle += self.state.joint_rate * dt;
        let rates = self
            .kinematics
            .wheel_rates_from_body(&Vector3::from(self.state.twist));
        for i in 0..3 {
            self.state.wheel_angles[i] += rates[i] * dt;
        }
    }

    fn header(&mut self, i: usize, stamp_ns: u64) -> Header {
        self.seq[i] += 1;
        Header {
            stamp_ns,
            seq: self.seq[i],
        }
    }

    fn sample_imus(&mut self, t: u64, out: &mut SensorBatch) {
        let [vx, vy, w] = self.state.twist;
        // Specific force of a constant-twist motion in the body frame: ω × v (gravity removed).
        let a = [-w * vy, w * vx];
        let mut base: Imu = bytemuck::Zeroable::zeroed();
        base.header = self.header(0, t);
        base.gyro = [0.0, 0.0, w];
        base.accel = [a[0], a[1], 0.0];
        out.imu_base.push(base);
        // The camera IMU sits on the joint axis and turns with the camera by γ.
        let (s, c) = self.state.camera_angle.sin_cos();
        let mut cam: Imu = bytemuck::Zeroable::zeroed();
        cam.header = self.header(1, t);
        cam.gyro = [0.0, 0.0, w + self.state.joint_rate];
        cam.accel = [c * a[0] + s * a[1], -s * a[0] + c * a[1], 0.0];
        out.imu_camera.push(cam);
    }

    fn sample_wheels(&mut self, t: u64, out: &mut SensorBatch) {
        let mut m: WheelEncoders = bytemuck::Zeroable::zeroed();
        m.header = self.header(2, t);
        for i in 0..3 {
            m.ticks[i] =
                (self.state.wheel_angles[i] / TAU * self.wheel_ticks_per_rev).floor() as i64;
        }
        out.wheel_encoders.push(m);
    }

    fn sample_joint(&mut self, t: u64, out: &mut SensorBatch) {
        let mut m: CameraEncoder = bytemuck::Zeroable::zeroed();
        m.header = self.header(3, t);
        m.ticks = (self.state.camera_angle / TAU * self.joint_ticks_per_rev).floor() as i64;
        out.camera_encoder.push(m);
    }
}
