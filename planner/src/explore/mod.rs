//! iRotate's level 1 on the grid side (reference §3.1, §3.2): frontiers, shortest paths on the
//! costmap, waypoints along them, and the best camera heading window at a waypoint.
//!
//! Everything here is a pure function of its inputs, iterating cells in row-major order and
//! breaking ties by index, so the same map gives the same answer bit for bit (DESIGN §2).

pub mod error;
pub mod frontiers;
pub mod heading_window;
pub mod path;
pub mod reach;
pub mod waypoints;

pub use error::ExploreError;
pub use frontiers::{Frontier, FrontierParams, find_frontiers};
pub use heading_window::{HeadingWindow, best_window};
pub use path::{Path, PathParams, plan_path};
pub use reach::Reach;
pub use waypoints::{WaypointParams, waypoints};
