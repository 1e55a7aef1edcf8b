//! Worlds: a map (shipped by name, or a map_server YAML by path) and the robot's start pose.
//!
//! `World::load("apartment")` takes a shipped world, compiled into the binary from
//! `configs/worlds/` so that it works from any directory; anything ending in `.yaml` or `.yml` is a
//! path. A shipped world goes through [`map_io::parse`]; a path through [`map_io::load`], which
//! checks the image's header (a regular file, its declared size within limits) before reading
//! only what it declares. A world's YAML may carry swivel's `start: [x, y, yaw]`;
//! a `--start X,Y,YAW` given by the user overrides it ([`World::start_pose`]). A start pose must be
//! inside the map and in a free cell.
//!
//! A world may also declare moving obstacles (`movers`, see [`map_io::yaml`]): discs that walk
//! looped paths. Each disc must stay clear of every occupied and unknown cell along its whole loop
//! ([`swept_disc_contact`]), so that a person never walks through a wall. A shipped *variant* is a
//! YAML that reuses a shipped world's image (`bistro_people`: the bistro with people walking in it).

use std::borrow::Cow;
use std::fmt;
use std::path::Path;
use std::str::FromStr;

use crate::grid::{Cell, OccupancyGrid};
use crate::map_io::yaml::MoverSpec;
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

/// A shipped world's YAML over another shipped world's image.
macro_rules! variant {
    ($name:literal, $base:literal) => {
        Shipped {
            name: $name,
            yaml_path: concat!("configs/worlds/", $name, ".yaml"),
            yaml: include_str!(concat!("../../configs/worlds/", $name, ".yaml")),
            image_path: concat!("configs/worlds/", $base, ".pgm"),
            image: include_bytes!(concat!("../../configs/worlds/", $base, ".pgm")),
        }
    };
}

const SHIPPED: [Shipped; 2] = [shipped!("apartment"), shipped!("bistro")];

/// Shipped variants: YAMLs that reuse a shipped world's image and add to it (moving obstacles).
const VARIANTS: [Shipped; 1] = [variant!("bistro_people", "bistro")];

/// The names of the shipped worlds with their own floor plan, the default first. Variants that
/// reuse one of them are [`shipped_variant_names`].
pub fn shipped_names() -> impl Iterator<Item = &'static str> {
    SHIPPED.iter().map(|s| s.name)
}

/// The names of the shipped variants (`bistro_people`), which load by name like the worlds.
pub fn shipped_variant_names() -> impl Iterator<Item = &'static str> {
    VARIANTS.iter().map(|s| s.name)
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
        shipped_names().chain(shipped_variant_names()).collect::<Vec<_>>().join(", ")
    )]
    UnknownName { name: String },
    /// The YAML's `start`, or a `--start` override, is not a free cell of the map.
    #[error("{at}: start {message}")]
    BadStart { at: String, message: String },
    #[error("{world}: the world has no start pose: pass --start X,Y,YAW")]
    NoStart { world: String },
    /// A moving obstacle's loop touches an occupied or unknown cell.
    #[error("{at}: movers {message}")]
    BadMover { at: String, message: String },
}

/// A map to drive in, and where the robot starts unless told otherwise.
#[derive(Debug, Clone, PartialEq)]
pub struct World {
    /// The name it was loaded by: a shipped world's name or the YAML path as given.
    pub name: String,
    pub map: MapFile,
    /// The YAML's `start`, checked to be a free cell.
    pub start: Option<StartPose>,
    /// The YAML's `movers`, each checked to stay clear of occupied and unknown cells (empty: none).
    pub movers: Vec<MoverSpec>,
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
            .chain(&VARIANTS)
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

    /// Whether `name` is a shipped world's or variant's name.
    pub fn is_shipped(name: &str) -> bool {
        shipped_names()
            .chain(shipped_variant_names())
            .any(|n| n == name)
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
        let movers = match &map.yaml.movers {
            Some((movers, at)) => {
                for (index, mover) in movers.iter().enumerate() {
                    check_mover(&map.grid, index, mover).map_err(|message| {
                        WorldError::BadMover {
                            at: at.to_string(),
                            message,
                        }
                    })?;
                }
                movers.clone()
            }
            None => Vec::new(),
        };
        Ok(Self {
            name: name.to_owned(),
            map,
            start,
            movers,
        })
    }

