//! The merged configuration, section by section, remembering which file and key set each value.

use std::collections::BTreeMap;

use super::Section;
use super::document::{Document, KeyPath};
use super::embedded;
use super::error::Location;

/// How much a file is to blame when a rule spanning several keys fails: the key set by the
/// highest-ranked file is reported. Compiled-in defaults are tested, so user files outrank them,
/// and an overlay outranks the section files it modifies.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) enum Rank {
    DefaultSection,
    DefaultOverlay,
    UserSection,
    UserOverlay,
}

/// The file position that set a key, and the key's path as written there.
#[derive(Debug, Clone)]
pub(crate) struct Origin {
    pub at: Location,
    pub shown: String,
    pub rank: Rank,
}

#[derive(Default)]
pub(crate) struct Tree {
    tables: BTreeMap<Section, toml::Table>,
    /// Keyed by the full path, section name first; `[section]` itself maps to its file's start.
    origins: BTreeMap<KeyPath, Origin>,
}

impl Tree {
    /// Uses `doc` as the whole of `section`.
    pub(crate) fn set_section(&mut self, section: Section, doc: Document, rank: Rank) {
        let root = vec![section.name().to_owned()];
        self.forget(&root);
        self.origins.insert(
            root.clone(),
            Origin {
                at: doc.start(),
                shown: String::new(),
                rank,
            },
        );
        self.remember(&root, &[], &doc, rank);
        self.tables.insert(section, doc.table);
    }

    /// Merges `table`, the value of key `section` in overlay `doc`, into the section key by key:
    /// tables merge recursively, anything else replaces what was there.
    pub(crate) fn overlay(
        &mut self,
        section: Section,
        table: toml::Table,
        doc: &Document,
        rank: Rank,
    ) {
        let mut target = self.tables.remove(&section).unwrap_or_default();
        let mut path = vec![section.name().to_owned()];
        self.merge(&mut target, table, &mut path, doc, rank);
        self.tables.insert(section, target);
    }

    fn merge(
        &mut self,
        target: &mut toml::Table,
        source: toml::Table,
        path: &mut KeyPath,
        doc: &Document,
        rank: Rank,
    ) {
        for (key, value) in source {
            path.push(key.clone());
            let replacement = match (target.get_mut(&key), value) {
                (Some(toml::Value::Table(inner)), toml::Value::Table(source)) => {
                    self.merge(inner, source, path, doc, rank);
                    None
                }
                (_, value) => Some(value),
            };
            if let Some(value) = replacement {
                target.insert(key, value);
                self.forget(path);
                // An overlay's keys carry the section name, just like the full path.
                self.remember(path, path, doc, rank);
            }
            path.pop();
        }
    }

    /// Takes a section's table out for deserialisation.
    pub(crate) fn take(&mut self, section: Section) -> toml::Table {
        self.tables.remove(&section).unwrap_or_default()
    }

    /// Where the key at `path` (relative to `section`) was set. A key no file wrote (a missing one,
    /// or an element inside an array) is placed at its nearest written ancestor.
    pub(crate) fn locate(&self, section: Section, path: &[String]) -> Origin {
        let mut full = vec![section.name().to_owned()];
        full.extend_from_slice(path);
        for len in (1..=full.len()).rev() {
            if let Some(origin) = self.origins.get(&full[..len]) {
                return Origin {
                    shown: join(&origin.shown, &full[len..]),
                    ..origin.clone()
                };
            }
        }
        // Every section is set before anything is located, so this is only a safe fallback.
        Origin {
            at: Location {
                file: embedded::section(section).name.to_owned(),
                line: 1,
                column: 1,
            },
            shown: join("", path),
            rank: Rank::DefaultSection,
        }
    }

    /// Drops the origins of `path` and everything below it: a new value replaces them all.
    fn forget(&mut self, path: &[String]) {
        self.origins.retain(|key, _| !key.starts_with(path));
    }

    /// Records every key of `doc` at or below `doc_path` under `full`.
    fn remember(&mut self, full: &[String], doc_path: &[String], doc: &Document, rank: Rank) {
        let below = doc
            .keys
            .range(doc_path.to_vec()..)
            .take_while(|(key, _)| key.starts_with(doc_path));
        for (key, at) in below {
            let mut path = full.to_vec();
            path.extend_from_slice(&key[doc_path.len()..]);
            self.origins.insert(
                path,
                Origin {
                    at: at.clone(),
                    shown: key.join("."),
                    rank,
                },
            );
        }
    }
}

/// `base` extended by `rest`, with array indices (`[2]`) attached without a dot.
fn join(base: &str, rest: &[String]) -> String {
    let mut out = base.to_owned();
    for part in rest {
        if !out.is_empty() && !part.starts_with('[') {
            out.push('.');
        }
        out.push_str(part);
    }
    out
}
