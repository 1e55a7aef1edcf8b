//! `report.md`: the sweep's tables, the comparison with the paper, the directions and the links
//! to the figures as one markdown document, numbers with 3 decimals as in the paper's tables.

use std::fmt::Write;

use super::bands::Curve;
use super::directions::DirectionRow;
use super::figures::figure_file_name;
use super::metric::Metric;
use super::paper::{ComparisonRow, paper_table};
use super::stats::Stat;
use super::tables::{ScenarioRow, WorldTable};

/// Everything `report.md` shows.
#[derive(Debug, Clone, Copy)]
pub struct MarkdownInput<'a> {
    pub complete: usize,
    pub incomplete: usize,
    pub tables: &'a [WorldTable],
    pub comparison: &'a [ComparisonRow],
    pub directions: &'a [DirectionRow],
    /// For each table (same order): the file label of its world in the file names.
    pub file_labels: &'a [String],
    /// Whether the figures were written (their links are listed only then).
    pub figures: bool,
}

/// Markdown-safe text: characters with a markdown meaning are escaped, line breaks become spaces.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '\\' | '|' | '*' | '_' | '`' | '[' | ']' | '<' | '>' | '#' => {
                out.push('\\');
                out.push(c);
            }
            '\n' | '\r' => out.push(' '),
            c => out.push(c),
        }
    }
    out
}

/// A number with 3 decimals, `—` when missing or not finite.
fn num(v: Option<f64>) -> String {
    match v {
        Some(v) if v.is_finite() => format!("{v:.3}"),
        _ => "—".to_owned(),
    }
}

/// `mean ± std`, with the count when it is not the row's `n`.
fn mean_std(s: Option<Stat>, n: usize) -> String {
    match s {
        Some(s) if s.n != n => {
            format!("{} ± {} (n = {})", num(Some(s.mean)), num(Some(s.std)), s.n)
        }
        Some(s) => format!("{} ± {}", num(Some(s.mean)), num(Some(s.std))),
        None => "—".to_owned(),
    }
}

/// A relative difference as a signed percentage.
fn percent(d: Option<f64>) -> String {
    match d {
        Some(d) if d.is_finite() => format!("{:+.1} %", d * 100.0),
        _ => "—".to_owned(),
    }
}

/// `1 world`, `2 worlds`.
fn count(n: usize, what: &str) -> String {
    if n == 1 {
        format!("1 {what}")
    } else {
        format!("{n} {what}s")
    }
}

fn row(cells: &[String]) -> String {
    format!("| {} |\n", cells.join(" | "))
}

fn separator(columns: usize) -> String {
    row(&vec!["---".to_owned(); columns])
}

/// The paper's columns of one world (its Tables II, III), with each mean and std apart.
fn paper_columns(out: &mut String, rows: &[ScenarioRow]) {
    let mut head = vec!["scenario".to_owned(), "n".to_owned()];
    for m in Metric::PAPER {
        head.push(format!("{} mean", m.label()));
        head.push("std".to_owned());
    }
    out.push_str(&row(&head));
    out.push_str(&separator(head.len()));
    for r in rows {
        let mut cells = vec![escape(&r.scenario), r.n.to_string()];
        for m in Metric::PAPER {
            let s = r.stat(m);
            let note = match s {
                Some(s) if s.n != r.n => format!(" (n = {})", s.n),
                _ => String::new(),
            };
            cells.push(format!("{}{note}", num(s.map(|s| s.mean))));
            cells.push(num(s.map(|s| s.std)));
        }
        out.push_str(&row(&cells));
    }
}

/// The further metrics of one world, `mean ± std`.
fn further_columns(out: &mut String, rows: &[ScenarioRow]) {
    let further: Vec<Metric> = Metric::ALL
        .into_iter()
        .filter(|m| !Metric::PAPER.contains(m))
        .collect();
    let mut head = vec!["scenario".to_owned()];
    head.extend(further.iter().map(|m| m.label().to_owned()));
    out.push_str(&row(&head));
    out.push_str(&separator(head.len()));
    for r in rows {
        let mut cells = vec![escape(&r.scenario)];
        cells.extend(further.iter().map(|m| mean_std(r.stat(*m), r.n)));
        out.push_str(&row(&cells));
    }
}

