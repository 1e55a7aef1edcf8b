//! swivel's planner node: scan matching, the SLAM back end, occupancy mapping and iRotate's
//! exploration (DESIGN §6).
//!
//! [`active`] is the exploring planner: scan odometry ([`scan_odometry`]), the SLAM back end
//! ([`slam`]), iRotate's exploration ([`explore`]) and the NMPC's obstacles ([`obstacles`]) joined
//! into one node and put on a transport. [`route`] and [`route_mode`] are the route mode: a pure
//! planner that follows a user-given list of waypoints for repeatable runs. [`process`] puts either
//! on a transport (with the ports both share), [`recording`] writes what it publishes to `planner.mcap`, [`resume`] finds where a restarted route-mode planner continues, and [`node`]
//! holds what both nodes share (input admission, schedules).
//!
//! The parts: [`icp`] is the scan matcher; [`graph`] is the SE(2) pose graph with loop-closure
//! rejection; [`mapping`] turns depth rays into the occupancy grid and costmap; [`explore`] finds
//! frontiers, plans paths and waypoints on the costmap, picks camera heading windows and runs
//! iRotate's exploration state machine (goals, level-2 headings, failure ladder, recovery);
//! [`utility`] scores headings and paths by map information and picks level-3 headings from mapped
//! features; [`slam`] is the back end that joins keyframes, odometry edges, closures and the map at
//! optimised poses; [`loops`] detects visual loop closures (tf-idf place index, RANSAC
//! verification).

pub mod active;
pub mod explore;
pub mod graph;
pub mod icp;
pub mod loops;
pub mod mapping;
pub mod node;
pub mod obstacles;
mod ports;
pub mod process;
pub mod recording;
pub mod resume;
pub mod route;
pub mod route_mode;
pub mod scan_odometry;
pub mod slam;
pub mod utility;
