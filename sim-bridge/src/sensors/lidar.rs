//! The 2-D laser range finder (reference §6): beams evenly over 360° from −π, cast through the
//! grid and the movers from the base centre, Gaussian range noise, quantised to the range
//! resolution. A beam with nothing within [range_min, range_max] (or a first return closer than
//! range_min) reads +∞; a noisy reading is kept inside the limits. The scan is a snapshot at its
//! step, not a sweep.

use std::f64::consts::{PI, TAU};

use glam::DVec2;
use model::config::sensors::Lidar as LidarConfig;
use publishers::Header;
use publishers::msg::scan::Scan;
use rand_chacha::ChaCha8Rng;

use crate::cast::Caster;
use crate::movers::Movers;
use crate::rng;

#[derive(Debug, Clone)]
pub struct LidarModel {
    beams: usize,
    range_min: f64,
    range_max: f64,
    noise: f64,
    resolution: f64,
    /// Beam directions in the laser frame, unit vectors.
    directions: Vec<DVec2>,
    /// This scan's beam directions in the world, and what each hit.
    world: Vec<DVec2>,
    hits: Vec<Option<f64>>,
    rng: ChaCha8Rng,
    seq: u64,
}

impl LidarModel {
    pub fn new(config: &LidarConfig, rng: ChaCha8Rng) -> Self {
        let increment = TAU / config.beams as f64;
        Self {
            beams: config.beams,
            range_min: config.range_min,
            range_max: config.range_max,
            noise: config.range_noise,
            resolution: config.range_resolution,
            directions: (0..config.beams)
                .map(|i| DVec2::from_angle(-PI + i as f64 * increment))
                .collect(),
            world: vec![DVec2::X; config.beams],
            hits: vec![None; config.beams],
            rng,
            seq: 0,
        }
    }

    /// A scan at `now_ns` from `position` with the base at `yaw`.
    pub fn scan(
        &mut self,
        out: &mut Scan,
        now_ns: u64,
        caster: &Caster,
        movers: &Movers,
        position: DVec2,
        yaw: f64,
    ) {
        out.header = Header {
            stamp_ns: now_ns,
            seq: self.seq,
        };
        self.seq += 1;
        out.angle_min = -PI;
        out.angle_increment = TAU / self.beams as f64;
        out.range_min = self.range_min;
        out.range_max = self.range_max;
        out.count = self.beams as u32;
        out.reserved = 0;
        let heading = DVec2::from_angle(yaw);
        for (world, beam) in self.world.iter_mut().zip(&self.directions) {
            *world = heading.rotate(*beam);
        }
        caster.hits(
            movers,
            position,
            &self.world,
            self.range_max,
            &mut self.hits,
        );
        for i in 0..self.beams {
            out.ranges[i] = match self.hits[i] {
                Some(d) if d >= self.range_min => self.measure(d),
                _ => f64::INFINITY,
            };
        }
        for range in &mut out.ranges[self.beams..] {
            *range = 0.0;
        }
    }

    fn measure(&mut self, d: f64) -> f64 {
        let noisy = if self.noise > 0.0 {
            d + self.noise * rng::normal(&mut self.rng)
        } else {
            d
        };
        let quantised = if self.resolution > 0.0 {
            (noisy / self.resolution).round() * self.resolution
        } else {
            noisy
        };
        quantised.clamp(self.range_min, self.range_max)
    }
}
