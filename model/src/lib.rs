//! What every swivel node shares about the robot and the world (DESIGN §1).
//!
//! So far: the typed configuration ([`config`]), the base-and-camera kinematics ([`kinematics`])
//! and angle helpers ([`angle`]). The world every node shares:
//! - [`grid`]: occupancy grids, world↔cell conversions, cell and area counts
//! - [`raycast`]: exact grid ray casting for the sensors, visibility checks and occupancy mapping
//! - [`map_io`]: ROS map_server maps (YAML + P2/P5 PGM), read and written
//! - [`canvas`]: drawing rectangles, discs and walls into grids
//! - [`world`]: worlds by shipped name or YAML path, and their start poses

pub mod angle;
pub mod canvas;
pub mod config;
pub mod grid;
pub mod kinematics;
pub mod map_io;
pub mod raycast;
pub mod regular_file;
pub mod world;
