//! Configuration errors, each displayed as one line that names the file, position and field.

use std::fmt;

/// Where in which file something was written: 1-based line and column (in characters).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Location {
    /// The file as the user named it, or `configs/…` for a compiled-in default.
    pub file: String,
    pub line: usize,
    pub column: usize,
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}:{}", self.file, self.line, self.column)
    }
}

/// Why a configuration could not be loaded. `Display` is always a single line.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// A file could not be read (missing, unreadable, not UTF-8).
    #[error("{path}: cannot read: {source}")]
    Read {
        path: String,
        source: std::io::Error,
    },
    /// A path that is not a configuration file at all (a directory, an unknown kind of file).
    #[error("{path}: {reason}")]
    NotAConfigFile { path: String, reason: String },
    /// The file is not valid TOML.
    #[error("{at}: {message}")]
    Syntax { at: Location, message: String },
    /// A key is unknown, has the wrong type, is missing, or holds a value the rules reject.
    /// `at` is the key in the file that set the value (a scenario overlay if it did).
    #[error("{at}: {field} {message}")]
    Invalid {
        at: Location,
        /// The key's dotted path as written in that file.
        field: String,
        message: String,
    },
}

impl ConfigError {
    /// The file position the error points at, if it has one.
    pub fn location(&self) -> Option<&Location> {
        match self {
            Self::Syntax { at, .. } | Self::Invalid { at, .. } => Some(at),
            Self::Read { .. } | Self::NotAConfigFile { .. } => None,
        }
    }

    pub(crate) fn syntax(at: Location, message: &str) -> Self {
        Self::Syntax {
            at,
            message: one_line(message),
        }
    }

    pub(crate) fn invalid(at: Location, field: String, message: &str) -> Self {
        Self::Invalid {
            at,
            field,
            message: one_line(message),
        }
    }
}

/// Messages from the TOML parser and serde may hold line breaks; the one-line contract must not.
fn one_line(message: &str) -> String {
    message.split_whitespace().collect::<Vec<_>>().join(" ")
}
