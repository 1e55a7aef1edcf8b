//! Tests of the configuration: defaults, scenarios, round trip and error reporting.
//!
//! They resolve in-memory texts, so that every case names its own "file".

mod defaults;
mod errors;
mod round_trip;
mod scenarios;

use std::borrow::Cow;

use super::loader::{Overlay, Source, resolve};
use super::{Config, ConfigError, Scenario, Section, embedded};

/// A user-given file.
pub(super) fn user(name: &str, text: &str) -> Source {
    Source {
        name: name.to_owned(),
        text: Cow::Owned(text.to_owned()),
        user: true,
    }
}

/// The compiled-in defaults with `replaced` sections swapped in and an optional overlay.
pub(super) fn resolve_with(
    replaced: Vec<(Section, Source)>,
    overlay: Option<Source>,
) -> Result<Config, ConfigError> {
    let mut replaced = replaced;
    let base = Section::ALL
        .into_iter()
        .map(
            |section| match replaced.iter().position(|(s, _)| *s == section) {
                Some(i) => replaced.remove(i).1,
                None => {
                    let file = embedded::section(section);
                    Source {
                        name: file.name.to_owned(),
                        text: Cow::Borrowed(file.text),
                        user: false,
                    }
                }
            },
        )
        .collect();
    let overlay = overlay.map(|source| Overlay {
        source,
        expected: None,
    });
    resolve(base, overlay)
}

/// A default section file with the first line that sets `key` replaced by `key = value`, and that
/// line's 1-based number. `key` must start a line of the file.
pub(super) fn with_value(section: Section, key: &str, value: &str) -> (String, usize) {
    let text = embedded::section(section).text;
    let mut found = None;
    let lines: Vec<String> = text
        .lines()
        .enumerate()
        .map(|(i, line)| {
            if found.is_none() && line.starts_with(&format!("{key} =")) {
                found = Some(i + 1);
                format!("{key} = {value}")
            } else {
                line.to_owned()
            }
        })
        .collect();
    let line = found.unwrap_or_else(|| panic!("{key} is not set in {section}.toml"));
    (lines.join("\n") + "\n", line)
}

/// The error's one-line message, checked to be one line.
pub(super) fn message(result: Result<Config, ConfigError>) -> String {
    let error = result.expect_err("the configuration should be rejected");
    let text = error.to_string();
    assert_eq!(text.lines().count(), 1, "not one line: {text:?}");
    text
}

pub(super) fn all_scenarios() -> impl Iterator<Item = Scenario> {
    Scenario::ALL.into_iter()
}
