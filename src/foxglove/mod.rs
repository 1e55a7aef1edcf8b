//! A run directory as Foxglove sees it: a companion MCAP of JSON messages under Foxglove's
//! well-known schemas (transforms, poses, laser scan, occupancy grid, plan, obstacles) and plain
//! records for the rest, converted from swivel's raw `#[repr(C)]` recordings and run files.
//!
//! - [`schema`]: the JSON Schemas, Foxglove's names and field layouts;
//! - [`convert`]: message → JSON, one pure function each;
//! - [`sources`]: finding and reading a run's recordings, damaged ones up to their damage;
//! - [`export`]: which source feeds which channel, and writing the file.

#[cfg(test)]
mod conform;
pub mod convert;
pub mod export;
pub mod schema;
pub mod sources;

pub use export::{ExportError, export_run};
