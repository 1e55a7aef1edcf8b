//! Resolving a configuration from its files, with every error traced to the key behind it.
//!
//! The six section files come first, then a scenario overlay merged key by key, then
//! deserialisation and validation.

use std::borrow::Cow;
use std::fs;
use std::path::Path;

use serde::de::DeserializeOwned;
use serde_path_to_error::Segment;

use super::document::{Document, KeyPath};
use super::error::ConfigError;
use super::sources::{ConfigSources, ScenarioSource};
use super::tree::{Rank, Tree};
use super::validate::{Candidate, ConfigViolation};
use super::{Config, Scenario, Section, embedded};

/// One file's text and the name errors call it by.
pub(crate) struct Source {
    pub name: String,
    pub text: Cow<'static, str>,
    /// Given by the user, as opposed to compiled in.
    pub user: bool,
}

/// A scenario overlay and the scenario its `name` must be, when the caller knows it.
pub(crate) struct Overlay {
    pub source: Source,
    pub expected: Option<Scenario>,
}

impl Source {
    fn embedded(file: embedded::Embedded) -> Self {
        Self {
            name: file.name.to_owned(),
            text: Cow::Borrowed(file.text),
            user: false,
        }
    }

    fn read(path: &Path) -> Result<Self, ConfigError> {
        let name = path.display().to_string();
        match fs::read_to_string(path) {
            Ok(text) => Ok(Self {
                name,
                text: Cow::Owned(text),
                user: true,
            }),
            Err(source) => Err(ConfigError::Read { path: name, source }),
        }
    }
}

/// Reads what `sources` name and resolves it.
pub(crate) fn load(sources: &ConfigSources) -> Result<Config, ConfigError> {
    let mut base = Vec::with_capacity(Section::ALL.len());
    for section in Section::ALL {
        base.push(match sources.section_file(section) {
            Some(path) => Source::read(path)?,
            None => Source::embedded(embedded::section(section)),
        });
    }
    let overlay = match &sources.scenario {
        None => None,
        Some(ScenarioSource::Named(scenario)) => Some(Overlay {
            source: Source::embedded(embedded::scenario(*scenario)),
            expected: Some(*scenario),
        }),
        Some(ScenarioSource::File(path)) => Some(Overlay {
            source: Source::read(path)?,
            // A file named after a scenario must be that scenario, or a copy-and-edit would
            // silently run under the wrong name.
            expected: path
                .file_stem()
                .and_then(|s| s.to_str())
                .and_then(Scenario::from_name),
        }),
    };
    resolve(base, overlay)
}

/// The compiled-in sections with the resolved configuration `text` as the overlay.
pub(crate) fn load_resolved(name: &str, text: &str) -> Result<Config, ConfigError> {
    let base = Section::ALL
        .into_iter()
        .map(|section| Source::embedded(embedded::section(section)))
        .collect();
    let overlay = Overlay {
        source: Source {
            name: name.to_owned(),
            text: Cow::Owned(text.to_owned()),
            user: true,
        },
        expected: None,
    };
    resolve(base, Some(overlay))
}

/// `base` holds one source per section, in [`Section::ALL`] order.
pub(crate) fn resolve(base: Vec<Source>, overlay: Option<Overlay>) -> Result<Config, ConfigError> {
    let mut tree = Tree::default();
    for (section, source) in Section::ALL.into_iter().zip(base) {
        let rank = if source.user {
            Rank::UserSection
        } else {
            Rank::DefaultSection
        };
        tree.set_section(section, Document::parse(&source.name, &source.text)?, rank);
    }
    let scenario = match overlay {
        Some(overlay) => apply_overlay(&mut tree, overlay)?,
        None => Scenario::default(),
    };
    let config = Config {
        robot: deserialize(&mut tree, Section::Robot)?,
        sensors: deserialize(&mut tree, Section::Sensors)?,
        estimation: deserialize(&mut tree, Section::Estimation)?,
        nmpc: deserialize(&mut tree, Section::Nmpc)?,
        planner: deserialize(&mut tree, Section::Planner)?,
        rt: deserialize(&mut tree, Section::Rt)?,
        scenario,
    };
    config.validate().map_err(|v| report(&tree, v))?;
    Ok(config)
}

