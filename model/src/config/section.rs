//! The six sections of a configuration, each with its own file in `configs/`.

use std::fmt;

/// A configuration section; its default file is `configs/<name>.toml`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Section {
    Robot,
    Sensors,
    Estimation,
    Nmpc,
    Planner,
    Rt,
}

impl Section {
    /// Every section, in the order they are loaded and written.
    pub const ALL: [Section; 6] = [
        Self::Robot,
        Self::Sensors,
        Self::Estimation,
        Self::Nmpc,
        Self::Planner,
        Self::Rt,
    ];

    /// The section's key in a scenario overlay and its file stem.
    pub fn name(self) -> &'static str {
        match self {
            Self::Robot => "robot",
            Self::Sensors => "sensors",
            Self::Estimation => "estimation",
            Self::Nmpc => "nmpc",
            Self::Planner => "planner",
            Self::Rt => "rt",
        }
    }

    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|s| s.name() == name)
    }

    /// `robot, sensors, …` for messages.
    pub(crate) fn list() -> String {
        Self::ALL.map(Self::name).join(", ")
    }
}

impl fmt::Display for Section {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}
