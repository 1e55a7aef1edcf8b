//! Readers for the planner's files in a run directory that the metrics are computed from:
//! `loops.csv` (every closure attempt) and `map_samples.csv` (the grid's statistics every
//! second), through [`crate::csv_table`].

use std::io::BufRead;

use crate::csv_table::Table;

/// Why a run file could not be read.
pub use crate::csv_table::CsvError as RunFileError;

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

/// Reads `loops.csv`.
pub fn read_loops_csv(input: impl BufRead) -> Result<Vec<LoopRow>, RunFileError> {
    let t = Table::read(input)?;
    let [stamp, kind, from, to, accepted] =
        t.columns(["stamp_s", "kind", "from", "to", "accepted"])?;
    t.rows
        .iter()
        .map(|row| {
            Ok(LoopRow {
                stamp_s: row.number(stamp)?,
                kind: row.text(kind)?.to_owned(),
                from: row.parse(from)?,
                to: row.parse(to)?,
                accepted: row.parse(accepted)?,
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
    let [time, area, entropy] = t.columns(["time_s", "known_area_m2", "entropy_bits"])?;
    t.rows
        .iter()
        .map(|row| {
            Ok(MapSampleRow {
                time_s: row.number(time)?,
                known_area_m2: row.number(area)?,
                entropy_bits: row.number(entropy)?,
            })
        })
        .collect()
}
