//! Readers for the planner's files in a run directory that the metrics are computed from:
//! `loops.csv` (every closure attempt) and `map_samples.csv` (the grid's statistics every
//! second). Columns are found by their header names, so added columns do not break them.

use std::io::BufRead;

use thiserror::Error;

/// Why a run file could not be read.
#[derive(Debug, Error)]
pub enum RunFileError {
    #[error("line {line}: {message}")]
    Parse { line: usize, message: String },
    #[error("missing column `{0}` in the header")]
    MissingColumn(&'static str),
    #[error("empty file (no header)")]
    Empty,
    #[error("{0}")]
    Io(#[from] std::io::Error),
}

/// One row of `loops.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct LoopRow {
    pub stamp_s: f64,
    /// `visual` (global, appearance) or `proximity` (local, in space).
    pub kind: String,
    /// Keyframe ids (the row numbers of `slam.tum`, from 0).
    pub from: usize,
    pub to: usize,
    pub accepted: bool,
}

/// Accepted closures of a run: the paper's global and local counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ClosureCounts {
    pub visual: u64,
    pub proximity: u64,
}

impl ClosureCounts {
    pub fn total(&self) -> u64 {
        self.visual + self.proximity
    }
}

/// Counts the accepted closures by kind (rejected ones never entered the paper's count).
pub fn count_accepted(rows: &[LoopRow]) -> ClosureCounts {
    let mut c = ClosureCounts::default();
    for r in rows.iter().filter(|r| r.accepted) {
        if r.kind == "proximity" {
            c.proximity += 1;
        } else {
            c.visual += 1;
        }
    }
    c
}

/// A CSV file's header split into names, and each data line split into fields.
struct Table {
    columns: Vec<String>,
    rows: Vec<(usize, Vec<String>)>,
}

impl Table {
    fn read(input: impl BufRead) -> Result<Self, RunFileError> {
        let mut lines = input.lines().enumerate();
        let header = match lines.next() {
            Some((_, line)) => line?,
            None => return Err(RunFileError::Empty),
        };
        let columns = header.split(',').map(|c| c.trim().to_owned()).collect();
        let mut rows = Vec::new();
        for (i, line) in lines {
            let line = line?;
            if !line.trim().is_empty() {
                rows.push((
                    i + 1,
                    line.split(',').map(|f| f.trim().to_owned()).collect(),
                ));
            }
        }
        Ok(Self { columns, rows })
    }

    fn column(&self, name: &'static str) -> Result<usize, RunFileError> {
        self.columns
            .iter()
            .position(|c| c == name)
            .ok_or(RunFileError::MissingColumn(name))
    }
}

fn field(row: &(usize, Vec<String>), k: usize) -> Result<&str, RunFileError> {
    row.1.get(k).map(String::as_str).ok_or(RunFileError::Parse {
        line: row.0,
        message: format!("expected at least {} fields, got {}", k + 1, row.1.len()),
    })
}

fn number(row: &(usize, Vec<String>), k: usize) -> Result<f64, RunFileError> {
    let text = field(row, k)?;
    text.parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or(RunFileError::Parse {
            line: row.0,
            message: format!("field {}: not a finite number: `{text}`", k + 1),
        })
}

fn integer(row: &(usize, Vec<String>), k: usize) -> Result<usize, RunFileError> {
    let text = field(row, k)?;
    text.parse::<usize>().map_err(|e| RunFileError::Parse {
        line: row.0,
        message: format!("field {}: `{text}`: {e}", k + 1),
    })
}

/// Reads `loops.csv`.
pub fn read_loops_csv(input: impl BufRead) -> Result<Vec<LoopRow>, RunFileError> {
    let t = Table::read(input)?;
    let (stamp, kind, from, to, accepted) = (
        t.column("stamp_s")?,
        t.column("kind")?,
        t.column("from")?,
        t.column("to")?,
        t.column("accepted")?,
    );
    t.rows
        .iter()
        .map(|row| {
            Ok(LoopRow {
                stamp_s: number(row, stamp)?,
                kind: field(row, kind)?.to_owned(),
                from: integer(row, from)?,
                to: integer(row, to)?,
                accepted: match field(row, accepted)? {
                    "true" => true,
                    "false" => false,
                    other => {
                        return Err(RunFileError::Parse {
                            line: row.0,
                            message: format!("accepted: expected true or false, got `{other}`"),
                        });
                    }
                },
            })
        })
        .collect()
}

/// One row of `map_samples.csv`: time, known area and total entropy of the planner's grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapSampleRow {
    pub time_s: f64,
    pub known_area_m2: f64,
    pub entropy_bits: f64,
}

/// Reads `map_samples.csv`.
pub fn read_map_samples_csv(input: impl BufRead) -> Result<Vec<MapSampleRow>, RunFileError> {
    let t = Table::read(input)?;
    let (time, area, entropy) = (
        t.column("time_s")?,
        t.column("known_area_m2")?,
        t.column("entropy_bits")?,
    );
    t.rows
        .iter()
        .map(|row| {
            Ok(MapSampleRow {
                time_s: number(row, time)?,
                known_area_m2: number(row, area)?,
                entropy_bits: number(row, entropy)?,
            })
        })
        .collect()
}
