//! Writing the mapped grid as a map_server map (`map.pgm` + `map.yaml`) through `model::map_io`,
//! so the run directory's map opens in the same tools as the shipped worlds.

use std::path::Path;

use model::grid::OccupancyGrid;
use model::map_io::{to_pgm, to_yaml};

use super::error::MappingError;

/// Writes `dir/map.pgm` and `dir/map.yaml` (the YAML names the image relatively, so the pair can
/// be moved together). `comment` goes into both files.
pub fn write_map(grid: &OccupancyGrid, dir: &Path, comment: &str) -> Result<(), MappingError> {
    let write = |name: &str, bytes: &[u8]| {
        let path = dir.join(name);
        model::regular_file::write_regular(&path, bytes).map_err(|source| MappingError::Write {
            path: path.display().to_string(),
            source,
        })
    };
    write("map.pgm", &to_pgm(grid, comment))?;
    write(
        "map.yaml",
        to_yaml(grid, "map.pgm", None, &[comment]).as_bytes(),
    )
}
