//! What a control recording carries besides the ticks, so that it replays on its own: one
//! [`RecordingInfo`] first (the resolved configuration and the build that recorded it), and a
//! [`Keyframe`] of the control state every [`KEYFRAME_INTERVAL_TICKS`] ticks (tick 0 included),
//! where a replay may start.
//!
//! Both are fixed-size `#[repr(C)]` records like every other recorded payload; the variable part
//! (the node's postcard bytes, the info's JSON) is length-prefixed inside.

use bytemuck::{Pod, Zeroable};
use serde::{Deserialize, Serialize};

use crate::node::ControlNode;
use crate::node::snapshot::SnapshotError;

/// The recorder topic of keyframes.
pub const KEYFRAME_TOPIC: &str = "rt/keyframe";
/// The recorder type name of [`Keyframe`].
pub const KEYFRAME_TYPE_NAME: &str = "swivel.rt.Keyframe";
/// The recorder topic of the recording's [`RecordingInfo`].
pub const INFO_TOPIC: &str = "rt/info";
/// The recorder type name of [`InfoRecord`].
pub const INFO_TYPE_NAME: &str = "swivel.rt.RecordingInfo";

/// Ticks between keyframes: 10 s at the default 100 Hz. At about 10 KiB each (the node's state
/// fills a third of [`KEYFRAME_CAPACITY`]), they add about 1 % to a recording.
pub const KEYFRAME_INTERVAL_TICKS: u64 = 1000;
/// Bytes a keyframe can hold of the node's state.
pub const KEYFRAME_CAPACITY: usize = 32 * 1024;
/// Bytes the info record can hold of its JSON.
pub const INFO_CAPACITY: usize = 32 * 1024;
/// Version of the keyframe and info layouts; a replay refuses others. 2: messages name the
/// position-fix frame they are in (`State::fixes`, `Obstacles::fixes`) and the node's state
/// holds the fix frames (a format-1 recording's zero frame numbers would be refused after nine
/// fixes). 3: the node's state holds the encoder outlier counters and the follower's resume
/// point (issue 18 items 2 and 3).
pub const FORMAT_VERSION: u32 = 3;

/// The control state before tick `tick` ran: the node's and the executive's.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub struct Keyframe {
    /// The tick that runs next from this state.
    pub tick: u64,
    /// Its release time, ns.
    pub release_ns: u64,
    /// The executive's held command (wheel and joint rates, rad/s) for a tick in hold mode.
    pub held: [f64; 4],
    /// [`FORMAT_VERSION`].
    pub version: u32,
    /// Bytes of `state` in use.
    pub len: u32,
    /// [`ControlNode::save_state`]'s bytes.
    pub state: [u8; KEYFRAME_CAPACITY],
}

impl std::fmt::Debug for Keyframe {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Keyframe")
            .field("tick", &self.tick)
            .field("release_ns", &self.release_ns)
            .field("len", &self.len)
            .finish_non_exhaustive()
    }
}

impl Keyframe {
    /// Fills `self` with `node`'s state before `tick`, without allocating.
    pub fn capture(
        &mut self,
        tick: u64,
        release_ns: u64,
        held: [f64; 4],
        node: &ControlNode,
    ) -> Result<(), SnapshotError> {
        let len = node.save_state(&mut self.state)?;
        self.tick = tick;
        self.release_ns = release_ns;
        self.held = held;
        self.version = FORMAT_VERSION;
        self.len = len as u32;
        Ok(())
    }

    /// The node's bytes, or `None` if the length field is out of range.
    pub fn state_bytes(&self) -> Option<&[u8]> {
        self.state.get(..self.len as usize)
    }
}

/// Which clock the recorded ticks ran on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RecordedClock {
    /// A lockstep executive's simulated time.
    Simulated,
    /// The real-time loop's `CLOCK_MONOTONIC`.
    Wall,
}

