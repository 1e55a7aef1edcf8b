//! The command-line parser and dispatch to one module per subcommand.

mod bench;
mod check;
mod drill;
mod explore;
mod export;
mod fuzz;
mod out_dir;
mod record_topics;
mod replay;
mod report;
mod run;
mod scene;
mod sensors_from;
mod sweep;
mod view;

use std::io::Write;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Exit code for usage, configuration and input errors (DESIGN §9); clap uses it for usage errors.
const EXIT_BAD_INPUT: u8 = 2;
/// Exit code for runtime failures (DESIGN §9).
const EXIT_RUNTIME: u8 = 1;

#[derive(Parser)]
#[command(
    name = "swivel",
    version = version(),
    about = "Active visual SLAM for a ground robot with an independently rotating camera"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    Explore(explore::Args),
    Run(run::Args),
    Replay(replay::Args),
    Export(export::Args),
    Sweep(sweep::Args),
    Report(report::Args),
    Bench(bench::Args),
    Check(check::Args),
    Fuzz(fuzz::Args),
    Drill(drill::Args),
    View(view::Args),
}

/// `swivel --version`: the package version and the hash of the sources the control node was
/// built from, the one replay compares (`BuildId::sources`).
fn version() -> &'static str {
    static VERSION: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    VERSION.get_or_init(|| {
        format!(
            "{} (sources {})",
            env!("CARGO_PKG_VERSION"),
            rt_core::executive::keyframe::SOURCE_HASH
        )
    })
}

pub fn run() -> ExitCode {
    // The conventions of every binary of the tree: a bad argument is one line and exit 2.
    let cli = match publishers::process::parse_command_line::<Cli>("swivel") {
        Ok(cli) => cli,
        Err(code) => return code,
    };
    match cli.command {
        Command::Explore(args) => explore::run(&args),
        Command::Run(args) => run::run(&args),
        Command::Replay(args) => replay::run(&args),
        Command::Export(args) => export::run(&args),
        Command::Sweep(args) => sweep::run(&args),
        Command::Report(args) => report::run(&args),
        Command::Bench(args) => bench::run(&args),
        Command::Check(args) => check::run(&args),
        Command::Fuzz(args) => fuzz::run(&args),
        Command::Drill(args) => drill::run(&args),
        Command::View(args) => view::run(&args),
    }
}

/// One line on stderr. A closed stderr is not worth a panic, so the write error is dropped.
pub(crate) fn say(line: &dyn std::fmt::Display) {
    let _ = writeln!(std::io::stderr().lock(), "{line}");
}
