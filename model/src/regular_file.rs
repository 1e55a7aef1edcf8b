//! Opening a file only if it is a regular one, for every reader of user-named paths, and
//! creating one without writing through a symlink, for every writer of a run's files.
//!
//! `publishers` compiles this same file as its own private module (`#[path]`), because
//! shared/DESIGN.md §1 keeps `model` and `publishers` free of each other; one text, two crates.

use std::fs::{self, File};
use std::io;
use std::os::unix::fs::OpenOptionsExt;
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

/// Creates `path` for writing, or truncates the regular file there, refusing what is not one: a
/// symlink at its last component is not followed (`O_NOFOLLOW`), so a link planted in a run
/// directory is not written through to wherever it points, and a FIFO is not waited on
/// (`O_NONBLOCK`, which regular files ignore). Either is an `InvalidInput` error saying what it is.
pub fn create_regular(path: impl AsRef<Path>) -> io::Result<File> {
    let file = fs::OpenOptions::new()
        .write(true)
        .create(true)
        .truncate(true)
        .custom_flags(libc::O_NOFOLLOW | libc::O_NONBLOCK)
        .open(path.as_ref())
        .map_err(|e| match e.raw_os_error() {
            Some(libc::ELOOP) => io::Error::new(
                io::ErrorKind::InvalidInput,
                "a symbolic link (not written through)",
            ),
            Some(libc::ENXIO) => io::Error::new(
                io::ErrorKind::InvalidInput,
                "not a regular file (it is a FIFO)",
            ),
            _ => e,
        })?;
    if !file.metadata()?.is_file() {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            "not a regular file",
        ));
    }
    Ok(file)
}

/// [`std::fs::write`] through [`create_regular`].
pub fn write_regular(path: impl AsRef<Path>, bytes: impl AsRef<[u8]>) -> io::Result<()> {
    use std::io::Write;
    create_regular(path)?.write_all(bytes.as_ref())
}
