//! swivel's planner node: scan matching, the SLAM back end, occupancy mapping and iRotate's
//! exploration (DESIGN §6).
//!
//! [`route`] and [`route_mode`] are the route mode: a pure planner that follows a user-given list
//! of waypoints for repeatable runs; [`process`] puts it on a transport, [`resume`] finds where a
//! restarted planner process continues.
//!
//! The SLAM and exploration parts, not yet joined into a node: [`icp`] is the scan matcher that
//! feeds `odom/icp`; [`graph`] is the SE(2) pose graph with loop-closure rejection; [`mapping`]
//! turns depth rays into the occupancy grid and costmap; [`explore`] finds frontiers, plans paths
//! and waypoints on the costmap and picks camera heading windows; [`utility`] scores headings and
//! paths by map information and picks level-3 headings from mapped features; [`slam`] is the back
//! end that joins keyframes, odometry edges, closures and the map at optimised poses; [`loops`]
//! detects visual loop closures (tf-idf place index, RANSAC verification).

pub mod explore;
pub mod graph;
pub mod icp;
pub mod loops;
pub mod mapping;
pub mod process;
pub mod resume;
pub mod route;
pub mod route_mode;
pub mod slam;
pub mod utility;
