//! The report of a sweep (what `swivel report SWEEP_DIR...` writes): the paper's Tables II/III
//! for our trials, their comparison with the paper's numbers, the directions the paper states,
//! and the entropy and explored-area figures (DESIGN §7).
//!
//! [`write_report`] reads every complete trial under the given directories ([`collect`]), so a
//! sweep run in shards is reported from all of its shard directories at once, and writes into
//! one output directory:
//! - `report.md`: counts, per world the tables, the comparison, the directions, figure links;
//! - `table_<world>.csv` per world, `comparison.csv`, `directions.csv`;
//! - per world `entropy_vs_path_<world>.svg`, `entropy_vs_time_<world>.svg`,
//!   `known_area_vs_time_<world>.svg`.
//!
//! Means and stds are over trials, the std the population one (ddof = 0) as numpy computed it
//! for the paper ([`stats`]). The output depends only on the trials' contents, never on where
//! they were found or when: the same trials give the same bytes, however they are sharded.
//! No input panics; what cannot be read or written is a [`ReportError`] naming the file.

pub mod bands;
pub mod collect;
mod csv;
pub mod directions;
pub mod figures;
pub mod markdown;
pub mod metric;
pub mod paper;
pub mod stats;
pub mod tables;

use std::path::{Path, PathBuf};

use thiserror::Error;

pub use bands::{BandStat, Curve, band, world_bands};
pub use collect::{Collected, SCENARIO_ORDER, TrialRecord, collect, scenario_cmp};
pub use directions::{CLAIMS, Claim, DirectionRow, Expect, Verdict, directions, verdict};
pub use metric::Metric;
pub use paper::{ComparisonRow, PaperRow, comparison, paper_results, parse_paper_results};
pub use stats::{Stat, relative_difference};
pub use tables::{ScenarioRow, WorldTable, world_tables};

/// Why a report could not be made.
#[derive(Debug, Error)]
pub enum ReportError {
    /// A file or directory that could not be read, parsed or written.
    #[error("{}: {message}", path.display())]
    File { path: PathBuf, message: String },
    /// One trial found twice with different metrics (e.g. two shards that both ran it).
    #[error(
        "trial {trial} of {world}/{scenario} is in both {} and {} with different metrics",
        first.display(),
        second.display()
    )]
    Conflict {
        world: String,
        scenario: String,
        trial: u32,
        first: PathBuf,
        second: PathBuf,
    },
    /// The embedded paper results (`eval/data/paper_results.csv`) are malformed.
    #[error("eval/data/paper_results.csv line {line}: {message}")]
    PaperCsv { line: usize, message: String },
}

impl ReportError {
    pub(crate) fn file(path: &Path, e: impl std::fmt::Display) -> Self {
        ReportError::File {
            path: path.to_path_buf(),
            message: e.to_string(),
        }
    }
}

/// What [`write_report`] did.
#[derive(Debug, Clone, PartialEq)]
pub struct ReportSummary {
    /// Complete trials reported.
    pub complete: usize,
    /// Trials without `summary.json`, left out.
    pub incomplete: usize,
    /// The worlds reported, in order.
    pub worlds: Vec<String>,
    /// Every file written, in the order written.
    pub written: Vec<PathBuf>,
    /// The text of `report.md`.
    pub markdown: String,
}

/// The label of each world in file names, in order: its characters other than ASCII letters,
/// digits, `-`, `_` and `.` replaced by `_`, and `-2`, `-3`, … appended where two labels would
/// otherwise be the same.
pub fn file_labels(worlds: &[&str]) -> Vec<String> {
    let mut out: Vec<String> = Vec::with_capacity(worlds.len());
    for w in worlds {
        let base: String = w
            .chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.') {
                    c
                } else {
                    '_'
                }
            })
            .collect();
        let base = if base.is_empty() {
            "_".to_owned()
        } else {
            base
        };
        let mut label = base.clone();
        let mut k = 2;
        while out.contains(&label) {
            label = format!("{base}-{k}");
            k += 1;
        }
        out.push(label);
    }
    out
}

fn write(
    out: &Path,
    name: &str,
    text: &str,
    written: &mut Vec<PathBuf>,
) -> Result<(), ReportError> {
    let path = out.join(name);
    model::regular_file::write_regular(&path, text).map_err(|e| ReportError::file(&path, e))?;
    written.push(path);
    Ok(())
}

/// Reports the trials under `dirs` into the directory `out` (made if missing): see the module
/// documentation for the files.
pub fn write_report(dirs: &[PathBuf], out: &Path) -> Result<ReportSummary, ReportError> {
    let collected = collect(dirs)?;
    let paper = paper_results()?;
    let tables = world_tables(&collected);
    let comparison_rows = comparison(&tables, &paper);
    let direction_rows = directions(&tables, &paper);
    let worlds: Vec<&str> = tables.iter().map(|t| t.world.as_str()).collect();
    let labels = file_labels(&worlds);

    std::fs::create_dir_all(out).map_err(|e| ReportError::file(out, e))?;
    let mut written = Vec::new();
    for (table, label) in tables.iter().zip(&labels) {
        write(
            out,
            &format!("table_{label}.csv"),
            &tables::table_csv(table),
            &mut written,
        )?;
    }
    for (world, label) in worlds.iter().zip(&labels) {
        written.extend(figures::write_world_figures(&collected, world, label, out)?);
    }
    write(
        out,
        "comparison.csv",
        &paper::comparison_csv(&comparison_rows),
        &mut written,
    )?;
    write(
        out,
        "directions.csv",
        &directions::directions_csv(&direction_rows),
        &mut written,
    )?;

    let markdown = markdown::render(&markdown::MarkdownInput {
        complete: collected.records.len(),
        incomplete: collected.incomplete,
        tables: &tables,
        comparison: &comparison_rows,
        directions: &direction_rows,
        file_labels: &labels,
        figures: true,
    });
    write(out, "report.md", &markdown, &mut written)?;

    Ok(ReportSummary {
        complete: collected.records.len(),
        incomplete: collected.incomplete,
        worlds: worlds.iter().map(|w| (*w).to_owned()).collect(),
        written,
        markdown,
    })
}
