//! Route files: a user-given list of waypoints for repeatable runs (the planner's route mode).
//!
//! # Format
//!
//! A route is a TOML file (comments allowed) with these keys, and no others:
//!
//! ```toml
//! name = "apartment tour"      # required: a label for logs and diagnostics
//! world = "apartment"          # optional: the world it was drawn for (informational)
//!
//! [[waypoint]]                 # 1 to 128 of these, visited in order
//! x = 3.0                      # required, m, odometry frame (= the world frame at the start pose)
//! y = 3.6                      # required, m
//! heading_deg = 90.0           # optional: the camera's world heading here, degrees in [-360, 360];
//!                              #   default: the direction of the leg into this waypoint (the first
//!                              #   waypoint: the leg out of it; a lone waypoint: 0)
//! reach_heading = false        # optional, default false: true means the waypoint counts as reached
//!                              #   only once the camera heading is within tolerance too
//! ```
//!
//! Every problem is reported as one line, `FILE:LINE:COL: field problem`, e.g.
//! `tour.toml:9:5: waypoint[1].x must be finite, not inf`.

use std::path::Path;

use model::grid::{Cell, OccupancyGrid};
use model::world::World;
use publishers::msg::plan::{PLAN_MAX_WAYPOINTS, Plan, Waypoint};
use serde::Deserialize;
use toml::Spanned;

/// Largest |heading_deg| a route may give.
pub const MAX_HEADING_DEG: f64 = 360.0;
/// Longest step between the points of a leg checked against a world, m.
pub const LEG_SAMPLE_STEP: f64 = 0.025;

/// A position in a route file: the same 1-based line and column the configuration errors use.
pub use model::config::Location;

/// Why a route could not be loaded or does not fit its world. `Display` is one line.
#[derive(Debug, thiserror::Error)]
pub enum RouteError {
    /// The file could not be read.
    #[error("{path}: cannot read: {source}")]
    Read {
        path: String,
        source: std::io::Error,
    },
    /// Not valid TOML, or a key that the format does not know or of the wrong type.
    #[error("{at}: {message}")]
    Syntax { at: Location, message: String },
    /// A key's value (or the waypoint list) breaks a rule of the format.
    #[error("{at}: {field} {message}")]
    Invalid {
        at: Location,
        field: String,
        message: String,
    },
    /// A waypoint or leg is not clear of obstacles in the world checked against.
    #[error("{at}: {field} {message}")]
    Blocked {
        at: Location,
        field: String,
        message: String,
    },
}

impl RouteError {
    /// The file position the error points at, if it has one.
    pub fn location(&self) -> Option<&Location> {
        match self {
            Self::Read { .. } => None,
            Self::Syntax { at, .. } | Self::Invalid { at, .. } | Self::Blocked { at, .. } => {
                Some(at)
            }
        }
    }
}

/// One waypoint of a route.
#[derive(Debug, Clone, PartialEq)]
pub struct RouteWaypoint {
    /// x, y, m.
    pub position: [f64; 2],
    /// Camera world heading, rad, wrapped into (−π, π].
    pub heading: f64,
    /// Reached only when the camera heading is within tolerance too.
    pub reach_heading: bool,
    /// Where its `[[waypoint]]` table starts in the file.
    pub at: Location,
}

