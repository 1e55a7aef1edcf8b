//! Map loading errors, each displayed as one line naming the file (and line) and the problem.

use std::fmt;

use super::pgm::PgmError;

/// Where in which file: the file as the user named it (or `configs/worlds/…` for a shipped world)
/// and, when known, the 1-based line and column.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Location {
    pub file: String,
    pub line: Option<(usize, usize)>,
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.line {
            Some((line, column)) => write!(f, "{}:{line}:{column}", self.file),
            None => f.write_str(&self.file),
        }
    }
}

/// Why a map could not be loaded. `Display` is always a single line.
#[derive(Debug, thiserror::Error)]
pub enum MapError {
    /// The YAML file could not be read.
    #[error("{path}: cannot read: {source}")]
    Read {
        path: String,
        source: std::io::Error,
    },
    /// The YAML is malformed, has an unknown key, lacks a required one or has a value of the
    /// wrong type.
    #[error("{at}: {message}")]
    Yaml { at: Location, message: String },
    /// A key holds a value the rules reject.
    #[error("{at}: {field} {message}")]
    Invalid {
        at: Location,
        field: &'static str,
        message: String,
    },
    /// The image the YAML names could not be read.
    #[error("{at}: image {image} cannot be read: {source}")]
    ImageRead {
        at: Location,
        image: String,
        source: std::io::Error,
    },
    /// The image is not a PGM map_server can use, or is damaged.
    #[error("{image}: {problem}")]
    Image { image: String, problem: PgmError },
}

/// `text` on one line: line breaks become spaces.
pub(crate) fn one_line(text: &str) -> String {
    text.split(['\n', '\r'])
        .map(str::trim)
        .filter(|part| !part.is_empty())
        .collect::<Vec<_>>()
        .join(" ")
}