    pub fn grid(&self) -> &OccupancyGrid {
        &self.map.grid
    }

    /// The start pose: `override_start` (from `--start`) if given, else the world's `start`, else
    /// an error that says to pass `--start`. An override is checked like the YAML's start.
    /// Whether a robot disc of `radius` (m) fits at `pose`: the simulator's collision rule
    /// ([`swept_disc_contact`]) at rest. `check`, `explore`, `run` and `sweep` all refuse a start
    /// it fails with this one error (bad input), before the simulator would.
    pub fn check_start_disc(&self, pose: StartPose, radius: f64) -> Result<(), WorldError> {
        match swept_disc_contact(self.grid(), [pose.x, pose.y], [pose.x, pose.y], radius) {
            None => Ok(()),
            Some(cell) => Err(WorldError::BadStart {
                at: format!("start {pose} in {}", self.name),
                message: format!(
                    "the robot's {radius} m disc overlaps the blocked cell at ({:.3}, {:.3})",
                    cell[0], cell[1]
                ),
            }),
        }
    }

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

/// Why mover `index` cannot walk its loop in `grid`, if it cannot.
fn check_mover(grid: &OccupancyGrid, index: usize, mover: &MoverSpec) -> Result<(), String> {
    let n = mover.path.len();
    for k in 0..n {
        let (from, to) = (mover.path[k], mover.path[(k + 1) % n]);
        if let Some(cell) = swept_disc_contact(grid, from, to, mover.radius) {
            let what = if n == 1 {
                format!("standing at ({:.2}, {:.2})", from[0], from[1])
            } else {
                format!(
                    "on path segment {k} ({:.2}, {:.2}) → ({:.2}, {:.2})",
                    from[0], from[1], to[0], to[1]
                )
            };
            let kind = match grid.cell_at(cell) {
                Cell::Occupied => "an occupied",
                _ => "an unknown",
            };
            return Err(format!(
                "entry {index}: its {} m disc {what} touches {kind} cell at ({:.3}, {:.3}); a \
                 mover must stay clear of walls",
                mover.radius, cell[0], cell[1]
            ));
        }
    }
    Ok(())
}

/// Whether a cell stops a disc: occupied, unknown, or outside the map (which is unknown).
fn blocks_disc(cell: Cell) -> bool {
    cell != Cell::Free
}

/// The centre of a cell that blocks a disc of `radius` (m) whose centre moves straight from `from`
/// to `to`, if there is one: occupied, unknown and outside cells block, and a cell blocks when it
/// comes closer to the centre's path than `radius` (touching at exactly `radius` is allowed). An
/// end point that is not in a free cell is itself the contact.
///
/// The simulator's collision rule and the check of movers' paths; its cost is one distance test
/// per cell of the path's bounding box grown by `radius`.
pub fn swept_disc_contact(
    grid: &OccupancyGrid,
    from: [f64; 2],
    to: [f64; 2],
    radius: f64,
) -> Option<[f64; 2]> {
    for end in [from, to] {
        if let Some(index) = grid.cell_of(end) {
            if grid.get(index) != Some(Cell::Free) {
                return Some(grid.cell_center(index));
            }
        } else {
            return Some(end);
        }
    }
    // Both ends lie in the grid, which is convex, so beyond the ring of cells just outside it no
    // cell can be closer than the ring.
    let res = grid.resolution();
    let [ox, oy] = grid.origin();
    let (w, h) = (grid.width() as i64, grid.height() as i64);
    let index = |v: f64, o: f64, n: i64| (((v - o) / res).floor() as i64).clamp(-1, n);
    let (x0, x1) = (
        index(from[0].min(to[0]) - radius, ox, w),
        index(from[0].max(to[0]) + radius, ox, w),
    );
    let (y0, y1) = (
        index(from[1].min(to[1]) - radius, oy, h),
        index(from[1].max(to[1]) + radius, oy, h),
    );
    let r2 = radius * radius;
    for cy in y0..=y1 {
        for cx in x0..=x1 {
            if !blocks_disc(grid.get_signed(cx, cy)) {
                continue;
            }
            let lo = [ox + cx as f64 * res, oy + cy as f64 * res];
            let hi = [lo[0] + res, lo[1] + res];
            if segment_box_distance2(from, to, lo, hi) < r2 {
                return Some([lo[0] + 0.5 * res, lo[1] + 0.5 * res]);
            }
        }
    }
    None
}

/// Squared distance between the segment `a`–`b` and the closed box `lo`–`hi`.
fn segment_box_distance2(a: [f64; 2], b: [f64; 2], lo: [f64; 2], hi: [f64; 2]) -> f64 {
    if segment_meets_box(a, b, lo, hi) {
        return 0.0;
    }
    // Apart, the closest pair has an end of the segment or a corner of the box in it.
    let corners = [lo, [hi[0], lo[1]], hi, [lo[0], hi[1]]];
    corners
        .iter()
        .map(|&c| point_segment_distance2(c, a, b))
        .fold(
            point_box_distance2(a, lo, hi).min(point_box_distance2(b, lo, hi)),
            f64::min,
        )
}

fn point_box_distance2(p: [f64; 2], lo: [f64; 2], hi: [f64; 2]) -> f64 {
    let dx = (lo[0] - p[0]).max(p[0] - hi[0]).max(0.0);
    let dy = (lo[1] - p[1]).max(p[1] - hi[1]).max(0.0);
    dx * dx + dy * dy
}

fn point_segment_distance2(q: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let ab = [b[0] - a[0], b[1] - a[1]];
    let aq = [q[0] - a[0], q[1] - a[1]];
    let len2 = ab[0] * ab[0] + ab[1] * ab[1];
    let t = if len2 > 0.0 {
        ((aq[0] * ab[0] + aq[1] * ab[1]) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let d = [aq[0] - t * ab[0], aq[1] - t * ab[1]];
    d[0] * d[0] + d[1] * d[1]
}

/// Whether the segment `a`–`b` has a point in the closed box (slab clipping).
fn segment_meets_box(a: [f64; 2], b: [f64; 2], lo: [f64; 2], hi: [f64; 2]) -> bool {
    let (mut t0, mut t1) = (0.0_f64, 1.0_f64);
    for axis in 0..2 {
        let d = b[axis] - a[axis];
        if d == 0.0 {
            if a[axis] < lo[axis] || a[axis] > hi[axis] {
                return false;
            }
        } else {
            let (u, v) = ((lo[axis] - a[axis]) / d, (hi[axis] - a[axis]) / d);
            t0 = t0.max(u.min(v));
            t1 = t1.min(u.max(v));
            if t0 > t1 {
                return false;
            }
        }
    }
    true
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
        assert_eq!(
            shipped_variant_names().collect::<Vec<_>>(),
            ["bistro_people"]
        );
        assert!(World::is_shipped("bistro_people") && World::is_shipped("bistro"));
        let err = World::load("castle").unwrap_err().to_string();
        assert_eq!(
            err,
            "unknown world \"castle\": the shipped worlds are apartment, bistro, bistro_people; a \
             map file must end in .yaml"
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

    #[test]
    fn the_people_variant_loads_by_name_with_its_movers() {
        let world = World::load("bistro_people").unwrap();
        let bistro = World::load("bistro").unwrap();
        assert_eq!(world.grid(), bistro.grid());
        assert_eq!(world.start, bistro.start);
        assert!(bistro.movers.is_empty());
        assert_eq!(world.movers.len(), 3);
        assert_eq!(world.movers[1].path, [[3.0, 8.4], [11.5, 8.4]]);
        assert_eq!(world.movers[2].radius, 0.3);
    }

    #[test]
    fn a_mover_walking_into_a_wall_is_rejected_at_load() {
        let shipped = &VARIANTS[0];
        let parse = |yaml: &str| {
            let map = map_io::parse(shipped.yaml_path, yaml, |_| {
                Ok(Cow::Borrowed(shipped.image))
            })
            .unwrap();
            World::from_map("w", map)
        };
        // The bar counter spans x 3.0–10.0, y 9.6–10.3: a path across it goes through it.
        let through = shipped
            .yaml
            .replace("[[3.0, 8.4], [11.5, 8.4]]", "[[5.0, 8.4], [5.0, 11.5]]");
        let err = parse(&through).unwrap_err().to_string();
        assert_eq!(
            err,
            "configs/worlds/bistro_people.yaml:12:1: movers entry 1: its 0.25 m disc on path \
             segment 0 (5.00, 8.40) → (5.00, 11.50) touches an occupied cell at (4.875, 8.975); \
             a mover must stay clear of walls"
        );
        // Grazing: the disc may not overlap the counter even where the centre line stays free.
        let grazing = shipped
            .yaml
            .replace("[[3.0, 8.4], [11.5, 8.4]]", "[[3.0, 9.4], [11.5, 9.4]]");
        assert!(
            parse(&grazing)
                .unwrap_err()
                .to_string()
                .contains("entry 1:")
        );
        let standing = shipped
            .yaml
            .replace("[[3.0, 8.4], [11.5, 8.4]]", "[[-3.0, 8.4]]");
        let err = parse(&standing).unwrap_err().to_string();
        assert!(
            err.contains(
                "entry 1: its 0.25 m disc standing at (-3.00, 8.40) touches an unknown cell"
            ),
            "{err}"
        );
        assert!(parse(shipped.yaml).is_ok());
    }

    #[test]
    fn a_swept_disc_touches_only_cells_closer_than_its_radius() {
        // A room of 0.125 m cells (exact in binary): free inside [0.125, 1.125]², occupied ring.
        let mut grid = OccupancyGrid::new(10, 10, 0.125, [0.0, 0.0], Cell::Occupied).unwrap();
        for y in 1..9 {
            for x in 1..9 {
                grid.set(crate::grid::CellIndex::new(x, y), Cell::Free);
            }
        }
        // Centre 0.25 from the wall face at x = 0.125: a 0.25 disc touches it, which is allowed.
        assert_eq!(
            swept_disc_contact(&grid, [0.375, 0.5], [0.375, 0.5], 0.25),
            None
        );
        assert!(swept_disc_contact(&grid, [0.375, 0.5], [0.375, 0.5], 0.2500001).is_some());
        // Sweeping towards the wall finds it; sweeping along it does not.
        let hit = swept_disc_contact(&grid, [0.625, 0.5], [0.3, 0.5], 0.25).unwrap();
        assert_eq!(hit[0], 0.0625, "{hit:?}");
        assert_eq!(
            swept_disc_contact(&grid, [0.375, 0.4], [0.375, 0.8], 0.25),
            None
        );
        // An end outside the map or in an occupied cell is the contact.
        assert!(swept_disc_contact(&grid, [0.5, 0.5], [-0.5, 0.5], 0.01).is_some());
        assert!(swept_disc_contact(&grid, [0.05, 0.5], [0.5, 0.5], 0.01).is_some());
        // A one-cell pillar at [0.625, 0.75]²: off its corner, the corner is what comes closest.
        grid.set(crate::grid::CellIndex::new(5, 5), Cell::Occupied);
        let d = 0.2 / 2f64.sqrt();
        let off_corner = [0.75 + d, 0.75 + d];
        assert_eq!(
            swept_disc_contact(&grid, off_corner, off_corner, 0.199),
            None
        );
        assert!(swept_disc_contact(&grid, off_corner, off_corner, 0.201).is_some());
        // A long segment crossing the pillar is caught even with a tiny disc.
        assert!(swept_disc_contact(&grid, [0.2, 0.7], [1.0, 0.7], 1e-6).is_some());
    }
}
