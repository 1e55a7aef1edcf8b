//! `swivel check PATH...`: validate configuration files without running anything.

use std::path::PathBuf;
use std::process::ExitCode;

use model::config::{Config, ConfigSources};

use super::{EXIT_BAD_INPUT, say};

/// Validate configuration files
///
/// A section file (robot.toml, sensors.toml, estimation.toml, nmpc.toml, planner.toml, rt.toml)
/// replaces that section of the compiled-in defaults; a scenario file (with a `name` key, or in a
/// scenarios/ directory) is applied over them. Prints `ok PATH` per valid file on stderr; the first
/// invalid one is reported as `FILE:LINE:COLUMN: FIELD PROBLEM` and exits with status 2.
#[derive(clap::Args)]
pub struct Args {
    /// Files to validate, in order; the first invalid one stops the check.
    #[arg(required = true, value_name = "PATH")]
    paths: Vec<PathBuf>,
}

/// Prints `ok <path>` per valid file on stderr; the first error is printed as one line and
/// exits with status 2.
pub fn run(args: &Args) -> ExitCode {
    for path in &args.paths {
        let checked = ConfigSources::for_file(path).and_then(|sources| Config::load(&sources));
        match checked {
            Ok(_) => say(&format_args!("ok {}", path.display())),
            Err(error) => {
                say(&error);
                return ExitCode::from(EXIT_BAD_INPUT);
            }
        }
    }
    ExitCode::SUCCESS
}