/// A parsed, validated route.
#[derive(Debug, Clone, PartialEq)]
pub struct Route {
    /// The route's `name` key.
    pub name: String,
    /// The route's `world` key, if given.
    pub world: Option<String>,
    /// 1 to [`PLAN_MAX_WAYPOINTS`] waypoints.
    pub waypoints: Vec<RouteWaypoint>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRoute {
    name: String,
    world: Option<String>,
    #[serde(default)]
    waypoint: Vec<Spanned<RawWaypoint>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawWaypoint {
    x: Spanned<f64>,
    y: Spanned<f64>,
    heading_deg: Option<Spanned<f64>>,
    reach_heading: Option<bool>,
}

/// 1-based line and column (characters) of byte `offset` in `text`.
fn locate(file: &str, text: &str, offset: usize) -> Location {
    let offset = offset.min(text.len());
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    Location {
        file: file.to_owned(),
        line,
        column: before[line_start..].chars().count() + 1,
    }
}

/// The serde path as written in the file: `waypoint[1].x`, without `Spanned`'s internal keys.
fn clean_path(path: &serde_path_to_error::Path) -> String {
    use serde_path_to_error::Segment;
    let mut out = String::new();
    for segment in path.iter() {
        match segment {
            Segment::Seq { index } => out.push_str(&format!("[{index}]")),
            Segment::Map { key } | Segment::Enum { variant: key } => {
                if key.starts_with("$__serde_spanned") {
                    continue;
                }
                if !out.is_empty() {
                    out.push('.');
                }
                out.push_str(key);
            }
            Segment::Unknown => {}
        }
    }
    out
}

/// Messages from the TOML parser hold line breaks and excerpts; keep the first line's message.
fn one_line(message: &str) -> String {
    let first = message.lines().next().unwrap_or("").trim();
    first.split_whitespace().collect::<Vec<_>>().join(" ")
}

impl Route {
    /// Parses route text; `file` names it in errors.
    pub fn parse(file: &str, text: &str) -> Result<Route, RouteError> {
        let de = toml::Deserializer::parse(text).map_err(|e| RouteError::Syntax {
            at: locate(file, text, e.span().map_or(0, |s| s.start)),
            message: one_line(e.message()),
        })?;
        let raw: RawRoute = serde_path_to_error::deserialize(de).map_err(|e| {
            let path = clean_path(e.path());
            let inner = e.into_inner();
            let at = locate(file, text, inner.span().map_or(0, |s| s.start));
            let message = one_line(inner.message());
            if path.is_empty() {
                RouteError::Syntax { at, message }
            } else {
                RouteError::Syntax {
                    at,
                    message: format!("{path}: {message}"),
                }
            }
        })?;

        let invalid = |offset: usize, field: String, message: String| RouteError::Invalid {
            at: locate(file, text, offset),
            field,
            message,
        };
        if raw.waypoint.is_empty() {
            return Err(invalid(
                0,
                "waypoint".into(),
                "is missing: a route needs at least one [[waypoint]]".into(),
            ));
        }
        if raw.waypoint.len() > PLAN_MAX_WAYPOINTS {
            let extra = &raw.waypoint[PLAN_MAX_WAYPOINTS];
            return Err(invalid(
                extra.span().start,
                format!("waypoint[{PLAN_MAX_WAYPOINTS}]"),
                format!(
                    "is one too many: a route holds at most {PLAN_MAX_WAYPOINTS} waypoints, this one has {}",
                    raw.waypoint.len()
                ),
            ));
        }

        let mut positions = Vec::with_capacity(raw.waypoint.len());
        for (i, w) in raw.waypoint.iter().enumerate() {
            let w = w.get_ref();
            for (key, v) in [("x", &w.x), ("y", &w.y)] {
                if !v.get_ref().is_finite() {
                    return Err(invalid(
                        v.span().start,
                        format!("waypoint[{i}].{key}"),
                        format!("must be finite, not {}", v.get_ref()),
                    ));
                }
            }
            if let Some(h) = &w.heading_deg {
                let deg = *h.get_ref();
                if !deg.is_finite() {
                    return Err(invalid(
                        h.span().start,
                        format!("waypoint[{i}].heading_deg"),
                        format!("must be finite, not {deg}"),
                    ));
                }
                if deg.abs() > MAX_HEADING_DEG {
                    return Err(invalid(
                        h.span().start,
                        format!("waypoint[{i}].heading_deg"),
                        format!("must lie in [-360, 360] degrees, not {deg}"),
                    ));
                }
            }
            positions.push([*w.x.get_ref(), *w.y.get_ref()]);
        }

        let n = positions.len();
        let leg_heading = |from: usize, to: usize| {
            let (a, b) = (positions[from], positions[to]);
            let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
            if dx == 0.0 && dy == 0.0 {
                0.0
            } else {
                dy.atan2(dx)
            }
        };
        let waypoints = raw
            .waypoint
            .iter()
            .enumerate()
            .map(|(i, w)| {
                let span = w.span();
                let w = w.get_ref();
                let heading = match &w.heading_deg {
                    Some(h) => h.get_ref().to_radians(),
                    None if i > 0 => leg_heading(i - 1, i),
                    None if n > 1 => leg_heading(0, 1),
                    None => 0.0,
                };
                RouteWaypoint {
                    position: positions[i],
                    heading: model::angle::wrap(heading),
                    reach_heading: w.reach_heading.unwrap_or(false),
                    at: locate(file, text, span.start),
                }
            })
            .collect();
        Ok(Route {
            name: raw.name,
            world: raw.world,
            waypoints,
        })
    }

    /// Reads and parses the route file at `path`.
    pub fn load(path: &Path) -> Result<Route, RouteError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| RouteError::Read {
            path: file.clone(),
            source,
        })?;
        Self::parse(&file, &text)
    }

