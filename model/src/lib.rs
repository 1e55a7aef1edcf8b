//! What every swivel node shares about the robot and the world (DESIGN §1).
//!
//! So far: the typed configuration, [`config`].

pub mod config;
