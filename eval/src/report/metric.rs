//! The per-trial numbers a report aggregates: each one's name in the CSVs, its label in the
//! markdown, and where it is in `metrics.json`.

use crate::metrics::RunMetrics;

/// One number of a trial's `metrics.json` that the report tables show.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Metric {
    /// `bac.bac`.
    Bac,
    /// `wheel_rotation_per_metre`, rad/m: the paper's energy measure.
    WheelRotationPerMetre,
    /// `ate.rmse`, m.
    AteRmse,
    /// `loops_per_metre`, 1/m.
    LoopsPerMetre,
    /// `explored.share`: the paper's explored share (×100 for its %).
    ExploredShare,
    /// `explored.free_coverage`.
    FreeCoverage,
    /// `normalized_entropy`: bits per known cell in the last 2 s bucket.
    NormalizedEntropy,
    /// `path_length_m`.
    PathLength,
    /// `collisions`.
    Collisions,
    /// `robot_rotation_per_metre`, rad/m.
    RobotRotationPerMetre,
    /// `camera_rotation_per_metre`, rad/m.
    CameraRotationPerMetre,
    /// `heading.rmse_deg`: the keyframes' camera-heading error after the ATE fit, degrees.
    HeadingRmse,
    /// `heading.max_deg`.
    HeadingMax,
    /// `edges.closure_precision`: accepted closures within 0.2 m of the truth.
    ClosurePrecision,
}

impl Metric {
    /// The four columns of the paper's Tables II and III, in its order.
    pub const PAPER: [Metric; 4] = [
        Metric::Bac,
        Metric::WheelRotationPerMetre,
        Metric::AteRmse,
        Metric::LoopsPerMetre,
    ];

    /// Every metric of a world table: the paper's four, then the further ones.
    pub const ALL: [Metric; 14] = [
        Metric::Bac,
        Metric::WheelRotationPerMetre,
        Metric::AteRmse,
        Metric::LoopsPerMetre,
        Metric::ExploredShare,
        Metric::FreeCoverage,
        Metric::NormalizedEntropy,
        Metric::PathLength,
        Metric::Collisions,
        Metric::RobotRotationPerMetre,
        Metric::CameraRotationPerMetre,
        Metric::HeadingRmse,
        Metric::HeadingMax,
        Metric::ClosurePrecision,
    ];

    /// The column prefix in the CSVs (`bac` → `bac_mean`, `bac_std`), as in the paper's CSV.
    pub fn key(self) -> &'static str {
        match self {
            Metric::Bac => "bac",
            Metric::WheelRotationPerMetre => "wheel_rot_per_m",
            Metric::AteRmse => "ate_rmse_m",
            Metric::LoopsPerMetre => "loops_per_m",
            Metric::ExploredShare => "explored_share",
            Metric::FreeCoverage => "free_coverage",
            Metric::NormalizedEntropy => "normalized_entropy",
            Metric::PathLength => "path_length_m",
            Metric::Collisions => "collisions",
            Metric::RobotRotationPerMetre => "robot_rot_per_m",
            Metric::CameraRotationPerMetre => "camera_rot_per_m",
            Metric::HeadingRmse => "heading_rmse_deg",
            Metric::HeadingMax => "heading_max_deg",
            Metric::ClosurePrecision => "closure_precision",
        }
    }

    /// The label in the markdown, with its unit.
    pub fn label(self) -> &'static str {
        match self {
            Metric::Bac => "BAC",
            Metric::WheelRotationPerMetre => "wheel rotation per m [rad/m]",
            Metric::AteRmse => "ATE RMSE [m]",
            Metric::LoopsPerMetre => "loops per m",
            Metric::ExploredShare => "explored share",
            Metric::FreeCoverage => "free coverage",
            Metric::NormalizedEntropy => "normalised entropy [bits/cell]",
            Metric::PathLength => "path length [m]",
            Metric::Collisions => "collisions",
            Metric::RobotRotationPerMetre => "robot rotation per m [rad/m]",
            Metric::CameraRotationPerMetre => "camera rotation per m [rad/m]",
            Metric::HeadingRmse => "keyframe heading RMSE [°]",
            Metric::HeadingMax => "keyframe heading max [°]",
            Metric::ClosurePrecision => "closure precision",
        }
    }

    /// Whether a trial can lack the value (`None` in `metrics.json`).
    pub fn optional(self) -> bool {
        matches!(
            self,
            Metric::WheelRotationPerMetre
                | Metric::LoopsPerMetre
                | Metric::FreeCoverage
                | Metric::RobotRotationPerMetre
                | Metric::CameraRotationPerMetre
                | Metric::HeadingRmse
                | Metric::HeadingMax
                | Metric::ClosurePrecision
        )
    }

    /// The trial's value; `None` where `metrics.json` has none.
    pub fn value(self, m: &RunMetrics) -> Option<f64> {
        match self {
            Metric::Bac => Some(m.bac.bac),
            Metric::WheelRotationPerMetre => m.wheel_rotation_per_metre,
            Metric::AteRmse => Some(m.ate.rmse),
            Metric::LoopsPerMetre => m.loops_per_metre,
            Metric::ExploredShare => Some(m.explored.share),
            Metric::FreeCoverage => m.explored.free_coverage,
            Metric::NormalizedEntropy => Some(m.normalized_entropy),
            Metric::PathLength => Some(m.path_length_m),
            Metric::Collisions => Some(m.collisions as f64),
            Metric::RobotRotationPerMetre => m.robot_rotation_per_metre,
            Metric::CameraRotationPerMetre => m.camera_rotation_per_metre,
            Metric::HeadingRmse => m.heading.map(|h| h.rmse_deg),
            Metric::HeadingMax => m.heading.map(|h| h.max_deg),
            Metric::ClosurePrecision => m.edges.and_then(|e| e.closure_precision),
        }
    }
}
