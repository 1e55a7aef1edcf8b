//! The pose graph's typed errors: bad input is reported, never a panic.

/// What can go wrong building or optimising a [`super::PoseGraph`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GraphError {
    /// An edge names a node id that was never added.
    #[error("edge {from} -> {to}: unknown node {missing} (the graph has {nodes} nodes)")]
    UnknownNode {
        from: u32,
        to: u32,
        missing: u32,
        nodes: usize,
    },
    /// An edge from a node to itself constrains nothing and would only hide a caller's bug.
    #[error("edge {node} -> {node}: an edge must join two different nodes")]
    SelfLoop { node: u32 },
    /// A pose, measurement or matrix entry is NaN or infinite.
    #[error("{what}: not finite")]
    NotFinite { what: &'static str },
    /// A covariance or information matrix that is not symmetric positive definite.
    #[error("{what}: not a symmetric positive-definite 3×3 matrix")]
    NotPositiveDefinite { what: &'static str },
    /// The graph holds more nodes than u32 ids can name.
    #[error("the graph is full ({nodes} nodes)")]
    TooManyNodes { nodes: usize },
    /// Settings out of range.
    #[error("settings: {field} {message}")]
    BadSettings {
        field: &'static str,
        message: &'static str,
    },
    /// The damped normal equations could not be factorised (a degenerate graph, e.g. a node no
    /// edge reaches); the poses are left as they were before the failing step.
    #[error("the normal equations are singular at node {node}: is every node connected?")]
    Singular { node: u32 },
}
