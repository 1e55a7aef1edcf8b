//! Build script: a hash of the sources that decide the control node's bits, so that a replay can
//! tell a recording made by other code (issue 18 item 9: package version, target and profile alone
//! never change when the code does).
//!
//! The hash covers every file under `rt-core/src`, `model/src` and `publishers/src` (paths and
//! contents, in sorted order) and the workspace's `Cargo.lock` (the dependencies' versions, e.g.
//! clarabel's). It is FNV-1a 64, written here because a build script should not pull a crate for
//! twenty lines, and it needs only to tell sources apart, not to resist an attacker.

use std::path::{Path, PathBuf};

const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
const FNV_PRIME: u64 = 0x0000_0100_0000_01b3;

fn fnv(mut hash: u64, bytes: &[u8]) -> u64 {
    for &b in bytes {
        hash ^= u64::from(b);
        hash = hash.wrapping_mul(FNV_PRIME);
    }
    hash
}

/// Every regular file under `dir`, recursively.
fn files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries.flatten() {
        let path = entry.path();
        match entry.file_type() {
            Ok(t) if t.is_dir() => files(&path, out),
            Ok(t) if t.is_file() => out.push(path),
            _ => {}
        }
    }
}

fn main() {
    let crate_dir = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").expect("cargo sets it"));
    let root = crate_dir
        .parent()
        .expect("rt-core lives in the workspace")
        .to_path_buf();
    let mut all = Vec::new();
    for dir in ["rt-core/src", "model/src", "publishers/src"] {
        let dir = root.join(dir);
        println!("cargo:rerun-if-changed={}", dir.display());
        files(&dir, &mut all);
    }
    let lock = root.join("Cargo.lock");
    println!("cargo:rerun-if-changed={}", lock.display());
    all.push(lock);
    all.sort();
    let mut hash = FNV_OFFSET;
    for path in &all {
        let relative = path.strip_prefix(&root).unwrap_or(path);
        hash = fnv(hash, relative.to_string_lossy().as_bytes());
        hash = fnv(hash, &[0]);
        if let Ok(bytes) = std::fs::read(path) {
            hash = fnv(hash, &bytes);
        }
        hash = fnv(hash, &[0]);
    }
    println!("cargo:rustc-env=SWIVEL_SOURCE_HASH={hash:016x}");
}
