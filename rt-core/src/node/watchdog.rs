//! Input-age watchdog: the motors may move only while every motor-critical stream is fresh.

use model::config::rt::Stale;

/// Streams the watchdog tracks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Watched {
    WheelEncoders = 0,
    CameraEncoder = 1,
    ImuBase = 2,
    ImuCamera = 3,
    Obstacles = 4,
}

const WATCHED: usize = 5;

/// Newest accepted stamp of each watched stream, and the largest age each may have.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Watchdog {
    max_age_ns: [u64; WATCHED],
    last_ns: [Option<u64>; WATCHED],
}

fn ns(s: f64) -> u64 {
    (s * 1e9).round() as u64
}

impl Watchdog {
    pub fn new(stale: &Stale) -> Self {
        Self {
            max_age_ns: [
                ns(stale.wheel_encoders),
                ns(stale.camera_encoder),
                ns(stale.imu),
                ns(stale.imu),
                ns(stale.obstacles),
            ],
            last_ns: [None; WATCHED],
        }
    }

    /// A message of `stream` stamped `stamp_ns` was accepted.
    pub fn saw(&mut self, stream: Watched, stamp_ns: u64) {
        let slot = &mut self.last_ns[stream as usize];
        *slot = Some(slot.map_or(stamp_ns, |t| t.max(stamp_ns)));
    }

    /// Whether `stream` is missing or older than its limit at `now_ns`.
    pub fn is_stale(&self, stream: Watched, now_ns: u64) -> bool {
        match self.last_ns[stream as usize] {
            None => true,
            Some(t) => now_ns.saturating_sub(t) > self.max_age_ns[stream as usize],
        }
    }

    /// Whether any sensor the motors depend on is stale (obstacles only while `moving_on_plan`).
    pub fn motors_blocked(&self, now_ns: u64, moving_on_plan: bool) -> bool {
        [
            Watched::WheelEncoders,
            Watched::CameraEncoder,
            Watched::ImuBase,
            Watched::ImuCamera,
        ]
        .iter()
        .any(|&s| self.is_stale(s, now_ns))
            || (moving_on_plan && self.is_stale(Watched::Obstacles, now_ns))
    }
}
