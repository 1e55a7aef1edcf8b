//! ROS map_server maps: reading a YAML and its PGM into an [`OccupancyGrid`], and writing one.
//!
//! Reading follows map_server: the YAML's keys ([`yaml`]), the image path relative to the YAML's
//! directory, P2 or P5 images with maxval up to 65535 ([`pgm`]), pixels to cells by `mode`,
//! `negate` and the thresholds ([`interpret`]). The origin is the lower-left corner of the
//! lower-left cell and its yaw must be 0. Every problem is a [`MapError`] that prints as one line.
//! Shipped worlds ([`parse`]) and files on disk ([`load`]) go through the same checks; only where
//! the bytes come from differs, and a file is read header first, no further than its header says.

pub mod error;
pub mod interpret;
pub mod pgm;
pub mod write;
pub mod yaml;

use std::borrow::Cow;
use std::fs;
use std::path::{Path, PathBuf};

use crate::grid::OccupancyGrid;
use crate::regular_file::open_regular;

pub use error::{Location, MapError};
pub use pgm::{Pgm, PgmError, PgmHeader, ReadError};
pub use write::{to_pgm, to_yaml};
pub use yaml::{MapMode, MapYaml};

/// A loaded map: its grid, the YAML's keys, and the names its files were read under.
#[derive(Debug, Clone, PartialEq)]
pub struct MapFile {
    pub grid: OccupancyGrid,
    pub yaml: MapYaml,
    /// The YAML as named by the caller.
    pub yaml_name: String,
    /// The image's path: the YAML's `image`, joined to the YAML's directory unless absolute.
    pub image_path: PathBuf,
}

/// Loads the map whose YAML is at `path`.
///
/// The image must be a regular file (not a device such as `/dev/zero`, a FIFO or a directory),
/// and is read header first ([`Pgm::read`]): only as many bytes as its header declares, and only
/// once that header has passed the size limit and the file's length agrees with it.
pub fn load(path: &Path) -> Result<MapFile, MapError> {
    let name = path.display().to_string();
    let text = fs::read_to_string(path).map_err(|source| MapError::Read {
        path: name.clone(),
        source,
    })?;
    build(&name, &text, |image| {
        let file = open_regular(image)?;
        let len = file.metadata()?.len();
        Pgm::read(file, len)
    })
}

/// Parses the map whose YAML, named `yaml_name` (a path: the image is found beside it), holds
/// `yaml_text`; `read_image` returns the bytes at the image's path.
pub fn parse<'a, F>(yaml_name: &str, yaml_text: &str, read_image: F) -> Result<MapFile, MapError>
where
    F: FnOnce(&Path) -> std::io::Result<Cow<'a, [u8]>>,
{
    build(yaml_name, yaml_text, |image| {
        let bytes = read_image(image)?;
        Ok(Pgm::decode(&bytes)?)
    })
}

/// [`parse`] and [`load`]: `read_image` decodes the image at the image's path.
fn build<F>(yaml_name: &str, yaml_text: &str, read_image: F) -> Result<MapFile, MapError>
where
    F: FnOnce(&Path) -> Result<Pgm, ReadError>,
{
    let yaml = MapYaml::parse(yaml_name, yaml_text)?;
    let image_path = image_path(yaml_name, &yaml.image);
    let image_name = image_path.display().to_string();
    let image = read_image(&image_path).map_err(|e| match e {
        ReadError::Io(source) => MapError::ImageRead {
            at: MapYaml::locate(yaml_name, yaml_text, "image"),
            image: image_name.clone(),
            source,
        },
        ReadError::Pgm(problem) => MapError::Image {
            image: image_name.clone(),
            problem,
        },
    })?;
    // The YAML has passed its checks and the image its size limit, so the grid is well formed.
    let grid = interpret::to_grid(&image, &yaml).map_err(|e| MapError::Image {
        image: image_name,
        problem: PgmError::Header(e.to_string()),
    })?;
    Ok(MapFile {
        grid,
        yaml,
        yaml_name: yaml_name.to_owned(),
        image_path,
    })
}

/// The image path as map_server resolves it: relative to the YAML's directory unless absolute.
fn image_path(yaml_name: &str, image: &str) -> PathBuf {
    let image = Path::new(image);
    if image.is_absolute() {
        return image.to_owned();
    }
    match Path::new(yaml_name).parent() {
        Some(dir) => dir.join(image),
        None => image.to_owned(),
    }
}
