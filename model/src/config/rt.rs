//! Section `rt`: the control node's real-time loop, scheduling, miss policy and input watchdogs.

use serde::{Deserialize, Serialize};

use super::validate::{
    Checked, Violation, count_at_least, count_at_most, count_within, not_above, positive_at_most,
    rate_hz, within,
};

/// Longest age a watchdog may allow a motor-critical input, s: past 10 s it guards nothing.
const MAX_STALE_AGE: f64 = 10.0;

/// Linux's CPU_SETSIZE: no CPU index at or above it can be pinned to.
const CPU_SET_SIZE: usize = 1024;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RtConfig {
    /// Fixed rate of the control loop, Hz.
    pub loop_rate_hz: f64,
    /// SCHED_FIFO priority of the loop thread, 1–99.
    pub sched_priority: u32,
    /// Lock all memory (mlockall) once the ports exist.
    pub lock_memory: bool,
    /// CPUs to pin the loop thread to; empty = no pinning.
    pub cpu_affinity: Vec<usize>,
    /// Consecutive missed deadlines after which the last command is held.
    pub miss_hold_count: u32,
    /// Consecutive missed deadlines after which the robot is stopped (zero command).
    pub miss_safe_stop_count: u32,
    pub stale: Stale,
    pub safety: Safety,
}

/// The safety layer between the NMPC and the motors (DESIGN §4; rt-core's `safety` module).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Safety {
    /// Check every command against the obstacle points.
    pub enabled: bool,
    /// Added to `robot.footprint_radius` for the swept disc, m.
    pub margin: f64,
    /// Deceleration the stopping distance assumes, m/s².
    pub deceleration: f64,
    /// Time from a command to the start of braking, s.
    pub latency: f64,
    /// Largest angle between the commanded and the actual direction of motion, rad.
    pub direction_uncertainty: f64,
}

/// Largest age of each motor-critical input before the command is zeroed, s.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Stale {
    /// Wheel encoders, s.
    pub wheel_encoders: f64,
    /// Camera-joint encoder, s.
    pub camera_encoder: f64,
    /// Each IMU, s.
    pub imu: f64,
    /// Obstacle list from the planner, s.
    pub obstacles: f64,
}

impl RtConfig {
    pub(crate) fn validate(&self) -> Checked {
        rate_hz("loop_rate_hz", self.loop_rate_hz)?;
        count_within("sched_priority", self.sched_priority, 1, 99)?;
        for (i, &cpu) in self.cpu_affinity.iter().enumerate() {
            if cpu >= CPU_SET_SIZE {
                return Err(Violation::new(
                    "cpu_affinity",
                    format!(
                        "holds CPU {cpu}, beyond the largest CPU index {}",
                        CPU_SET_SIZE - 1
                    ),
                ));
            }
            if self.cpu_affinity[..i].contains(&cpu) {
                return Err(Violation::new(
                    "cpu_affinity",
                    format!("holds CPU {cpu} twice"),
                ));
            }
        }
        count_at_least("miss_hold_count", self.miss_hold_count, 1)?;
        // Holding is the milder reaction, so it must come first.
        not_above(
            "miss_hold_count",
            self.miss_hold_count,
            "miss_safe_stop_count",
            self.miss_safe_stop_count,
        )?;
        // 100 s of missed deadlines at 100 Hz: a larger count never stops the robot.
        count_at_most("miss_safe_stop_count", self.miss_safe_stop_count, 10_000)?;
        for (field, age) in [
            ("stale.wheel_encoders", self.stale.wheel_encoders),
            ("stale.camera_encoder", self.stale.camera_encoder),
            ("stale.imu", self.stale.imu),
            ("stale.obstacles", self.stale.obstacles),
        ] {
            positive_at_most(field, age, MAX_STALE_AGE)?;
        }
        within("safety.margin", self.safety.margin, 0.0, 0.5)?;
        within("safety.deceleration", self.safety.deceleration, 0.1, 50.0)?;
        within("safety.latency", self.safety.latency, 0.0, 1.0)?;
        within(
            "safety.direction_uncertainty",
            self.safety.direction_uncertainty,
            0.0,
            std::f64::consts::FRAC_PI_2,
        )
    }
}
