//! TUM trajectory files (`timestamp tx ty tz qx qy qz qw`), the format of `slam.tum` and
//! `ground_truth.tum` (DESIGN §7), read and written as evo and the TUM benchmark tools do.

use std::fmt::Write as _;
use std::fs;
use std::path::Path;

use thiserror::Error;

/// One stamped pose: time (s), position (m) and orientation as a quaternion (x, y, z, w).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TumPose {
    pub t: f64,
    pub p: [f64; 3],
    pub q: [f64; 4],
}

/// The names of a TUM line's eight fields, for error messages.
const FIELDS: [&str; 8] = ["timestamp", "tx", "ty", "tz", "qx", "qy", "qz", "qw"];

/// Why a TUM file could not be read or written; parse errors name the file and the 1-based line.
#[derive(Debug, Error)]
pub enum TumError {
    #[error("{path}: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    #[error("{path}:{line}: expected 8 fields (timestamp tx ty tz qx qy qz qw), found {found}")]
    FieldCount {
        path: String,
        line: usize,
        found: usize,
    },
    #[error("{path}:{line}: field {field} is not a number: {text:?}")]
    Number {
        path: String,
        line: usize,
        field: &'static str,
        text: String,
    },
    #[error("{path}:{line}: field {field} is not finite: {text:?}")]
    NotFinite {
        path: String,
        line: usize,
        field: &'static str,
        text: String,
    },
}

/// Reads a TUM file.
pub fn read_tum(path: &Path) -> Result<Vec<TumPose>, TumError> {
    let name = path.display().to_string();
    let text = fs::read_to_string(path).map_err(|source| TumError::Io {
        path: name.clone(),
        source,
    })?;
    parse_tum(&name, &text)
}

/// Parses TUM text; `name` is used in error messages.
///
/// As in the TUM tools' `read_file_list`, `#` starts a comment line, blank lines are skipped and
/// commas count as separators; poses are kept in file order (association does not need them sorted).
pub fn parse_tum(name: &str, text: &str) -> Result<Vec<TumPose>, TumError> {
    let mut poses = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line = raw.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let fields: Vec<&str> = line
            .split(|c: char| c.is_whitespace() || c == ',')
            .filter(|f| !f.is_empty())
            .collect();
        if fields.len() != FIELDS.len() {
            return Err(TumError::FieldCount {
                path: name.to_owned(),
                line: i + 1,
                found: fields.len(),
            });
        }
        let mut v = [0.0; 8];
        for (k, text) in fields.iter().enumerate() {
            let x: f64 = text.parse().map_err(|_| TumError::Number {
                path: name.to_owned(),
                line: i + 1,
                field: FIELDS[k],
                text: (*text).to_owned(),
            })?;
            // "nan"/"inf" parse as f64 but would poison every statistic downstream.
            if !x.is_finite() {
                return Err(TumError::NotFinite {
                    path: name.to_owned(),
                    line: i + 1,
                    field: FIELDS[k],
                    text: (*text).to_owned(),
                });
            }
            v[k] = x;
        }
        poses.push(TumPose {
            t: v[0],
            p: [v[1], v[2], v[3]],
            q: [v[4], v[5], v[6], v[7]],
        });
    }
    Ok(poses)
}

/// TUM text for `poses`, one line each; Rust's shortest round-trip float formatting makes
/// `parse_tum(to_tum_string(p)) == p` exactly.
pub fn to_tum_string(poses: &[TumPose]) -> String {
    let mut out = String::from("# timestamp tx ty tz qx qy qz qw\n");
    for pose in poses {
        let [x, y, z] = pose.p;
        let [qx, qy, qz, qw] = pose.q;
        // Writing to a String cannot fail.
        let _ = writeln!(out, "{} {x} {y} {z} {qx} {qy} {qz} {qw}", pose.t);
    }
    out
}

/// Writes `poses` as a TUM file.
pub fn write_tum(path: &Path, poses: &[TumPose]) -> Result<(), TumError> {
    model::regular_file::write_regular(path, to_tum_string(poses)).map_err(|source| TumError::Io {
        path: path.display().to_string(),
        source,
    })
}
