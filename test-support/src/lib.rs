//! What swivel's tests share across crates: a counting global allocator for the tests that show a
//! hot path allocates nothing ([`alloc`]), and the paper's ground-truth maps when they are present
//! ([`paper_maps`]).

pub mod alloc;
pub mod paper_maps;
