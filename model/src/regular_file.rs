//! Opening a file only if it is a regular one, for every reader of user-named paths.
//!
//! `publishers` compiles this same file as its own private module (`#[path]`), because
//! shared/DESIGN.md §1 keeps `model` and `publishers` free of each other; one text, two crates.

use std::fs::{self, File};
use std::io;
use std::path::Path;

/// Opens `path` for reading if it is a regular file (symlinks followed). Checked before opening,
/// so that opening a FIFO cannot block, and again on the open file, in case the path was replaced
/// in between. Anything else is an `InvalidInput` error saying what it is.
pub fn open_regular(path: &Path) -> io::Result<File> {
    fn regular(metadata: &fs::Metadata) -> io::Result<()> {
        let what = if metadata.is_file() {
            return Ok(());
        } else if metadata.is_dir() {
            "a directory"
        } else {
            "a device, FIFO or socket"
        };
        Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("not a regular file (it is {what})"),
        ))
    }
    regular(&fs::metadata(path)?)?;
    let file = File::open(path)?;
    regular(&file.metadata()?)?;
    Ok(file)
}
