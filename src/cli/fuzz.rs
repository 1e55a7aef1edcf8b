//! `swivel fuzz`: feeds every reader of outside input a seeded stream of mutated inputs
//! ([`crate::fuzz`]) and prints, per reader, what it accepted, rejected (by kind), and what made
//! it panic. Exit 0 when nothing panicked, 1 when something did (or an input hung), 2 for bad
//! arguments.

use std::io::Write;
use std::process::ExitCode;

use super::{EXIT_BAD_INPUT, EXIT_RUNTIME, say};
use crate::fuzz;

/// Fuzz every reader of outside input (messages, recordings, worlds, configs, routes)
#[derive(clap::Args)]
pub struct Args {
    /// Inputs per reader
    #[arg(long, default_value_t = 1_000_000)]
    inputs: u64,
    /// Seed of the input streams (an input is a function of the seed, the reader and its index)
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Only the readers whose name contains this (e.g. `msg:`, `mcap`, `world`); repeatable
    #[arg(long, value_name = "TEXT")]
    only: Vec<String>,
    /// Print the report as JSON on stdout instead of the table
    #[arg(long)]
    json: bool,
}

pub fn run(args: &Args) -> ExitCode {
    let targets: Vec<_> = fuzz::targets::all()
        .into_iter()
        .filter(|t| args.only.is_empty() || args.only.iter().any(|o| t.name.contains(o.as_str())))
        .collect();
    if targets.is_empty() {
        say(&format!("swivel fuzz: no reader matches {:?}", args.only));
        return ExitCode::from(EXIT_BAD_INPUT);
    }
    let report = fuzz::run(&targets, args.inputs, args.seed, |name| {
        if !args.json {
            say(&format!("swivel fuzz: {name} ..."));
        }
    });
    let mut out = std::io::stdout().lock();
    let written = if args.json {
        serde_json::to_string_pretty(&report)
            .map_err(std::io::Error::other)
            .and_then(|j| writeln!(out, "{j}"))
    } else {
        write_table(&mut out, &report)
    };
    if let Err(e) = written {
        say(&format!("swivel fuzz: cannot write the report: {e}"));
        return ExitCode::from(EXIT_RUNTIME);
    }
    if report.panics() > 0 {
        say(&format!(
            "swivel fuzz: {} inputs panicked (first_panic names each reader's first)",
            report.panics()
        ));
        return ExitCode::from(EXIT_RUNTIME);
    }
    ExitCode::SUCCESS
}

fn write_table(out: &mut impl Write, r: &fuzz::Report) -> std::io::Result<()> {
    writeln!(
        out,
        "| reader | inputs | accepted | rejected | panics | slowest µs | inputs/s | most common rejects |"
    )?;
    writeln!(out, "|---|---:|---:|---:|---:|---:|---:|---|")?;
    for t in &r.targets {
        let mut kinds: Vec<_> = t.rejects_by_kind.iter().collect();
        kinds.sort_by(|a, b| b.1.cmp(a.1).then(a.0.cmp(b.0)));
        let common: Vec<String> = kinds
            .iter()
            .take(3)
            .map(|(k, n)| format!("{k} ({n})"))
            .collect();
        writeln!(
            out,
            "| {} | {} | {} | {} | {} | {:.0} | {:.0} | {} |",
            t.name,
            t.inputs,
            t.accepted,
            t.rejected,
            t.panics,
            t.slowest_us,
            t.inputs as f64 / t.seconds.max(1e-9),
            common.join(", ")
        )?;
    }
    writeln!(out, "\nseed {}, peak RSS {:.1} MB", r.seed, r.peak_rss_mb)
}
