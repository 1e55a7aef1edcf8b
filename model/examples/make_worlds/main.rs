//! Writes swivel's shipped worlds (`configs/worlds/*.yaml` + `*.pgm`) from their floor plans.
//!
//! `cargo run -p model --example make_worlds [-- OUT_DIR]`: the output is deterministic, and a test
//! (`model/tests/shipped_worlds.rs`) checks that the committed files are exactly what this writes.

mod plans;

use std::path::PathBuf;
use std::process::ExitCode;

use model::grid::Cell;

fn main() -> ExitCode {
    let out = std::env::args_os()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../configs/worlds"));
    if let Err(e) = std::fs::create_dir_all(&out) {
        eprintln!("{}: cannot create: {e}", out.display());
        return ExitCode::FAILURE;
    }
    for plan in plans::shipped() {
        let [x, y, _] = plan.start;
        let spots = plan.places.iter().copied().chain([("start", [x, y])]);
        for (place, point) in spots {
            if plan.grid.cell_at(point) != Cell::Free {
                eprintln!("{}: {place} {point:?} is not in free space", plan.name);
                return ExitCode::FAILURE;
            }
        }
        let (yaml, pgm) = plan.files();
        for (file, bytes) in [
            (format!("{}.yaml", plan.name), yaml.as_bytes()),
            (format!("{}.pgm", plan.name), &pgm[..]),
        ] {
            let path = out.join(file);
            if let Err(e) = std::fs::write(&path, bytes) {
                eprintln!("{}: cannot write: {e}", path.display());
                return ExitCode::FAILURE;
            }
        }
        let counts = plan.grid.counts();
        let [free, occupied, unknown] = plan.grid.areas_m2();
        eprintln!(
            "{}: {}×{} cells, free {free:.1} m² ({} cells), occupied {occupied:.1} m², unknown {unknown:.1} m²",
            plan.name,
            plan.grid.width(),
            plan.grid.height(),
            counts.free
        );
    }
    ExitCode::SUCCESS
}
