//! What every swivel node shares about the robot and the world (DESIGN §1).
//!
//! So far: the typed configuration ([`config`]) and the base-and-camera kinematics
//! ([`kinematics`]).

pub mod config;
pub mod kinematics;
