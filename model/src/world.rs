//! Worlds: a map (shipped by name, or a map_server YAML by path) and the robot's start pose.
//!
//! `World::load("apartment")` takes a shipped world, compiled into the binary from
//! `configs/worlds/` so that it works from any directory; anything ending in `.yaml` or `.yml` is a
//! path. Both go through [`map_io::parse`]. A world's YAML may carry swivel's `start: [x, y, yaw]`;
//! a `--start X,Y,YAW` given by the user overrides it ([`World::start_pose`]). A start pose must be
//! inside the map and in a free cell.

use std::borrow::Cow;
use std::fmt;
use std::path::Path;
use std::str::FromStr;

use crate::grid::{Cell, OccupancyGrid};
use crate::map_io::{self, Location, MapError, MapFile};

/// The default world (DESIGN §8).
pub const DEFAULT_WORLD: &str = "apartment";

/// A world compiled into the binary: its name and its files as committed in `configs/worlds/`.
struct Shipped {
    name: &'static str,
    yaml_path: &'static str,
    yaml: &'static str,
    image_path: &'static str,
    image: &'static [u8],
}

macro_rules! shipped {
    ($name:literal) => {
        Shipped {
            name: $name,
            yaml_path: concat!("configs/worlds/", $name, ".yaml"),
            yaml: include_str!(concat!("../../configs/worlds/", $name, ".yaml")),
            image_path: concat!("configs/worlds/", $name, ".pgm"),
            image: include_bytes!(concat!("../../configs/worlds/", $name, ".pgm")),
        }
    };
}

const SHIPPED: [Shipped; 2] = [shipped!("apartment"), shipped!("bistro")];

/// The names of the shipped worlds, the default first.
pub fn shipped_names() -> impl Iterator<Item = &'static str> {
    SHIPPED.iter().map(|s| s.name)
}

/// A robot pose in the world frame: x, y in m, yaw in rad.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StartPose {
    pub x: f64,
    pub y: f64,
    pub yaw: f64,
}

impl fmt::Display for StartPose {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "({:.2}, {:.2}, {:.2})", self.x, self.y, self.yaw)
    }
}

/// Why a `--start` string is not a pose.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("--start expects X,Y,YAW (m, m, rad; three finite numbers), got {given:?}")]
pub struct StartSyntaxError {
    pub given: String,
}

impl FromStr for StartPose {
    type Err = StartSyntaxError;

    /// Parses `X,Y,YAW`, e.g. `1.5,-2,0.785` (spaces around the numbers are allowed).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let bad = || StartSyntaxError {
            given: s.to_owned(),
        };
        let mut numbers = s.split(',').map(|part| part.trim().parse::<f64>());
        let mut next = || match numbers.next() {
            Some(Ok(v)) if v.is_finite() => Ok(v),
            _ => Err(bad()),
        };
        let pose = Self {
            x: next()?,
            y: next()?,
            yaw: next()?,
        };
        match numbers.next() {
            None => Ok(pose),
            Some(_) => Err(bad()),
        }
    }
}

/// Parses a `--start X,Y,YAW` argument.
pub fn parse_start(s: &str) -> Result<StartPose, StartSyntaxError> {
    s.parse()
}

/// What is wrong with a start pose in a given map.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StartProblem {
    OutsideMap,
    Occupied,
    Unknown,
}

impl StartProblem {
    /// The problem with starting at `pose` in `grid`, if any.
    pub fn of(pose: StartPose, grid: &OccupancyGrid) -> Option<Self> {
        if grid.cell_of([pose.x, pose.y]).is_none() {
            return Some(Self::OutsideMap);
        }
        match grid.cell_at([pose.x, pose.y]) {
            Cell::Free => None,
            Cell::Occupied => Some(Self::Occupied),
            Cell::Unknown => Some(Self::Unknown),
        }
    }