fn comparison_section(out: &mut String, world: &str, rows: &[&ComparisonRow]) {
    let Some(table) = paper_table(world) else {
        out.push_str("The paper has no table for this world.\n\n");
        return;
    };
    if rows.is_empty() {
        let _ = writeln!(
            out,
            "None of the paper's scenarios of its {table} is here.\n"
        );
        return;
    }
    let _ = writeln!(
        out,
        "Ours against the paper's {table} (20 runs); difference = (ours − paper) / paper.\n"
    );
    let head = ["scenario", "metric", "n", "ours", "paper", "difference"].map(str::to_owned);
    out.push_str(&row(&head));
    out.push_str(&separator(head.len()));
    for r in rows {
        out.push_str(&row(&[
            escape(&r.scenario),
            r.metric.label().to_owned(),
            r.ours.map_or(0, |s| s.n).to_string(),
            mean_std(r.ours, r.ours.map_or(0, |s| s.n)),
            mean_std(Some(r.paper), r.paper.n),
            percent(r.relative_difference),
        ]));
    }
    out.push('\n');
}

fn directions_section(out: &mut String, rows: &[&DirectionRow]) {
    if rows.is_empty() {
        out.push_str("No claim of the paper has both of its scenarios here.\n\n");
        return;
    }
    out.push_str(
        "Difference = (scenario − baseline) / baseline of the means; reproduced: the stated \
         sign, or for \"no change\" |difference| within the tolerance. The paper column is the \
         same on its tables (— where it states the direction only in text or figures).\n\n",
    );
    let head = [
        "scenario",
        "baseline",
        "metric",
        "expected",
        "ours",
        "reproduced",
        "paper",
        "paper agrees",
        "the paper says",
    ]
    .map(str::to_owned);
    out.push_str(&row(&head));
    out.push_str(&separator(head.len()));
    for r in rows {
        let paper = match (&r.paper_baseline, r.paper) {
            (Some(b), Some(_)) if *b != r.baseline => {
                format!("{} (vs {})", percent(r.paper), escape(b))
            }
            _ => percent(r.paper),
        };
        out.push_str(&row(&[
            escape(r.claim.scenario),
            escape(&r.baseline),
            r.claim.metric.label().to_owned(),
            r.claim.expect.describe(),
            percent(r.ours),
            r.ours_verdict.as_str().to_owned(),
            paper,
            r.paper_verdict.as_str().to_owned(),
            escape(r.claim.stated),
        ]));
    }
    out.push('\n');
}

/// The whole `report.md`.
pub fn render(input: &MarkdownInput) -> String {
    let mut out = String::from("# swivel sweep report\n\n");
    let _ = writeln!(
        out,
        "{} in {}; {} (no `summary.json`) left out.\n",
        count(input.complete, "complete trial"),
        count(input.tables.len(), "world"),
        count(input.incomplete, "incomplete trial"),
    );
    out.push_str(
        "Each row is the mean and std over a scenario's complete trials; the std is the \
         population one (ddof = 0), as numpy computed it for the paper. A value some trials lack \
         is over those that have it, with its count. Numbers have 3 decimals as in the paper's \
         tables.\n\n",
    );
    for (i, table) in input.tables.iter().enumerate() {
        let label = input.file_labels.get(i).map_or("", String::as_str);
        let _ = writeln!(out, "## World {}\n", escape(&table.world));
        out.push_str("### Results\n\n");
        paper_columns(&mut out, &table.rows);
        out.push('\n');
        further_columns(&mut out, &table.rows);
        let _ = writeln!(out, "\nAs CSV: [table_{label}.csv](table_{label}.csv)\n");

        out.push_str("### Comparison with the paper\n\n");
        let comparison: Vec<&ComparisonRow> = input
            .comparison
            .iter()
            .filter(|r| r.world == table.world)
            .collect();
        comparison_section(&mut out, &table.world, &comparison);

        out.push_str("### Directions the paper states\n\n");
        let directions: Vec<&DirectionRow> = input
            .directions
            .iter()
            .filter(|r| r.world == table.world)
            .collect();
        directions_section(&mut out, &directions);

        if input.figures {
            out.push_str("### Figures\n\nMean ± std over the trials at each 2 s bucket.\n\n");
            for curve in Curve::ALL {
                let _ = writeln!(
                    out,
                    "- [{}]({})",
                    curve.describe(),
                    figure_file_name(curve, label)
                );
            }
            out.push('\n');
        }
    }
    out.push_str(
        "All worlds: [comparison.csv](comparison.csv), [directions.csv](directions.csv).\n",
    );
    out
}
