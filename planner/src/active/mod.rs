//! The exploring planner (DESIGN §6): the SLAM back end, iRotate's exploration and the obstacles
//! for the NMPC, joined into one node ([`node`]) and put on a transport ([`process`]).
//!
//! [`odometry_frame`] keeps the fix-free odometry frame SLAM's odometry edges come from;
//! [`outputs`] writes what a finished run leaves in its directory (map, trajectory, closures,
//! map statistics).

pub mod node;
pub mod odometry_frame;
pub mod outputs;
pub mod process;

pub use node::{ActivePlanner, ActivePlannerError, MapSample};
pub use process::ActiveProcess;
