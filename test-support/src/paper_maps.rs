//! The paper's two ground-truth maps (`small_house`, `cafe`), which live beside the repository in
//! `../shared/worlds/` and are not part of it: a test uses them when they are there. CI (`CI` set,
//! as `.ci/run` runs) has them, so there their absence fails the test instead of skipping it; a
//! fresh machine with only the toolchain skips.

use std::path::{Path, PathBuf};

/// The folder of the paper's maps: `../shared/worlds/` from the repository's root.
pub fn folder() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/worlds")
}

/// The map_server YAML file of the paper's map `name`, or `None` (with a note on stdout) when it
/// is absent; absent under CI, it panics.
pub fn yaml(name: &str) -> Option<PathBuf> {
    let path = folder().join(format!("{name}.yaml"));
    if path.exists() {
        return Some(path);
    }
    assert!(
        std::env::var_os("CI").is_none(),
        "{} is absent under CI",
        path.display()
    );
    println!(
        "note: {} is absent; skipping the paper's map {name}",
        path.display()
    );
    None
}