    /// The route from waypoint `first` on (clamped to the last one) as plan `plan_id`; the header
    /// is left zero for the publisher to stamp.
    pub fn to_plan_from(&self, plan_id: u64, first: usize) -> Plan {
        let mut plan: Plan = bytemuck::Zeroable::zeroed();
        plan.plan_id = plan_id;
        let first = first.min(self.waypoints.len().saturating_sub(1));
        let rest = &self.waypoints[first..];
        for (slot, w) in plan.waypoints.iter_mut().zip(rest) {
            *slot = Waypoint {
                position: w.position,
                heading: w.heading,
                must_reach_heading: u32::from(w.reach_heading),
                reserved: 0,
            };
        }
        plan.count = rest.len().min(PLAN_MAX_WAYPOINTS) as u32;
        plan
    }

    /// The whole route as plan `plan_id`.
    pub fn to_plan(&self, plan_id: u64) -> Plan {
        self.to_plan_from(plan_id, 0)
    }

    /// Checks that every waypoint, and every straight leg between consecutive waypoints (sampled
    /// at ≤ [`LEG_SAMPLE_STEP`]), keeps `clearance` m from every occupied or unknown cell (and
    /// from the map's edge). Returns the first problem.
    pub fn check_against(&self, world: &World, clearance: f64) -> Result<(), RouteError> {
        let grid = world.grid();
        let blocked = |w: &RouteWaypoint, field: String, message: String| RouteError::Blocked {
            at: w.at.clone(),
            field,
            message,
        };
        for (i, w) in self.waypoints.iter().enumerate() {
            if let Some((cell, c)) = first_blocked(grid, w.position, clearance) {
                return Err(blocked(
                    w,
                    format!("waypoint[{i}]"),
                    format!(
                        "at ({:.3}, {:.3}) is within {clearance} m of {} cell ({:.3}, {:.3}) in world {}",
                        w.position[0],
                        w.position[1],
                        describe(cell),
                        c[0],
                        c[1],
                        world.name
                    ),
                ));
            }
        }
        for (i, pair) in self.waypoints.windows(2).enumerate() {
            let (a, b) = (pair[0].position, pair[1].position);
            let length = (b[0] - a[0]).hypot(b[1] - a[1]);
            let steps = (length / LEG_SAMPLE_STEP).ceil().max(1.0) as usize;
            for s in 0..=steps {
                let t = s as f64 / steps as f64;
                let p = [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
                if let Some((cell, c)) = first_blocked(grid, p, clearance) {
                    return Err(blocked(
                        &pair[1],
                        format!("waypoint[{}]", i + 1),
                        format!(
                            "leg from waypoint[{i}] passes ({:.3}, {:.3}), within {clearance} m of {} cell ({:.3}, {:.3}) in world {}",
                            p[0],
                            p[1],
                            describe(cell),
                            c[0],
                            c[1],
                            world.name
                        ),
                    ));
                }
            }
        }
        Ok(())
    }
}

fn describe(cell: Cell) -> &'static str {
    match cell {
        Cell::Free => "a free",
        Cell::Occupied => "an occupied",
        Cell::Unknown => "an unknown",
    }
}

/// The first non-free cell (in row-major order) whose square comes within `clearance` of `p`, with
/// its centre; cells outside the grid count as unknown.
fn first_blocked(grid: &OccupancyGrid, p: [f64; 2], clearance: f64) -> Option<(Cell, [f64; 2])> {
    let res = grid.resolution();
    let origin = grid.origin();
    let lo_x = ((p[0] - clearance - origin[0]) / res).floor() as i64;
    let hi_x = ((p[0] + clearance - origin[0]) / res).floor() as i64;
    let lo_y = ((p[1] - clearance - origin[1]) / res).floor() as i64;
    let hi_y = ((p[1] + clearance - origin[1]) / res).floor() as i64;
    let (w, h) = (grid.width() as i64, grid.height() as i64);
    for iy in lo_y..=hi_y {
        for ix in lo_x..=hi_x {
            let x0 = origin[0] + ix as f64 * res;
            let y0 = origin[1] + iy as f64 * res;
            let dx = (x0 - p[0]).max(0.0).max(p[0] - (x0 + res));
            let dy = (y0 - p[1]).max(0.0).max(p[1] - (y0 + res));
            if dx.hypot(dy) > clearance {
                continue;
            }
            let cell = if ix < 0 || iy < 0 || ix >= w || iy >= h {
                Cell::Unknown
            } else {
                grid.cells()[iy as usize * grid.width() + ix as usize]
            };
            if cell != Cell::Free {
                return Some((cell, [x0 + res / 2.0, y0 + res / 2.0]));
            }
        }
    }
    None
}
