//! swivel's planner node: scan matching, the SLAM back end, occupancy mapping and iRotate's
//! exploration (DESIGN §6).
//!
//! [`route`] and [`route_mode`] are the route mode: a pure planner that follows a user-given list
//! of waypoints for repeatable runs; [`process`] puts it on a transport, [`resume`] finds where a
//! restarted planner process continues.
//!
//! [`mapping`] turns depth rays into the occupancy grid and costmap; [`explore`] finds frontiers,
//! plans paths and waypoints on the costmap and picks camera heading windows.

pub mod explore;
pub mod mapping;
pub mod process;
pub mod resume;
pub mod route;
pub mod route_mode;
