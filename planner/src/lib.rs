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
//! and waypoints on the costmap, picks camera heading windows and runs iRotate's exploration state
//! machine (goals, level-2 headings, failure ladder, recovery); [`utility`] scores headings and
//! paths by map information and picks level-3 headings from mapped features; [`slam`] makes
//! keyframes and the odometry edges between them; [`loops`] detects visual loop closures (tf-idf
//! place index, RANSAC verification).

pub mod active;
pub mod explore;
pub mod graph;
pub mod icp;
pub mod loops;
pub mod mapping;
pub mod node;
pub mod obstacles;
pub mod process;
pub mod resume;
pub mod route;
pub mod route_mode;
pub mod scan_odometry;
pub mod slam;
pub mod utility;
