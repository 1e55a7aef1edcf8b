//! Which files a configuration is loaded from (compiled-in defaults unless a path is given).

use std::path::{Path, PathBuf};

use thiserror::Error;

use super::{ConfigFileKind, Scenario, Section};

/// A command line that names its configuration wrongly.
#[derive(Debug, Error)]
pub enum SourcesError {
    #[error("--scenario {name:?} is not one of {known}")]
    UnknownScenario { name: String, known: String },
    #[error("{}: a second {section} section file; give each section once", path.display())]
    SectionTwice { path: PathBuf, section: Section },
    #[error("{}: a scenario is already given; give one scenario (file or --scenario)", path.display())]
    ScenarioTwice { path: PathBuf },
    #[error(transparent)]
    Kind(#[from] super::ConfigError),
}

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

    /// What a process's command line names: a scenario by name (`--scenario`) and configuration
    /// files (`--config`), each a section file replacing that section or one scenario file. The
    /// binaries share this so that every process of a run reads the same configuration the same
    /// way.
    pub fn from_command_line(
        scenario: Option<&str>,
        files: &[PathBuf],
    ) -> Result<Self, SourcesError> {
        let mut sources = ConfigSources::default();
        if let Some(name) = scenario {
            let s = Scenario::from_name(name).ok_or_else(|| SourcesError::UnknownScenario {
                name: name.to_owned(),
                known: Scenario::ALL
                    .iter()
                    .map(|s| s.name())
                    .collect::<Vec<_>>()
                    .join(", "),
            })?;
            sources = sources.with_scenario(ScenarioSource::Named(s));
        }
        for path in files {
            match ConfigFileKind::of(path)? {
                ConfigFileKind::Section(section) => {
                    if sources.section_file(section).is_some() {
                        return Err(SourcesError::SectionTwice {
                            path: path.clone(),
                            section,
                        });
                    }
                    sources = sources.with_section_file(section, path);
                }
                ConfigFileKind::Scenario => {
                    if sources.scenario.is_some() {
                        return Err(SourcesError::ScenarioTwice { path: path.clone() });
                    }
                    sources = sources.with_scenario(ScenarioSource::File(path.clone()));
                }
            }
        }
        Ok(sources)
    }
}
