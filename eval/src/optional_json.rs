//! Reading a JSON side file that a run directory may or may not have.
//!
//! The executives write some files only when they measured something (`control_counters.json`,
//! `estimator_consistency.json`); a missing file is an answer, a malformed one is an error.

use std::path::Path;

use serde::de::DeserializeOwned;

/// `Ok(None)` when `path` does not exist, `Ok(Some(value))` when it parses, and an error naming
/// the file otherwise.
pub fn read_optional_json<T: DeserializeOwned>(path: &Path) -> Result<Option<T>, String> {
    match std::fs::read_to_string(path) {
        Ok(text) => serde_json::from_str(&text)
            .map(Some)
            .map_err(|e| format!("{}: {e}", path.display())),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(format!("{}: {e}", path.display())),
    }
}
