//! Which files a configuration is loaded from (compiled-in defaults unless a path is given).

use std::path::{Path, PathBuf};

use super::{Scenario, Section};

/// Where to load each part of a [`Config`](super::Config) from. `None` means the compiled-in
/// default. A section file replaces that whole section; the scenario is an overlay applied on top,
/// key by key.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct ConfigSources {
    pub robot: Option<PathBuf>,
    pub sensors: Option<PathBuf>,
    pub estimation: Option<PathBuf>,
    pub nmpc: Option<PathBuf>,
    pub planner: Option<PathBuf>,
    pub rt: Option<PathBuf>,
    /// No scenario = the base configuration alone, which is scenario `hh`.
    pub scenario: Option<ScenarioSource>,
}

/// A scenario overlay: a compiled-in one by name, or a file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ScenarioSource {
    Named(Scenario),
    /// A scenario file: a top-level `name` (one of the eight scenarios) and section tables whose
    /// keys override the base. A resolved configuration written by
    /// [`Config::to_toml_string`](super::Config::to_toml_string) is one too.
    File(PathBuf),
}

impl ConfigSources {
    /// The file given for `section`, if any.
    pub fn section_file(&self, section: Section) -> Option<&Path> {
        match section {
            Section::Robot => self.robot.as_deref(),
            Section::Sensors => self.sensors.as_deref(),
            Section::Estimation => self.estimation.as_deref(),
            Section::Nmpc => self.nmpc.as_deref(),
            Section::Planner => self.planner.as_deref(),
            Section::Rt => self.rt.as_deref(),
        }
    }

    /// Loads `section` from `path` instead of the default.
    pub fn with_section_file(mut self, section: Section, path: impl Into<PathBuf>) -> Self {
        let path = Some(path.into());
        match section {
            Section::Robot => self.robot = path,
            Section::Sensors => self.sensors = path,
            Section::Estimation => self.estimation = path,
            Section::Nmpc => self.nmpc = path,
            Section::Planner => self.planner = path,
            Section::Rt => self.rt = path,
        }
        self
    }

    pub fn with_scenario(mut self, scenario: ScenarioSource) -> Self {
        self.scenario = Some(scenario);
        self
    }
}
