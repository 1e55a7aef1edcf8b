//! Occupancy mapping from the camera's depth rays: a log-odds grid, its trinary export and map
//! files, and the costmap the exploration plans on (DESIGN §6, reference §5).
//!
//! - [`log_odds`]: the probabilistic grid (RTAB-Map's `Grid/*` parameters) and its rebuild
//! - [`depth`]: one camera frame's depth rays, independent of the transport's message layout
//! - [`files`]: `map.pgm` + `map.yaml` through `model::map_io`
//! - [`costmap`]: lethal, inscribed and inflated costs for path planning

pub mod costmap;
pub mod depth;
pub mod error;
pub mod files;
pub mod log_odds;

pub use costmap::{Costmap, CostmapParams};
pub use depth::DepthRays;
pub use error::MappingError;
pub use files::write_map;
pub use log_odds::{LogOddsGrid, LogOddsParams};