    fn describe(self, pose: StartPose, grid: &OccupancyGrid) -> String {
        let at = format!("({:.2}, {:.2})", pose.x, pose.y);
        match self {
            Self::OutsideMap => {
                let [ox, oy] = grid.origin();
                let [sx, sy] = grid.size_m();
                format!(
                    "{at} is outside the map, which spans x [{}, {}) and y [{}, {}) m",
                    metres(ox),
                    metres(ox + sx),
                    metres(oy),
                    metres(oy + sy)
                )
            }
            Self::Occupied => {
                format!("{at} is in an occupied cell: the start must be in free space")
            }
            Self::Unknown => format!("{at} is in an unknown cell: the start must be in free space"),
        }
    }
}

/// Why a world could not be loaded or gives no start pose. `Display` is one line.
#[derive(Debug, thiserror::Error)]
pub enum WorldError {
    #[error(transparent)]
    Map(#[from] MapError),
    #[error(
        "unknown world {name:?}: the shipped worlds are {}; a map file must end in .yaml",
        shipped_names().collect::<Vec<_>>().join(", ")
    )]
    UnknownName { name: String },
    /// The YAML's `start`, or a `--start` override, is not a free cell of the map.
    #[error("{at}: start {message}")]
    BadStart { at: String, message: String },
    #[error("{world}: the world has no start pose: pass --start X,Y,YAW")]
    NoStart { world: String },
}

/// A map to drive in, and where the robot starts unless told otherwise.
#[derive(Debug, Clone, PartialEq)]
pub struct World {
    /// The name it was loaded by: a shipped world's name or the YAML path as given.
    pub name: String,
    pub map: MapFile,
    /// The YAML's `start`, checked to be a free cell.
    pub start: Option<StartPose>,
}

/// Whether `name_or_path` is a path to a map YAML (by its extension) rather than a world's name.
pub fn is_map_path(name_or_path: &str) -> bool {
    Path::new(name_or_path)
        .extension()
        .is_some_and(|e| e == "yaml" || e == "yml")
}

impl World {
    /// A shipped world by name (`apartment`, `bistro`), or the map YAML at a path ending in
    /// `.yaml` / `.yml`.
    pub fn load(name_or_path: &str) -> Result<Self, WorldError> {
        if is_map_path(name_or_path) {
            return Self::load_path(Path::new(name_or_path));
        }
        let shipped = SHIPPED
            .iter()
            .find(|s| s.name == name_or_path)
            .ok_or_else(|| WorldError::UnknownName {
                name: name_or_path.to_owned(),
            })?;
        let map = map_io::parse(shipped.yaml_path, shipped.yaml, |path| {
            if path == Path::new(shipped.image_path) {
                Ok(Cow::Borrowed(shipped.image))
            } else {
                Err(std::io::Error::new(
                    std::io::ErrorKind::NotFound,
                    "not a file compiled into swivel",
                ))
            }
        })?;
        Self::from_map(name_or_path, map)
    }

    /// The map YAML at `path`, whatever its extension.
    pub fn load_path(path: &Path) -> Result<Self, WorldError> {
        let map = map_io::load(path)?;
        Self::from_map(&path.display().to_string(), map)
    }

    /// Whether `name` is a shipped world's name.
    pub fn is_shipped(name: &str) -> bool {
        shipped_names().any(|n| n == name)
    }

    /// The default world, `apartment`.
    pub fn default_world() -> Self {
        // Compiled in, and a test loads every shipped world.
        Self::load(DEFAULT_WORLD).expect("the shipped default world loads")
    }

    /// A world from a loaded map, checking the YAML's start pose.
    pub fn from_map(name: &str, map: MapFile) -> Result<Self, WorldError> {
        let start = match &map.yaml.start {
            Some(([x, y, yaw], at)) => {
                let pose = StartPose {
                    x: *x,
                    y: *y,
                    yaw: *yaw,
                };
                if let Some(problem) = StartProblem::of(pose, &map.grid) {
                    return Err(bad_start(at, problem.describe(pose, &map.grid)));
                }
                Some(pose)
            }
            None => None,
        };
        Ok(Self {
            name: name.to_owned(),
            map,
            start,
        })
    }

    pub fn grid(&self) -> &OccupancyGrid {
        &self.map.grid
    }

