//! The `swivel` command line (DESIGN §8): one subcommand per module in `cli/`.
//!
//! swivel is active visual SLAM for a ground robot whose RGB-D camera turns on its own joint.

mod cli;
mod consistency;
mod drill;
mod evaluation;
mod foxglove;
mod fuzz;
mod lockstep;
mod supervisor;

use std::process::ExitCode;

fn main() -> ExitCode {
    publishers::process::create_files_owner_only();
    cli::run()
}
