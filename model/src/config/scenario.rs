//! The eight compared scenarios of the paper's Table I.

use std::fmt;

/// One column of the paper's Table I. Each is an overlay file `configs/scenarios/<name>.toml` on
/// the base configuration; `_nc` variants hand SLAM the robot estimate instead of the merged one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
pub enum Scenario {
    /// Camera locked, the base turns.
    A,
    /// A, without the merged estimate (iRotate's baseline).
    ANc,
    /// Base and camera both turn (DESIGN's default scenario, and what the base config alone gives).
    #[default]
    Hh,
    /// HH, without the merged estimate.
    HhNc,
    /// Only the camera turns; the base only translates.
    Oc,
    /// OC, without the merged estimate.
    OcNc,
    /// Non-holonomic base (v_y = 0) whose yaw follows the path; the camera turns.
    Y0,
    /// Y0, without the merged estimate.
    Y0Nc,
}

impl Scenario {
    /// Every scenario, in Table I's order.
    pub const ALL: [Scenario; 8] = [
        Self::A,
        Self::ANc,
        Self::Hh,
        Self::HhNc,
        Self::Oc,
        Self::OcNc,
        Self::Y0,
        Self::Y0Nc,
    ];

    /// The name used on the command line, in file names and in a scenario file's `name` key.
    pub fn name(self) -> &'static str {
        match self {
            Self::A => "a",
            Self::ANc => "a_nc",
            Self::Hh => "hh",
            Self::HhNc => "hh_nc",
            Self::Oc => "oc",
            Self::OcNc => "oc_nc",
            Self::Y0 => "y0",
            Self::Y0Nc => "y0_nc",
        }
    }

    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|s| s.name() == name)
    }

    /// `a, a_nc, …` for messages.
    pub(crate) fn list() -> String {
        Self::ALL.map(Self::name).join(", ")
    }
}

impl fmt::Display for Scenario {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}
