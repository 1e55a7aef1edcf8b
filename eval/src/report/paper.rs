//! The paper's published numbers (Bonetto et al., Tables II for the cafe and III for the small
//! house: mean and std over 20 runs of 600 s), embedded from `eval/data/paper_results.csv`, and
//! the comparison of a sweep's tables against them.

use super::ReportError;
use super::csv;
use super::metric::Metric;
use super::stats::{Stat, relative_difference};
use super::tables::WorldTable;
use crate::csv_table::{CsvError, Table};

/// `eval/data/paper_results.csv`: `#` comment lines, a header, one line per (world, scenario).
pub const PAPER_RESULTS_CSV: &str = include_str!("../../data/paper_results.csv");

/// The header [`parse_paper_results`] requires.
pub const PAPER_HEADER: &str = "world,scenario,bac_mean,bac_std,wheel_rot_per_m_mean,\
wheel_rot_per_m_std,ate_rmse_m_mean,ate_rmse_m_std,loops_per_m_mean,loops_per_m_std";

/// Runs per configuration behind each of the paper's means (its §IV-A).
pub const PAPER_RUNS: usize = 20;

/// The paper's table for a world label: `cafe` is its Table II, `small_house` its Table III.
pub fn paper_table(world: &str) -> Option<&'static str> {
    match world {
        "cafe" => Some("Table II"),
        "small_house" => Some("Table III"),
        _ => None,
    }
}

/// One row of the paper's tables.
#[derive(Debug, Clone, PartialEq)]
pub struct PaperRow {
    pub world: String,
    pub scenario: String,
    /// BAC, wheel rotation per metre, ATE RMSE, loops per metre, as [`Metric::PAPER`]; each with
    /// `n` = [`PAPER_RUNS`].
    pub stats: [Stat; 4],
}

impl PaperRow {
    /// The paper's value of `metric`; `None` for a metric its tables do not have.
    pub fn stat(&self, metric: Metric) -> Option<Stat> {
        Metric::PAPER
            .iter()
            .position(|m| *m == metric)
            .map(|i| self.stats[i])
    }
}

/// Parses the paper's CSV as [`PAPER_RESULTS_CSV`] spells it, with the project's CSV reader
/// ([`crate::csv_table`], `#` lines skipped).
pub fn parse_paper_results(text: &str) -> Result<Vec<PaperRow>, ReportError> {
    let bad = |line: usize, message: String| ReportError::PaperCsv { line, message };
    let table = match Table::read_with_comments(text.as_bytes(), Some(b'#')) {
        Ok(t) => t,
        Err(CsvError::Empty) => return Err(bad(0, "no header".to_owned())),
        Err(CsvError::Parse { line, message }) => return Err(bad(line, message)),
        Err(e) => return Err(bad(0, e.to_string())),
    };
    if !table
        .header()
        .iter()
        .map(String::as_str)
        .eq(PAPER_HEADER.split(','))
    {
        return Err(bad(
            header_line(text),
            format!("expected the header `{PAPER_HEADER}`"),
        ));
    }
    let mut rows = Vec::new();
    for row in &table.rows {
        let line = row.line();
        if row.field_count() != 10 {
            return Err(bad(
                line,
                format!("expected 10 fields, got {}", row.field_count()),
            ));
        }
        let mut v = [0.0; 8];
        for (k, slot) in v.iter_mut().enumerate() {
            *slot = row.number(k + 2).map_err(|_| {
                let field = row.text(k + 2).unwrap_or_default();
                bad(line, format!("field {}: `{field}` is not a number", k + 3))
            })?;
        }
        let stat = |k: usize| Stat {
            mean: v[2 * k],
            std: v[2 * k + 1],
            n: PAPER_RUNS,
        };
        rows.push(PaperRow {
            world: row.text(0).unwrap_or_default().to_owned(),
            scenario: row.text(1).unwrap_or_default().to_owned(),
            stats: [stat(0), stat(1), stat(2), stat(3)],
        });
    }
    Ok(rows)
}

/// The 1-based line of the header: the first that is neither blank nor a `#` comment.
fn header_line(text: &str) -> usize {
    text.lines()
        .position(|l| !l.trim().is_empty() && !l.trim_start().starts_with('#'))
        .map_or(0, |i| i + 1)
}

pub fn paper_results() -> Result<Vec<PaperRow>, ReportError> {
    parse_paper_results(PAPER_RESULTS_CSV)
}

/// The paper's row for a world and scenario.
pub fn paper_row<'a>(paper: &'a [PaperRow], world: &str, scenario: &str) -> Option<&'a PaperRow> {
    paper
        .iter()
        .find(|r| r.world == world && r.scenario == scenario)
}

/// One metric of one scenario, ours against the paper's.
#[derive(Debug, Clone, PartialEq)]
pub struct ComparisonRow {
    pub world: String,
    pub scenario: String,
    pub metric: Metric,
    /// `None` when none of our trials has the value.
    pub ours: Option<Stat>,
    pub paper: Stat,
    /// `(ours − paper) / paper` of the means.
    pub relative_difference: Option<f64>,
}

/// The comparison rows of every table whose world the paper has, for each scenario both have,
/// each of the paper's four metrics; in table order.
pub fn comparison(tables: &[WorldTable], paper: &[PaperRow]) -> Vec<ComparisonRow> {
    let mut out = Vec::new();
    for table in tables {
        for row in &table.rows {
            let Some(p) = paper_row(paper, &table.world, &row.scenario) else {
                continue;
            };
            for metric in Metric::PAPER {
                let Some(theirs) = p.stat(metric) else {
                    continue;
                };
                let ours = row.stat(metric);
                out.push(ComparisonRow {
                    world: table.world.clone(),
                    scenario: row.scenario.clone(),
                    metric,
                    ours,
                    paper: theirs,
                    relative_difference: ours
                        .and_then(|o| relative_difference(o.mean, theirs.mean)),
                });
            }
        }
    }
    out
}

/// The header of `comparison.csv`.
pub const COMPARISON_HEADER: &str = "world,scenario,metric,n,ours_mean,ours_std,paper_mean,\
paper_std,relative_difference";

/// `comparison.csv`: one line per [`ComparisonRow`]; `n` is our trial count for the value.
pub fn comparison_csv(rows: &[ComparisonRow]) -> String {
    let mut out = csv::Document::new(COMPARISON_HEADER.split(','));
    for r in rows {
        out.record([
            r.world.clone(),
            r.scenario.clone(),
            r.metric.key().to_owned(),
            r.ours.map_or(0, |s| s.n).to_string(),
            csv::number(r.ours.map(|s| s.mean)),
            csv::number(r.ours.map(|s| s.std)),
            csv::number(Some(r.paper.mean)),
            csv::number(Some(r.paper.std)),
            csv::number(r.relative_difference),
        ]);
    }
    out.finish()
}
