//! `model::regular_file::create_regular`: a run's writers do not write through a symlink planted
//! where they write, nor block on a FIFO; a regular file there is truncated.

use std::path::PathBuf;

use model::regular_file::{create_regular, write_regular};

fn temp_dir(label: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "swivel-regular-file-{label}-{}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn a_symlink_is_refused_and_its_target_untouched() {
    let dir = temp_dir("link");
    let target = dir.join("target");
    std::fs::write(&target, "keep").unwrap();
    let link = dir.join("events.log");
    std::os::unix::fs::symlink(&target, &link).unwrap();
    let e = create_regular(&link).unwrap_err();
    assert_eq!(e.kind(), std::io::ErrorKind::InvalidInput);
    assert!(e.to_string().contains("symbolic link"), "{e}");
    assert!(write_regular(&link, "new").is_err());
    assert_eq!(std::fs::read_to_string(&target).unwrap(), "keep");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_fifo_is_refused_without_waiting_for_a_reader() {
    let dir = temp_dir("fifo");
    let fifo = dir.join("map.pgm");
    let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
    // SAFETY: a valid NUL-terminated path.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
    let e = create_regular(&fifo).unwrap_err();
    assert!(e.to_string().contains("FIFO"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_regular_file_is_created_or_truncated() {
    let dir = temp_dir("file");
    let path = dir.join("metrics.json");
    write_regular(&path, "a longer first text").unwrap();
    write_regular(&path, "short").unwrap();
    assert_eq!(std::fs::read_to_string(&path).unwrap(), "short");
    std::fs::remove_dir_all(&dir).ok();
}
