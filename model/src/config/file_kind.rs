//! Telling a section file from a scenario file, for commands that are handed arbitrary paths.

use std::fs;
use std::path::Path;

use super::Section;
use super::document::Document;
use super::error::ConfigError;
use super::sources::{ConfigSources, ScenarioSource};

/// What kind of configuration file a path holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ConfigFileKind {
    /// A whole section, recognised by its file stem (`nmpc.toml`).
    Section(Section),
    /// A scenario overlay: it lives in a `scenarios/` directory or has a top-level `name` key.
    Scenario,
}

impl ConfigFileKind {
    /// Classifies the file at `path`, reading it only when its name does not tell.
    pub fn of(path: &Path) -> Result<Self, ConfigError> {
        let shown = path.display().to_string();
        let not_config = |reason: &str| ConfigError::NotAConfigFile {
            path: shown.clone(),
            reason: reason.to_owned(),
        };
        let metadata = fs::metadata(path).map_err(|source| ConfigError::Read {
            path: shown.clone(),
            source,
        })?;
        if metadata.is_dir() {
            return Err(not_config("is a directory, expected a configuration file"));
        }
        let unknown = || {
            not_config(&format!(
                "unknown kind of configuration file: expected a section file ({}, as .toml) or a \
                 scenario file (a top-level `name` key, or in a scenarios/ directory)",
                Section::list()
            ))
        };
        if path.extension().and_then(|e| e.to_str()) != Some("toml") {
            return Err(unknown());
        }
        let in_scenarios = path
            .parent()
            .and_then(Path::file_name)
            .is_some_and(|dir| dir == "scenarios");
        if in_scenarios {
            return Ok(Self::Scenario);
        }
        if let Some(section) = path
            .file_stem()
            .and_then(|s| s.to_str())
            .and_then(Section::from_name)
        {
            return Ok(Self::Section(section));
        }
        let text = fs::read_to_string(path).map_err(|source| ConfigError::Read {
            path: shown.clone(),
            source,
        })?;
        if Document::parse(&shown, &text)?.table.contains_key("name") {
            Ok(Self::Scenario)
        } else {
            Err(unknown())
        }
    }
}

impl ConfigSources {
    /// The sources that check one file: the defaults with `path` as its section, or with `path` as
    /// the scenario overlay.
    pub fn for_file(path: &Path) -> Result<Self, ConfigError> {
        Ok(match ConfigFileKind::of(path)? {
            ConfigFileKind::Section(section) => Self::default().with_section_file(section, path),
            ConfigFileKind::Scenario => {
                Self::default().with_scenario(ScenarioSource::File(path.to_owned()))
            }
        })
    }
}
