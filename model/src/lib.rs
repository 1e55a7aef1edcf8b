//! What every swivel node shares about the robot and the world (DESIGN §1).
//!
//! So far: the typed configuration ([`config`]), the base-and-camera kinematics ([`kinematics`])
//! and angle helpers ([`angle`]).

pub mod angle;
pub mod config;
pub mod kinematics;
