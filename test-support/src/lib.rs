//! What swivel's tests share across crates: a counting global allocator for the tests that show a
//! hot path allocates nothing ([`alloc`]).

pub mod alloc;
