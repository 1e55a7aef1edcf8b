//! The paper's published numbers (Bonetto et al., Tables II for the cafe and III for the small
//! house: mean and std over 20 runs of 600 s), embedded from `eval/data/paper_results.csv`, and
//! the comparison of a sweep's tables against them.

use super::ReportError;
use super::csv;
use super::metric::Metric;
use super::stats::{Stat, relative_difference};
use super::tables::WorldTable;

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

/// Parses the paper's CSV as [`PAPER_RESULTS_CSV`] spells it.
pub fn parse_paper_results(text: &str) -> Result<Vec<PaperRow>, ReportError> {
    let mut rows = Vec::new();
    let mut header_seen = false;
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let l = raw.trim();
        if l.is_empty() || l.starts_with('#') {
            continue;
        }
        let bad = |message: String| ReportError::PaperCsv { line, message };
        if !header_seen {
            if l != PAPER_HEADER {
                return Err(bad(format!("expected the header `{PAPER_HEADER}`")));
            }
            header_seen = true;
            continue;
        }
        let f: Vec<&str> = l.split(',').map(str::trim).collect();
        if f.len() != 10 {
            return Err(bad(format!("expected 10 fields, got {}", f.len())));
        }
        let mut v = [0.0; 8];
        for (k, slot) in v.iter_mut().enumerate() {
            let field = f[k + 2];
            *slot = field
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| bad(format!("field {}: `{field}` is not a number", k + 3)))?;
        }
        let stat = |k: usize| Stat {
            mean: v[2 * k],
            std: v[2 * k + 1],
            n: PAPER_RUNS,
        };
        rows.push(PaperRow {
            world: f[0].to_owned(),
            scenario: f[1].to_owned(),
            stats: [stat(0), stat(1), stat(2), stat(3)],
        });
    }
    if !header_seen {
        return Err(ReportError::PaperCsv {
            line: 0,
            message: "no header".to_owned(),
        });
    }
    Ok(rows)
}

/// The embedded paper results.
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
    let mut out = format!("{COMPARISON_HEADER}\n");
    for r in rows {
        out.push_str(&csv::line(&[
            csv::text(&r.world),
            csv::text(&r.scenario),
            r.metric.key().to_owned(),
            r.ours.map_or(0, |s| s.n).to_string(),
            csv::number(r.ours.map(|s| s.mean)),
            csv::number(r.ours.map(|s| s.std)),
            csv::number(Some(r.paper.mean)),
            csv::number(Some(r.paper.std)),
            csv::number(r.relative_difference),
        ]));
    }
    out
}
