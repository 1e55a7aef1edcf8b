//! swivel's planner node: scan matching, the SLAM back end, occupancy mapping and iRotate's
//! exploration (DESIGN §6).
//!
//! [`route`] and [`route_mode`] are the route mode: a pure planner that follows a user-given list
//! of waypoints for repeatable runs; [`process`] puts it on a transport, [`resume`] finds where a
//! restarted planner process continues.
//! [`icp`] is the scan matcher that feeds `odom/icp`; [`graph`] is the SLAM back end's SE(2) pose
//! graph with loop-closure rejection.

pub mod graph;
pub mod icp;
pub mod process;
pub mod resume;
pub mod route;
pub mod route_mode;