/// Merges the overlay's section tables into `tree` and returns the scenario it names.
fn apply_overlay(tree: &mut Tree, overlay: Overlay) -> Result<Scenario, ConfigError> {
    let rank = if overlay.source.user {
        Rank::UserOverlay
    } else {
        Rank::DefaultOverlay
    };
    let mut doc = Document::parse(&overlay.source.name, &overlay.source.text)?;
    let table = std::mem::take(&mut doc.table);
    let key_at = |key: &str| {
        doc.keys
            .get([key.to_owned()].as_slice())
            .cloned()
            .unwrap_or_else(|| doc.start())
    };
    let invalid =
        |key: &str, message: &str| ConfigError::invalid(key_at(key), key.to_owned(), message);

    let scenario = match table.get("name") {
        None => {
            return Err(ConfigError::invalid(
                doc.start(),
                "name".to_owned(),
                &format!(
                    "is missing: a scenario file must say which scenario it is ({})",
                    Scenario::list()
                ),
            ));
        }
        Some(toml::Value::String(name)) => Scenario::from_name(name).ok_or_else(|| {
            invalid(
                "name",
                &format!("must be one of {}, got \"{name}\"", Scenario::list()),
            )
        })?,
        Some(other) => {
            return Err(invalid(
                "name",
                &format!("must be a string, got {}", other.type_str()),
            ));
        }
    };
    if let Some(expected) = overlay.expected
        && expected != scenario
    {
        return Err(invalid(
            "name",
            &format!("must be \"{expected}\" to match the file, got \"{scenario}\""),
        ));
    }

    for (key, value) in table {
        match (key.as_str(), Section::from_name(&key), value) {
            ("name", _, _) => {}
            ("description", _, toml::Value::String(_)) => {}
            ("description", _, other) => {
                return Err(invalid(
                    "description",
                    &format!("must be a string, got {}", other.type_str()),
                ));
            }
            (_, Some(section), toml::Value::Table(values)) => {
                tree.overlay(section, values, &doc, rank);
            }
            (_, Some(section), other) => {
                return Err(invalid(
                    &key,
                    &format!(
                        "must be a table of {section} keys, got {}",
                        other.type_str()
                    ),
                ));
            }
            (_, None, _) => {
                return Err(invalid(
                    &key,
                    &format!(
                        "is not a section, expected name, description or one of {}",
                        Section::list()
                    ),
                ));
            }
        }
    }
    Ok(scenario)
}

fn deserialize<T: DeserializeOwned>(tree: &mut Tree, section: Section) -> Result<T, ConfigError> {
    let value = toml::Value::Table(tree.take(section));
    serde_path_to_error::deserialize(value).map_err(|error| {
        let mut path = KeyPath::new();
        for segment in error.path() {
            match segment {
                Segment::Map { key } => path.push(key.clone()),
                Segment::Seq { index } => path.push(format!("[{index}]")),
                Segment::Enum { variant } => path.push(variant.clone()),
                Segment::Unknown => {}
            }
        }
        let (path, message) = explain(path, error.inner().message());
        let origin = tree.locate(section, &path);
        ConfigError::invalid(origin.at, origin.shown, &message)
    })
}

/// Rephrases serde's message to follow the key's path, moving the key a message names (an unknown
/// or missing field) into the path so the error points at it.
fn explain(mut path: KeyPath, message: &str) -> (KeyPath, String) {
    let named = |prefix: &str| {
        let rest = message.strip_prefix(prefix)?;
        let (field, tail) = rest.split_once('`')?;
        Some((field.to_owned(), tail.to_owned()))
    };
    if let Some((field, tail)) = named("unknown field `") {
        if path.last() != Some(&field) {
            path.push(field);
        }
        return (path, format!("is an unknown field{tail}"));
    }
    if let Some((field, _)) = named("missing field `") {
        path.push(field);
        return (path, "is missing".to_owned());
    }
    let message = if let Some(rest) = message.strip_prefix("invalid type: ") {
        format!("has the wrong type: {rest}")
    } else if let Some(rest) = message.strip_prefix("invalid value: ") {
        format!("has an invalid value: {rest}")
    } else if let Some(rest) = message.strip_prefix("unknown variant ") {
        format!("has an unknown value {rest}")
    } else {
        format!("is invalid: {message}")
    };
    (path, message)
}

/// Reports a broken rule at the involved key that the highest-ranked file set (the first such key
/// on a tie).
fn report(tree: &Tree, violation: ConfigViolation) -> ConfigError {
    let place = |(section, path, message): Candidate| (tree.locate(section, &path), message);
    let mut best = place(violation.first);
    for candidate in violation.others {
        let candidate = place(candidate);
        if candidate.0.rank > best.0.rank {
            best = candidate;
        }
    }
    let (origin, message) = best;
    ConfigError::invalid(origin.at, origin.shown, &message)
}
