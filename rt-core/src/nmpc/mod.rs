//! The camera-heading NMPC: RK4 multiple shooting, Gauss-Newton SQP/RTI on a persistent Clarabel
//! solver (DESIGN §4; reference §2.1–§2.2; nmpc-notes §2–§3).
//!
//! Files follow Clarabel.rs' split: the model ([`dynamics`], [`residuals`]), the problem data
//! ([`limits`], [`layout`], [`problem`]), the settings ([`settings`]), the solver wrapper ([`qp`],
//! [`budget`]) and the algorithm ([`plan`], [`kkt`], [`sqp`]).

// Index loops over states, controls and stages mirror the formulas they implement.
#![allow(clippy::needless_range_loop)]

pub mod budget;
pub mod dynamics;
pub mod kkt;
pub mod layout;
pub mod limits;
pub mod plan;
pub mod problem;
pub mod qp;
pub mod residuals;
pub mod settings;
pub mod sqp;

pub use budget::{SolveBudget, WallDeadline};
pub use limits::Limits;
pub use qp::CLARABEL_ALLOCATIONS_PER_SOLVE;
pub use settings::{MAX_OBSTACLES, NmpcError, NmpcSettings};
pub use sqp::{
    FailureKind, Nmpc, NmpcInput, NmpcSolution, NmpcWarm, NmpcWarmRef, ObstaclePoint, SolveStatus,
};
