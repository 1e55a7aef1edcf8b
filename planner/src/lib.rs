//! swivel's planner node: scan matching, the SLAM back end, occupancy mapping and iRotate's
//! exploration (DESIGN §6).
//!
//! [`route`] and [`route_mode`] are the route mode: a pure planner that follows a user-given list
//! of waypoints for repeatable runs.

pub mod process;
pub mod route;
pub mod route_mode;
