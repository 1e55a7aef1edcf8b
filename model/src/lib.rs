//! What every swivel node shares about the robot and the world (DESIGN §1).
//!
//! So far: the typed configuration ([`config`]), the base-and-camera kinematics ([`kinematics`]),
//! angle helpers ([`angle`]), occupancy grids ([`grid`]), exact grid ray casting ([`raycast`]).

pub mod angle;
pub mod config;
pub mod grid;
pub mod kinematics;
pub mod raycast;
