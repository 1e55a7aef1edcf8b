//! The SLAM back end's SE(2) pose graph: optimisation and RTAB-Map-style loop-closure rejection.
//!
//! Pure and deterministic (DESIGN §2): no clock, no I/O, no hashed collections; nodes and edges
//! live in insertion-ordered vectors and all linear algebra is on fixed-size 3×3 blocks.
//!
//! Solver choice: a hand-written Levenberg-Marquardt over a block-sparse Cholesky
//! ([`block_cholesky`]) rather than the `factrs` crate. factrs (0.3, nalgebra 0.34) would fit the
//! one-nalgebra rule, but it solves through `faer`, whose kernels pick SIMD code paths at run time
//! by CPU, which breaks DESIGN §2's bit-identical-across-machines rule, and it brings faer,
//! num-dual and their trees for a problem whose Jacobians are three lines of analytic algebra. The
//! SE(2) graph of a few thousand nodes is an odometry chain plus closures, which a block Cholesky
//! factors with modest fill-in once its variables are put in a minimum-degree order ([`ordering`]).
//!
//! - [`pose`]: SE(2) poses and their algebra
//! - [`edge`]: edges with their information matrices
//! - [`residual`]: the between-residual and its Jacobians
//! - [`block_cholesky`]: the sparse normal-equation solver
//! - [`ordering`]: its fill-reducing variable ordering
//! - [`pose_graph`]: the graph and [`PoseGraph::optimize`]
//! - [`closure`]: [`PoseGraph::try_add_closure`] and its verdict
//! - [`settings`], [`error`]

pub mod block_cholesky;
pub mod closure;
pub mod edge;
pub mod error;
pub mod ordering;
pub mod pose;
pub mod pose_graph;
pub mod residual;
pub mod settings;

pub use closure::ClosureVerdict;
pub use edge::{Edge, EdgeKind};
pub use error::GraphError;
pub use ordering::VariableOrdering;
pub use pose::Pose2;
pub use pose_graph::{Node, OptimizeReport, PoseGraph};
pub use settings::{ClosureSettings, OptimizeSettings};
