//! `swivel report SWEEP_DIR...`: the paper's Tables II/III, the comparison with its published
//! values, the directions it claims and the entropy figures, from one or more sweep directories
//! (shards are merged; a trial found twice must agree). Writes into `--out` (default
//! `SWEEP_DIR/report`) and prints the Markdown report on stdout.

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use super::{EXIT_BAD_INPUT, EXIT_RUNTIME, say};

/// Build the paper's tables and figures from sweep directories
#[derive(clap::Args)]
pub struct Args {
    /// Sweep directories (or shards of one sweep) to merge
    #[arg(value_name = "SWEEP_DIR", required = true)]
    dirs: Vec<PathBuf>,
    /// Where to write the report; default: the first SWEEP_DIR's `report/`
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
}

pub fn run(args: &Args) -> ExitCode {
    for d in &args.dirs {
        if !d.is_dir() {
            say(&format!("swivel report: {}: not a directory", d.display()));
            return ExitCode::from(EXIT_BAD_INPUT);
        }
    }
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| args.dirs[0].join("report"));
    match eval::report::write_report(&args.dirs, &out) {
        Ok(summary) if summary.complete == 0 => {
            say(&format!(
                "swivel report: no complete trial under {} ({} incomplete)",
                args.dirs
                    .iter()
                    .map(|d| d.display().to_string())
                    .collect::<Vec<_>>()
                    .join(", "),
                summary.incomplete
            ));
            ExitCode::from(EXIT_BAD_INPUT)
        }
        Ok(summary) => {
            let _ = write!(std::io::stdout().lock(), "{}", summary.markdown);
            say(&format!(
                "swivel report: {} trials ({} incomplete left out) in {} worlds -> {}",
                summary.complete,
                summary.incomplete,
                summary.worlds.len(),
                out.join("report.md").display()
            ));
            ExitCode::SUCCESS
        }
        Err(e) => {
            say(&format!("swivel report: {e}"));
            ExitCode::from(EXIT_RUNTIME)
        }
    }
}
