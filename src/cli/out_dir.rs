//! The `--out` of `explore` and `run` (with `--force` and `--json`): created owner-only, and refused if it already holds a
//! run's files unless `--force` clears them ([`eval::out_dir`]; issue 18 item 6).

use std::path::{Path, PathBuf};

use super::say;

/// `--out`, `--force` and `--json`, as `explore` and `run` take them.
#[derive(clap::Args)]
pub struct OutArgs {
    /// Run directory; default runs/<run-id>. One that already holds a run's files is refused
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Clear the run's files out of an existing --out first (other files stay)
    #[arg(long, requires = "out")]
    pub force: bool,
    /// Print the outcome as one JSON object on stdout
    #[arg(long)]
    pub json: bool,
}

/// Creates `dir` if need be and makes it ready for a new run; an error is the one line to print
/// (bad input: exit 2).
pub fn ready(dir: &Path, force: bool) -> Result<(), String> {
    super::run::create_private_dir(dir)
        .map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let cleared = eval::out_dir::prepare_out_dir(dir, force).map_err(|e| e.to_string())?;
    if cleared > 0 {
        say(&format!(
            "swivel: --force: removed {cleared} files of an earlier run from {}",
            dir.display()
        ));
    }
    Ok(())
}
