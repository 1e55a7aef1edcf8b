//! Shared helpers of the simulator's tests: small worlds, noise-free configurations, driving.
#![allow(dead_code)]

use std::borrow::Cow;

use model::config::Config;
use model::grid::{Cell, OccupancyGrid};
use model::map_io;
use model::world::{StartPose, World};
use nalgebra::Vector3;
use publishers::Header;
use publishers::msg::control::MotorCommand;
use sim_bridge::{STEP_NS, SimNode};

/// A rectangular room with free interior [0, w] × [0, h] (m), 0.1 m walls, unknown outside, at
/// 0.05 m; `movers` is YAML for the `movers` key (empty for none).
pub fn room(w: f64, h: f64, movers: &str) -> World {
    let mut grid = OccupancyGrid::new(
        ((w + 1.0) / 0.05).round() as usize,
        ((h + 1.0) / 0.05).round() as usize,
        0.05,
        [-0.5, -0.5],
        Cell::Unknown,
    )
    .unwrap();
    grid.fill_rect([-0.1, -0.1], [w + 0.1, h + 0.1], Cell::Occupied);
    grid.fill_rect([0.0, 0.0], [w, h], Cell::Free);
    world_from(grid, movers)
}

/// The world of `grid`, with `movers` YAML appended.
pub fn world_from(grid: OccupancyGrid, movers: &str) -> World {
    let mut yaml = map_io::to_yaml(&grid, "room.pgm", None, &["test room"]);
    if !movers.is_empty() {
        yaml += &format!("movers:\n{movers}");
    }
    let pgm = map_io::to_pgm(&grid, "test room");
    let map = map_io::parse("room.yaml", &yaml, |_| Ok(Cow::Owned(pgm.clone()))).unwrap();
    World::from_map("room", map).unwrap()
}

/// The default configuration with every noise, slip and jitter set to zero.
pub fn noise_free() -> Config {
    let mut c = Config::default();
    c.robot.wheel_slip.sigma = 0.0;
    let s = &mut c.sensors;
    s.imu.accel_noise = 0.0;
    s.imu.gyro_noise_base = 0.0;
    s.imu.gyro_noise_camera = 0.0;
    s.imu.gyro_drift = 0.0;
    s.imu.timestamp_jitter = 0.0;
    s.wheel_encoders.rate_noise = 0.0;
    s.camera_encoder.rate_noise = 0.0;
    s.lidar.range_noise = 0.0;
    s.camera.bearing_noise = 0.0;
    s.camera.depth_noise = 0.0;
    c
}

pub fn pose(x: f64, y: f64, yaw: f64) -> StartPose {
    StartPose { x, y, yaw }
}

/// Drives a node step by step, sending a fresh command every 10 ms (100 Hz).
pub struct Driver {
    pub node: SimNode,
    pub step: u64,
    seq: u64,
}

impl Driver {
    pub fn new(node: SimNode) -> Self {
        Self {
            node,
            step: 0,
            seq: 0,
        }
    }

    pub fn now(&self) -> u64 {
        self.step * STEP_NS
    }

    /// A command with a fresh header.
    pub fn command(&mut self, wheel_rates: [f64; 3], joint_rate: f64) -> MotorCommand {
        self.seq += 1;
        MotorCommand {
            header: Header {
                stamp_ns: self.now(),
                seq: self.seq,
            },
            wheel_rates,
            joint_rate,
            source_stamp_ns: 0,
        }
    }

    /// Body twist [vx, vy, ω] and camera rate for `seconds`, then calls `each` on every tick.
    pub fn drive<F>(&mut self, twist: [f64; 3], camera_rate: f64, seconds: f64, mut each: F)
    where
        F: FnMut(&sim_bridge::SimTick<'_>),
    {
        let k = *self.node.plant().kinematics();
        let rates = k.motor_rates(&Vector3::from(twist), camera_rate);
        let steps = (seconds * 1000.0).round() as u64;
        for i in 0..steps {
            let command = (i % 10 == 0).then(|| self.command(rates.wheels, rates.joint));
            self.step += 1;
            let now = self.now();
            let tick = self.node.step(now, command.as_ref()).unwrap();
            each(&tick);
        }
    }

    /// Steps without commands.
    pub fn idle<F: FnMut(&sim_bridge::SimTick<'_>)>(&mut self, seconds: f64, mut each: F) {
        for _ in 0..(seconds * 1000.0).round() as u64 {
            self.step += 1;
            let now = self.now();
            let tick = self.node.step(now, None).unwrap();
            each(&tick);
        }
    }
}
