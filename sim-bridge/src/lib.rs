//! swivel's simulation node: the world, the robot plant, its sensors and their noise (DESIGN §5).
//!
//! [`SimNode`] is a pure node (DESIGN §2): [`SimNode::step`] advances the physics by one 1 ms step
//! to the time it is handed and returns what the sensors produce at that instant; it reads no
//! clock, does no I/O, spawns no thread, allocates nothing after construction, and draws all its
//! noise from ChaCha streams derived from its seed, so the same seed, configuration and command
//! sequence give bit-identical messages.
//!
//! - [`node`]: the node, its tick and counters, and the sensor timing rule
//! - [`plant`]: wheel motors, wheel slip, the camera joint, pose integration and collisions
//! - [`sensors`]: IMUs, encoders, the lidar and the camera
//! - [`texture`]: the visual features on the world's surfaces
//! - [`movers`]: moving obstacles (people and carts) declared by the world
//! - [`cast`]: exact grid ray casting accelerated by a clearance field, plus the movers
//! - [`ground_truth`]: the TUM trajectory writer
//! - [`recording`]: what `sim.mcap` holds, with the per-topic switch
//! - [`replay`]: a recording's sensor messages as a schedule to publish again (the sensor player)
//! - [`command_latency`]: the real-time process's log of the commands it takes (end-to-end latency)
//!
//! Geometry inside the simulator is glam's `DVec2`; messages carry plain arrays.

pub mod cast;
pub mod command_latency;
pub mod error;
pub mod ground_truth;
pub mod movers;
pub mod node;
pub mod plant;
pub mod process;
pub mod recording;
pub mod replay;
mod rng;
pub mod sensors;
pub mod texture;
pub mod timing;

pub use error::{SimError, StepError};
pub use node::{NoProbe, Probe, SimCounters, SimNode, SimResume, SimTick, Stage};

/// The physics step, ns (DESIGN §2: the simulated clock advances in 1 ms steps).
pub const STEP_NS: u64 = 1_000_000;
/// The physics step, s.
pub const STEP_S: f64 = 1e-3;
/// Physics steps per second; no sensor may run faster.
pub const PHYSICS_RATE_HZ: f64 = 1000.0;
