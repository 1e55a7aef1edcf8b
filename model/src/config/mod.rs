//! Typed configuration: six TOML sections, eight scenario overlays, and a loader that blames keys.
//!
//! The sections are `configs/*.toml`, the overlays the columns of the paper's Table I
//! (`configs/scenarios/*.toml`); every error names the file, line, column and key behind it.
//!
//! Resolution order: each section comes from its compiled-in default or from a file that replaces
//! it whole; a scenario overlay is then merged over them key by key; the result is deserialised
//! (unknown keys are errors) and validated (finiteness, ranges, rules across keys and sections).

mod cross;
mod document;
mod embedded;
mod error;
mod file_kind;
mod loader;
mod scenario;
mod section;
mod sources;
mod tree;
mod validate;

pub mod estimation;
pub mod nmpc;
pub mod planner;
pub mod robot;
pub mod rt;
pub mod sensors;

use serde::Serialize;

pub use error::{ConfigError, Location};
pub use estimation::EstimationConfig;
pub use file_kind::ConfigFileKind;
pub use nmpc::NmpcConfig;
pub use planner::PlannerConfig;
pub use robot::RobotConfig;
pub use rt::RtConfig;
pub use scenario::Scenario;
pub use section::Section;
pub use sensors::SensorsConfig;
pub use sources::{ConfigSources, ScenarioSource, SourcesError};

/// A resolved, validated configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct Config {
    pub robot: RobotConfig,
    pub sensors: SensorsConfig,
    pub estimation: EstimationConfig,
    pub nmpc: NmpcConfig,
    pub planner: PlannerConfig,
    pub rt: RtConfig,
    /// The scenario whose overlay was applied (`hh` for the base configuration alone).
    pub scenario: Scenario,
}

/// The resolved configuration as a scenario file: `name`, then every section in full.
#[derive(Serialize)]
struct Resolved<'a> {
    name: &'static str,
    robot: &'a RobotConfig,
    sensors: &'a SensorsConfig,
    estimation: &'a EstimationConfig,
    nmpc: &'a NmpcConfig,
    planner: &'a PlannerConfig,
    rt: &'a RtConfig,
}

impl Config {
    /// Loads the files `sources` name (the compiled-in defaults for the rest), applies the scenario
    /// overlay and validates the result.
    pub fn load(sources: &ConfigSources) -> Result<Self, ConfigError> {
        loader::load(sources)
    }

    /// A configuration [`to_toml_string`](Self::to_toml_string) wrote (kept in a recording, say),
    /// loaded over the compiled-in defaults as a scenario file; errors name it `name`.
    pub fn from_resolved_toml(name: &str, text: &str) -> Result<Self, ConfigError> {
        loader::load_resolved(name, text)
    }

    /// The compiled-in defaults with `scenario`'s overlay.
    pub fn default_for(scenario: Scenario) -> Self {
        let sources = ConfigSources::default().with_scenario(ScenarioSource::Named(scenario));
        // Only compiled-in files are read, and the tests load every scenario from them.
        Self::load(&sources).expect("the compiled-in configuration is valid")
    }

    /// The resolved configuration as TOML. It is a scenario file that sets every key, so loading it
    /// as [`ScenarioSource::File`] over the defaults gives back an equal `Config`.
    pub fn to_toml_string(&self) -> String {
        let resolved = Resolved {
            name: self.scenario.name(),
            robot: &self.robot,
            sensors: &self.sensors,
            estimation: &self.estimation,
            nmpc: &self.nmpc,
            planner: &self.planner,
            rt: &self.rt,
        };
        // Plain structs of numbers, booleans, strings and arrays always serialise to TOML.
        toml::to_string(&resolved).expect("a configuration is representable in TOML")
    }
}

impl Default for Config {
    /// The default scenario, `hh`.
    fn default() -> Self {
        Self::default_for(Scenario::default())
    }
}

#[cfg(test)]
mod tests;
