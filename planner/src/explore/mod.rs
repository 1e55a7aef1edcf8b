//! iRotate's exploration (reference §3.1–§3.3, §3.5): frontiers, shortest paths on the costmap,
//! waypoints along them, the best camera heading window at a waypoint, and the state machine that
//! turns them into plans for the control node, with its failure ladder and recovery.
//!
//! Everything here is a function of its inputs, iterating cells in row-major order and breaking
//! ties by index, so the same map gives the same answer bit for bit (DESIGN §2); the state
//! machine's only randomness is a seeded generator.

pub mod candidates;
pub mod error;
pub mod frontiers;
pub mod fsm;
pub mod goal;
pub mod heading_window;
pub mod io;
pub mod ladder;
pub mod path;
pub mod reach;
pub mod recovery;
pub mod settings;
pub mod waypoints;

pub use candidates::{Candidate, CandidateFilter, Candidates, candidate_paths};
pub use error::ExploreError;
pub use frontiers::{Frontier, FrontierParams, find_frontiers};
pub use fsm::Explorer;
pub use heading_window::{HeadingWindow, best_window};
pub use io::{
    ExplorerCounters, ExplorerInputs, ExplorerOutput, Finished, PlanReason, PlanRequest,
    RevisitCandidate,
};
pub use path::{Path, PathParams, plan_path};
pub use reach::Reach;
pub use settings::ExplorerSettings;
pub use waypoints::{WaypointParams, waypoints};