    /// The start pose: `override_start` (from `--start`) if given, else the world's `start`, else
    /// an error that says to pass `--start`. An override is checked like the YAML's start.
    pub fn start_pose(&self, override_start: Option<StartPose>) -> Result<StartPose, WorldError> {
        match override_start {
            Some(pose) => match StartProblem::of(pose, self.grid()) {
                None => Ok(pose),
                Some(problem) => Err(WorldError::BadStart {
                    at: format!("--start in {}", self.name),
                    message: problem.describe(pose, self.grid()),
                }),
            },
            None => self.start.ok_or_else(|| WorldError::NoStart {
                world: self.name.clone(),
            }),
        }
    }
}

/// A coordinate to the millimetre, without trailing zeros (`-1`, `0.6`, `-15.525`).
fn metres(v: f64) -> String {
    let text = format!("{v:.3}");
    let text = text.trim_end_matches('0').trim_end_matches('.');
    if text == "-0" {
        "0".to_owned()
    } else {
        text.to_owned()
    }
}

fn bad_start(at: &Location, message: String) -> WorldError {
    WorldError::BadStart {
        at: at.to_string(),
        message,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn start_strings_parse() {
        let pose = parse_start("1.5,-2, 0.785").unwrap();
        assert_eq!(
            pose,
            StartPose {
                x: 1.5,
                y: -2.0,
                yaw: 0.785
            }
        );
        assert_eq!(pose.to_string(), "(1.50, -2.00, 0.79)");
        for bad in [
            "", "1,2", "1,2,3,4", "1,,3", "a,2,3", "1,2,nan", "1,inf,0", "1;2;3",
        ] {
            let err = parse_start(bad).unwrap_err();
            assert_eq!(err.given, bad);
            assert!(
                err.to_string().starts_with("--start expects X,Y,YAW"),
                "{err}"
            );
        }
    }

    #[test]
    fn names_and_paths() {
        assert!(is_map_path("worlds/cafe.yaml"));
        assert!(is_map_path("x.yml"));
        assert!(!is_map_path("apartment"));
        assert!(!is_map_path("nmpc.toml"));
        assert_eq!(shipped_names().collect::<Vec<_>>(), ["apartment", "bistro"]);
        let err = World::load("castle").unwrap_err().to_string();
        assert_eq!(
            err,
            "unknown world \"castle\": the shipped worlds are apartment, bistro; a map file must \
             end in .yaml"
        );
        let err = World::load("/nonexistent/swivel/w.yaml")
            .unwrap_err()
            .to_string();
        assert!(
            err.starts_with("/nonexistent/swivel/w.yaml: cannot read: "),
            "{err}"
        );
    }

    #[test]
    fn the_default_world_has_a_free_start_and_overrides_are_checked() {
        let world = World::default_world();
        assert_eq!(world.name, "apartment");
        assert_eq!(world.map.yaml_name, "configs/worlds/apartment.yaml");
        let start = world.start_pose(None).unwrap();
        assert_eq!(world.start, Some(start));
        assert_eq!(world.grid().cell_at([start.x, start.y]), Cell::Free);
        let pose = |x, y| StartPose { x, y, yaw: 0.0 };
        assert_eq!(
            world.start_pose(Some(pose(3.0, 4.0))).unwrap(),
            pose(3.0, 4.0)
        );
        let err = world
            .start_pose(Some(pose(0.1, 0.1)))
            .unwrap_err()
            .to_string();
        assert_eq!(
            err,
            "--start in apartment: start (0.10, 0.10) is in an occupied cell: the start must be \
             in free space"
        );
        let err = world
            .start_pose(Some(pose(-0.3, 1.0)))
            .unwrap_err()
            .to_string();
        assert!(err.contains("is in an unknown cell"), "{err}");
        let err = world
            .start_pose(Some(pose(100.0, 1.0)))
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("(100.00, 1.00) is outside the map, which spans x [-0.5, 17) and y"),
            "{err}"
        );
        let mut without = world.clone();
        without.start = None;
        assert_eq!(
            without.start_pose(None).unwrap_err().to_string(),
            "apartment: the world has no start pose: pass --start X,Y,YAW"
        );
    }
}
