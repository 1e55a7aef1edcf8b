//! Loop-detection typed errors: bad input is reported, never a panic.

/// What can go wrong indexing places or verifying a candidate.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LoopError {
    /// A node id was added to the [`super::PlaceIndex`] twice; scores would double count it.
    #[error("place {node} is already in the index")]
    DuplicateNode { node: u32 },
    /// Settings out of range.
    #[error("settings: {field} {message}")]
    BadSettings {
        field: &'static str,
        message: &'static str,
    },
}
