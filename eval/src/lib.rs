//! swivel's evaluation: the paper's metrics (BAC, ATE, loops/m, wheel rotation/m, entropy), time
//! bucketing, tables and plots (DESIGN §7).
//!
//! Every metric follows the paper's own code as summarised in the reference
//! (`slam-and-metrics.md` §3, `original-implementation.md` §7.3); each module says which section.

pub mod ate;
pub mod bac;
pub mod bucket;
pub mod consistency;
pub mod control;
pub mod csv_table;
pub mod edges;
pub mod entropy;
pub mod explored;
pub mod frame;
pub mod heading;
pub mod loops;
pub mod metrics;
pub mod optional_json;
pub mod out_dir;
pub mod plot;
pub mod report;
pub mod rotation;
pub mod run_dir;
pub mod run_files;
pub mod trial;
pub mod truth;
pub mod tum;

pub use ate::{Association, AteError, AteStats, associate, ate};
pub use bac::{Bac, BacError, bac};
pub use consistency::{
    ConsistencyTrack, ESTIMATOR_CONSISTENCY_JSON, EstimateSample, EstimatorConsistency, NeesStats,
    TrueSample,
};
pub use control::{CONTROL_COUNTERS_JSON, ControlCounters, ControlMetrics};
pub use edges::{EdgeConsistency, edge_consistency, read_edges_csv};
pub use explored::{Explored, ExploredError, explored};
pub use heading::{HeadingStats, heading_error};
pub use loops::{LoopsError, loops_per_metre, path_length_m};
pub use metrics::RunMetrics;
pub use run_dir::{RunEvalError, RunEvaluation, evaluate_run, write_evaluation};
pub use tum::{TumError, TumPose, parse_tum, read_tum, to_tum_string, write_tum};
