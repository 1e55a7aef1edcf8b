//! One parsed TOML file: its values, and the position of every key in it.

use std::collections::BTreeMap;

use serde::Deserialize;
use toml::de::{DeTable, DeValue};

use super::error::{ConfigError, Location};

/// A dotted key path, one element per key (`["robot_ekf", "wheel_odom", "fuse"]`).
pub(crate) type KeyPath = Vec<String>;

/// A parsed file. `keys` holds every key path in the file, tables included, with where its key was
/// written; arrays are leaves (no position is kept for what is inside them).
pub(crate) struct Document {
    pub name: String,
    pub table: toml::Table,
    pub keys: BTreeMap<KeyPath, Location>,
}

impl Document {
    /// Parses `text`, which came from the file called `name` (used in error messages).
    pub(crate) fn parse(name: &str, text: &str) -> Result<Self, ConfigError> {
        let root = DeTable::parse(text).map_err(|e| {
            let offset = e.span().map_or(0, |span| span.start);
            let at = locate(name, text, offset);
            // The offending line names the key being written, which the parser's message may not.
            let message = match text.lines().nth(at.line - 1).map(str::trim) {
                Some(line) if !line.is_empty() => format!("{} in `{}`", e.message(), excerpt(line)),
                _ => e.message().to_owned(),
            };
            ConfigError::syntax(at, &message)
        })?;
        let mut keys = BTreeMap::new();
        collect_keys(name, text, root.get_ref(), &mut Vec::new(), &mut keys);
        let table = toml::Table::deserialize(toml::de::Deserializer::from(root))
            .map_err(|e| ConfigError::syntax(locate(name, text, 0), e.message()))?;
        Ok(Self {
            name: name.to_owned(),
            table,
            keys,
        })
    }

    /// Where the file starts: the position reported for something the file lacks.
    pub(crate) fn start(&self) -> Location {
        Location {
            file: self.name.clone(),
            line: 1,
            column: 1,
        }
    }
}

fn collect_keys(
    name: &str,
    text: &str,
    table: &DeTable<'_>,
    prefix: &mut KeyPath,
    keys: &mut BTreeMap<KeyPath, Location>,
) {
    for (key, value) in table.iter() {
        prefix.push(key.get_ref().to_string());
        keys.insert(prefix.clone(), locate(name, text, key.span().start));
        if let DeValue::Table(inner) = value.get_ref() {
            collect_keys(name, text, inner, prefix, keys);
        }
        prefix.pop();
    }
}

/// A line short enough to quote in a one-line message.
fn excerpt(line: &str) -> String {
    const MAX_CHARS: usize = 60;
    if line.chars().count() <= MAX_CHARS {
        line.to_owned()
    } else {
        line.chars().take(MAX_CHARS).chain(['…']).collect()
    }
}

/// Turns a byte offset into a 1-based line and character column.
fn locate(name: &str, text: &str, offset: usize) -> Location {
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &text[..offset];
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    Location {
        file: name.to_owned(),
        line: before.matches('\n').count() + 1,
        column: before[line_start..].chars().count() + 1,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_are_located_at_line_and_column() {
        let doc =
            Document::parse("f.toml", "a = 1\n[t]\n  b = \"é\"\n[t.u]\nc = [1, 2]\n").unwrap();
        let at = |path: &[&str]| {
            let path: KeyPath = path.iter().map(|s| s.to_string()).collect();
            let l = &doc.keys[&path];
            (l.line, l.column)
        };
        assert_eq!(at(&["a"]), (1, 1));
        assert_eq!(at(&["t"]), (2, 2));
        assert_eq!(at(&["t", "b"]), (3, 3));
        assert_eq!(at(&["t", "u", "c"]), (5, 1));
        assert_eq!(doc.table["t"]["u"]["c"].as_array().map(Vec::len), Some(2));
    }

    #[test]
    fn syntax_errors_point_into_the_file() {
        let err = Document::parse("f.toml", "a = 1\nb = = 2\n").err().unwrap();
        let at = err.location().unwrap();
        assert_eq!((at.file.as_str(), at.line), ("f.toml", 2));
        let text = err.to_string();
        assert_eq!(text.lines().count(), 1);
        assert!(text.ends_with(" in `b = = 2`"), "{text}");
    }

    #[test]
    fn duplicate_keys_are_syntax_errors() {
        let err = Document::parse("f.toml", "a = 1\na = 2\n").err().unwrap();
        assert!(matches!(err, ConfigError::Syntax { .. }), "{err}");
    }
}
