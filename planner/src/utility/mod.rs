//! iRotate's information utility (reference §3.2–§3.4): how much map entropy a camera heading
//! would observe from a viewpoint, the score of a candidate path, the choice among paths, and the
//! level-3 heading from mapped visual features.
//!
//! Everything is a pure function of its inputs (DESIGN §2): cells are visited in row-major order,
//! bins in index order, and ties are broken by index, so the same map gives the same answer bit
//! for bit.

mod bearing;
pub mod entropy;
pub mod error;
pub mod features;
pub mod kind;
mod occlusion;
pub mod path_score;
pub mod sight;
pub mod viewpoint;

pub use entropy::cell_entropy;
pub use error::UtilityError;
pub use features::{FeatureParams, MappedFeature, feature_headings};
pub use kind::UtilityKind;
pub use path_score::{
    EvaluatedWaypoint, MAX_CANDIDATE_PATHS, PathScore, best_of_paths, score_path,
};
pub use viewpoint::{DirectionUtility, PathPosition, UtilityParams};
