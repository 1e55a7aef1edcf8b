//! `swivel export RUN_DIR [--out FILE] [--json]`: writes a companion MCAP (default
//! `RUN_DIR/foxglove.mcap`) that Foxglove shows without knowing swivel's message types; see
//! [`crate::foxglove`] for its channels. A damaged recording is exported up to its damage, with
//! one warning line on stderr; a directory without a recording, or whose recordings hold nothing
//! readable, is bad input (exit 2, nothing written).

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use super::{EXIT_BAD_INPUT, EXIT_RUNTIME, say};
use crate::foxglove::{self, ExportError};

/// Write a Foxglove-ready MCAP (protobuf, the Foxglove SDK's well-known schemas) of a run directory
#[derive(clap::Args)]
pub struct Args {
    /// A run directory of `swivel explore` or `swivel run`
    #[arg(value_name = "RUN_DIR")]
    dir: PathBuf,
    /// Output file; default: RUN_DIR/foxglove.mcap
    #[arg(long, value_name = "FILE")]
    out: Option<PathBuf>,
    /// Print what was written (channels, message counts, sources, warnings) as JSON on stdout
    #[arg(long)]
    json: bool,
}

pub fn run(args: &Args) -> ExitCode {
    match foxglove::export_run(&args.dir, args.out.as_deref()) {
        Ok(report) => {
            for w in &report.warnings {
                say(&format!("swivel export: warning: {w}"));
            }
            if args.json {
                let text = serde_json::to_string_pretty(&report).expect("the report serialises");
                let _ = writeln!(std::io::stdout().lock(), "{text}");
            }
            say(&format!(
                "swivel export: {} messages on {} channels -> {}",
                report.messages,
                report.channels.len(),
                report.out.display()
            ));
            ExitCode::SUCCESS
        }
        Err(e) => {
            say(&format!("swivel export: {e}"));
            ExitCode::from(exit_code(&e))
        }
    }
}

/// Bad input (no such directory, no recording) is 2, a failure to write is 1 (DESIGN §9).
fn exit_code(e: &ExportError) -> u8 {
    if e.is_bad_input() {
        EXIT_BAD_INPUT
    } else {
        EXIT_RUNTIME
    }
}