/// What a replay needs to rebuild the node, and what says whether it can expect the same bits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RecordingInfo {
    /// [`FORMAT_VERSION`].
    pub format: u32,
    /// `swivel <version>` of the recording build.
    pub producer: String,
    /// The build's target and profile (same binary and flags ⇒ same bits; see [`BuildId`]).
    pub build: BuildId,
    pub clock: RecordedClock,
    /// The resolved configuration ([`model::config::Config::to_toml_string`]).
    pub config_toml: String,
    /// The odometry frame's start pose (x, y, θ) and camera angle.
    pub initial_pose: [f64; 3],
    pub initial_camera_angle: f64,
    /// The executive's restart count of the recording process (0 for the first).
    pub incarnation: u32,
}

/// The parts of a build that change floating-point results or the code that computes them.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct BuildId {
    pub version: String,
    pub target_arch: String,
    pub target_os: String,
    /// `release` or `debug` (debug builds check overflow and may take other code paths).
    pub profile: String,
    /// Target features that change float code (FMA contracts multiply-adds in glam).
    pub fma: bool,
    /// A hash of the sources behind the control node's bits ([`SOURCE_HASH`]). Empty in
    /// recordings made before it existed, which then never match.
    #[serde(default)]
    pub sources: String,
}

/// The hash of the sources this binary was built from: `rt-core/src`, `model/src`,
/// `publishers/src` and `Cargo.lock` (FNV-1a 64, `rt-core/build.rs`).
pub const SOURCE_HASH: &str = env!("SWIVEL_SOURCE_HASH");

impl BuildId {
    /// This build's.
    pub fn current() -> Self {
        Self {
            version: env!("CARGO_PKG_VERSION").to_owned(),
            target_arch: std::env::consts::ARCH.to_owned(),
            target_os: std::env::consts::OS.to_owned(),
            profile: if cfg!(debug_assertions) {
                "debug"
            } else {
                "release"
            }
            .to_owned(),
            fma: cfg!(target_feature = "fma"),
            sources: SOURCE_HASH.to_owned(),
        }
    }
}

impl RecordingInfo {
    /// The info of a recording made now by this build.
    pub fn new(
        config: &model::config::Config,
        clock: RecordedClock,
        initial_pose: [f64; 3],
        initial_camera_angle: f64,
        incarnation: u32,
    ) -> Self {
        Self {
            format: FORMAT_VERSION,
            producer: format!("swivel {}", env!("CARGO_PKG_VERSION")),
            build: BuildId::current(),
            clock,
            config_toml: config.to_toml_string(),
            initial_pose,
            initial_camera_angle,
            incarnation,
        }
    }
}

/// [`RecordingInfo`] as a fixed-size record: its JSON, length-prefixed.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub struct InfoRecord {
    pub version: u32,
    pub len: u32,
    pub json: [u8; INFO_CAPACITY],
}

impl std::fmt::Debug for InfoRecord {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("InfoRecord")
            .field("version", &self.version)
            .field("len", &self.len)
            .finish_non_exhaustive()
    }
}

/// Why an info record could not be made or read.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum InfoError {
    #[error("the recording info takes {len} bytes, more than the {INFO_CAPACITY} it may")]
    TooLarge { len: usize },
    #[error("the recording info is format {found}, this build reads {FORMAT_VERSION}")]
    Version { found: u32 },
    #[error("the recording info cannot be read: {0}")]
    Decode(String),
}

impl InfoRecord {
    /// Encodes `info`.
    pub fn encode(info: &RecordingInfo) -> Result<Box<Self>, InfoError> {
        let json = serde_json::to_vec(info).map_err(|e| InfoError::Decode(e.to_string()))?;
        if json.len() > INFO_CAPACITY {
            return Err(InfoError::TooLarge { len: json.len() });
        }
        let mut record: Box<Self> = bytemuck::zeroed_box();
        record.version = FORMAT_VERSION;
        record.len = json.len() as u32;
        record.json[..json.len()].copy_from_slice(&json);
        Ok(record)
    }

    /// Decodes the info.
    pub fn decode(&self) -> Result<RecordingInfo, InfoError> {
        if self.version != FORMAT_VERSION {
            return Err(InfoError::Version {
                found: self.version,
            });
        }
        let json = self
            .json
            .get(..self.len as usize)
            .ok_or_else(|| InfoError::Decode(format!("length {} out of range", self.len)))?;
        serde_json::from_slice(json).map_err(|e| InfoError::Decode(e.to_string()))
    }
}
