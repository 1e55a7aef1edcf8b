//! The map_server YAML: its keys, their types and the rules on their values.
//!
//! Required, as map_server requires them: `image`, `resolution`, `origin`, `negate`,
//! `occupied_thresh`, `free_thresh`. Optional: `mode` (`trinary`, the default, `scale` or `raw`)
//! and swivel's own `start: [x, y, yaw]` and `movers`: moving obstacles (people, carts), each a
//! disc walking a looped path at constant speed,
//! `movers: [{radius: 0.25, speed: 1.0, path: [[x, y], ...]}]` (m, m/s; the path closes from its
//! last point back to its first; a single point is an obstacle standing still). Any other key is an
//! error, so a typo cannot pass as a default.

use serde::{Deserialize, Deserializer, de};

use super::error::{Location, MapError, one_line};

/// How pixel values become cells; map_server's `mode` key.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MapMode {
    /// Occupied above `occupied_thresh`, free below `free_thresh`, unknown between.
    #[default]
    Trinary,
    /// As trinary for occupied and free; map_server grades the cells between the thresholds
    /// (and transparent pixels), which a three-state grid keeps as unknown.
    Scale,
    /// The pixel value (after `negate`) is the occupancy in percent; above 100 is unknown.
    Raw,
}

/// The validated keys of a map YAML.
#[derive(Debug, Clone, PartialEq)]
pub struct MapYaml {
    /// The image path as written (relative to the YAML's directory unless absolute).
    pub image: String,
    pub resolution: f64,
    /// x and y of the lower-left corner of the lower-left cell (the yaw must be 0).
    pub origin: [f64; 2],
    pub negate: bool,
    pub occupied_thresh: f64,
    pub free_thresh: f64,
    pub mode: MapMode,
    /// `start: [x, y, yaw]`, with where it was written.
    pub start: Option<([f64; 3], Location)>,
    /// `movers`, with where the key was written (absent: none).
    pub movers: Option<(Vec<MoverSpec>, Location)>,
}

/// Largest radius of a moving obstacle, m: a person or a cart, not a room.
pub const MAX_MOVER_RADIUS: f64 = 1.0;
/// Largest speed of a moving obstacle, m/s: faster than a brisk walk is not a person or a cart.
pub const MAX_MOVER_SPEED: f64 = 3.0;

/// A moving obstacle as the YAML declares it: a disc whose centre walks `path` (closed from the
/// last point back to the first) at `speed`, starting at the first point.
#[derive(Debug, Clone, PartialEq)]
pub struct MoverSpec {
    /// Disc radius, m, in (0, [`MAX_MOVER_RADIUS`]].
    pub radius: f64,
    /// Walking speed, m/s, in (0, [`MAX_MOVER_SPEED`]].
    pub speed: f64,
    /// Waypoints, m (at least one).
    pub path: Vec<[f64; 2]>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMover {
    radius: f64,
    speed: f64,
    path: Vec<Vec<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Raw {
    image: String,
    resolution: f64,
    origin: Vec<f64>,
    #[serde(deserialize_with = "negate")]
    negate: bool,
    occupied_thresh: f64,
    free_thresh: f64,
    #[serde(default)]
    mode: MapMode,
    #[serde(default)]
    start: Option<Vec<f64>>,
    #[serde(default)]
    movers: Option<Vec<RawMover>>,
}

/// map_server reads `negate` as an integer; 0, 1, false and true are accepted.
fn negate<'de, D: Deserializer<'de>>(deserializer: D) -> Result<bool, D::Error> {
    struct Visitor;
    impl de::Visitor<'_> for Visitor {
        type Value = bool;
        fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            f.write_str("0, 1, false or true")
        }
        fn visit_bool<E: de::Error>(self, v: bool) -> Result<bool, E> {
            Ok(v)
        }
        fn visit_u64<E: de::Error>(self, v: u64) -> Result<bool, E> {
            match v {
                0 => Ok(false),
                1 => Ok(true),
                _ => Err(E::invalid_value(de::Unexpected::Unsigned(v), &self)),
            }
        }
        fn visit_i64<E: de::Error>(self, v: i64) -> Result<bool, E> {
            match u64::try_from(v) {
                Ok(u) => self.visit_u64(u),
                Err(_) => Err(E::invalid_value(de::Unexpected::Signed(v), &self)),
            }
        }
    }
    deserializer.deserialize_any(Visitor)
}

impl MapYaml {
    /// Parses and validates the YAML text of the file `name`.
    pub fn parse(name: &str, text: &str) -> Result<Self, MapError> {
        let raw: Raw = serde_norway::from_str(text).map_err(|e| yaml_error(name, &e))?;
        let at = |key: &str| Location {
            file: name.to_owned(),
            line: key_line(text, key).map(|line| (line, 1)),
        };
        let invalid = |field: &'static str, message: String| MapError::Invalid {
            at: at(field),
            field,
            message,
        };

        if !raw.resolution.is_finite() || raw.resolution <= 0.0 {
            return Err(invalid(
                "resolution",
                format!(
                    "must be finite and > 0 (m per cell), got {}",
                    raw.resolution
                ),
            ));
        }
        let [ox, oy, yaw] = three("origin", &raw.origin).map_err(|m| invalid("origin", m))?;
        if yaw != 0.0 {
            return Err(invalid(
                "origin",
                format!("yaw must be 0 (swivel does not rotate maps), got {yaw}"),
            ));
        }
        for (field, value) in [
            ("occupied_thresh", raw.occupied_thresh),
            ("free_thresh", raw.free_thresh),
        ] {
            if !(0.0..=1.0).contains(&value) {
                return Err(invalid(field, format!("must be in [0, 1], got {value}")));
            }
        }
        if raw.free_thresh >= raw.occupied_thresh {
            return Err(invalid(
                "free_thresh",
                format!(
                    "must be < occupied_thresh, got {} >= {}",
                    raw.free_thresh, raw.occupied_thresh
                ),
            ));
        }
        let start = match &raw.start {
            Some(values) => Some((
                three("start", values).map_err(|m| invalid("start", m))?,
                at("start"),
            )),
            None => None,
        };
        let movers = match &raw.movers {
            Some(list) => Some((
                list.iter()
                    .enumerate()
                    .map(|(i, m)| mover(i, m))
                    .collect::<Result<Vec<_>, _>>()
                    .map_err(|m| invalid("movers", m))?,
                at("movers"),
            )),
            None => None,
        };
        if raw.image.trim().is_empty() {
            return Err(invalid("image", "must name a PGM file, got \"\"".into()));
        }
        Ok(Self {
            image: raw.image,
            resolution: raw.resolution,
            origin: [ox, oy],
            negate: raw.negate,
            occupied_thresh: raw.occupied_thresh,
            free_thresh: raw.free_thresh,
            mode: raw.mode,
            start,
            movers,
        })
    }

    /// Where `key` is written in the file `name` (for errors found after parsing).
    pub(crate) fn locate(name: &str, text: &str, key: &str) -> Location {
        Location {
            file: name.to_owned(),
            line: key_line(text, key).map(|line| (line, 1)),
        }
    }
}

/// Exactly three finite numbers `[x, y, yaw]`.
fn three(field: &str, values: &[f64]) -> Result<[f64; 3], String> {
    let [x, y, yaw] = values else {
        return Err(format!(
            "must be [x, y, yaw], got {} value{}",
            values.len(),
            if values.len() == 1 { "" } else { "s" }
        ));
    };
    if !(x.is_finite() && y.is_finite() && yaw.is_finite()) {
        return Err(format!("must be finite, got [{x}, {y}, {yaw}] for {field}"));
    }
    Ok([*x, *y, *yaw])
}

/// Entry `index` of `movers`, checked.
fn mover(index: usize, raw: &RawMover) -> Result<MoverSpec, String> {
    let entry = format!("entry {index}:");
    if !(raw.radius.is_finite() && raw.radius > 0.0 && raw.radius <= MAX_MOVER_RADIUS) {
        return Err(format!(
            "{entry} radius must be in (0, {MAX_MOVER_RADIUS}] m, got {}",
            raw.radius
        ));
    }
    if !(raw.speed.is_finite() && raw.speed > 0.0 && raw.speed <= MAX_MOVER_SPEED) {
        return Err(format!(
            "{entry} speed must be in (0, {MAX_MOVER_SPEED}] m/s, got {}",
            raw.speed
        ));
    }
    if raw.path.is_empty() {
        return Err(format!("{entry} path must hold at least one [x, y] point"));
    }
    let path = raw
        .path
        .iter()
        .enumerate()
        .map(|(k, point)| match point.as_slice() {
            [x, y] if x.is_finite() && y.is_finite() => Ok([*x, *y]),
            [x, y] => Err(format!(
                "{entry} path point {k} must be finite, got [{x}, {y}]"
            )),
            other => Err(format!(
                "{entry} path point {k} must be [x, y], got {} value{}",
                other.len(),
                if other.len() == 1 { "" } else { "s" }
            )),
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(MoverSpec {
        radius: raw.radius,
        speed: raw.speed,
        path,
    })
}

/// The 1-based line on which a top-level `key:` is written, if it can be found.
fn key_line(text: &str, key: &str) -> Option<usize> {
    text.lines()
        .position(|line| {
            line.strip_prefix(key)
                .is_some_and(|rest| rest.trim_start().starts_with(':'))
        })
        .map(|index| index + 1)
}

fn yaml_error(name: &str, error: &serde_norway::Error) -> MapError {
    // `Raw` is this module's name for the key set; say what the user can act on instead.
    let mut message = error.to_string().replace(
        "expected struct Raw",
        "expected a mapping of map_server keys",
    );
    let line = error.location().map(|l| (l.line(), l.column()));
    if let Some((line, column)) = line {
        // The position goes in front, as in every other error; drop serde's trailing copy.
        let suffix = format!(" at line {line} column {column}");
        if let Some(stripped) = message.strip_suffix(&suffix) {
            message = stripped.to_owned();
        }
    }
    MapError::Yaml {
        at: Location {
            file: name.to_owned(),
            line,
        },
        message: one_line(&message),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = "image: m.pgm\nresolution: 0.05\norigin: [-1.0, -2, 0]\nnegate: 0\n\
                        occupied_thresh: 0.65\nfree_thresh: 0.196\n";

    fn error(text: &str) -> String {
        MapYaml::parse("m.yaml", text).unwrap_err().to_string()
    }

    #[test]
    fn a_map_server_yaml_parses() {
        let yaml = MapYaml::parse("m.yaml", GOOD).unwrap();
        assert_eq!(yaml.image, "m.pgm");
        assert_eq!(yaml.origin, [-1.0, -2.0]);
        assert!(!yaml.negate);
        assert_eq!(yaml.mode, MapMode::Trinary);
        assert_eq!(yaml.start, None);
        let yaml = MapYaml::parse(
            "m.yaml",
            &format!("{GOOD}mode: raw\nstart: [1, 2.5, -0.5]\n")
                .replace("negate: 0", "negate: true"),
        )
        .unwrap();
        assert!(yaml.negate);
        assert_eq!(yaml.mode, MapMode::Raw);
        let (start, at) = yaml.start.unwrap();
        assert_eq!(start, [1.0, 2.5, -0.5]);
        assert_eq!(at.to_string(), "m.yaml:8:1");
    }

    #[test]
    fn every_rule_names_its_key_and_line() {
        let with = |from: &str, to: &str| GOOD.replace(from, to);
        assert_eq!(
            error(&format!("{GOOD}colour: red\n")),
            "m.yaml:7:1: unknown field `colour`, expected one of `image`, `resolution`, \
             `origin`, `negate`, `occupied_thresh`, `free_thresh`, `mode`, `start`, `movers`"
        );
        assert!(error(&with("image: m.pgm\n", "")).contains("missing field `image`"));
        assert_eq!(
            error(&with("0.05", "-0.05")),
            "m.yaml:2:1: resolution must be finite and > 0 (m per cell), got -0.05"
        );
        assert!(error(&with("0.05", ".nan")).contains("resolution must be finite"));
        assert_eq!(
            error(&with("[-1.0, -2, 0]", "[-1.0, -2, 0.5]")),
            "m.yaml:3:1: origin yaw must be 0 (swivel does not rotate maps), got 0.5"
        );
        assert!(
            error(&with("[-1.0, -2, 0]", "[-1.0, .inf, 0]"))
                .starts_with("m.yaml:3:1: origin must be finite")
        );
        assert!(
            error(&with("[-1.0, -2, 0]", "[-1.0, -2]"))
                .contains("origin must be [x, y, yaw], got 2 values")
        );
        assert_eq!(
            error(&with("0.65", "1.5")),
            "m.yaml:5:1: occupied_thresh must be in [0, 1], got 1.5"
        );
        assert!(
            error(&with("0.196", "-0.1")).starts_with("m.yaml:6:1: free_thresh must be in [0, 1]")
        );
        assert_eq!(
            error(&with("0.196", "0.7")),
            "m.yaml:6:1: free_thresh must be < occupied_thresh, got 0.7 >= 0.65"
        );
        assert!(error(&with("negate: 0", "negate: 2")).starts_with("m.yaml:4:9: "));
        assert!(error(&with("negate: 0", "negate: 2")).contains("expected 0, 1, false or true"));
        assert!(error(&format!("{GOOD}mode: fuzzy\n")).contains("unknown variant `fuzzy`"));
        assert!(
            error(&format!("{GOOD}start: [1, 2]\n"))
                .starts_with("m.yaml:7:1: start must be [x, y, yaw]")
        );
        assert!(error("image: [\n").starts_with("m.yaml:"));
        assert!(error("").contains("m.yaml"));
        assert!(!error("a: b: c\n").contains('\n'));
    }

    #[test]
    fn movers_parse_and_every_rule_names_the_entry() {
        let yaml = MapYaml::parse(
            "m.yaml",
            &format!(
                "{GOOD}movers:\n  - {{radius: 0.25, speed: 1.0, path: [[1, 2], [3.5, 2]]}}\n  \
                 - radius: 0.3\n    speed: 0.5\n    path: [[0, 0]]\n"
            ),
        )
        .unwrap();
        let (movers, at) = yaml.movers.unwrap();
        assert_eq!(at.to_string(), "m.yaml:7:1");
        assert_eq!(
            movers,
            [
                MoverSpec {
                    radius: 0.25,
                    speed: 1.0,
                    path: vec![[1.0, 2.0], [3.5, 2.0]]
                },
                MoverSpec {
                    radius: 0.3,
                    speed: 0.5,
                    path: vec![[0.0, 0.0]]
                }
            ]
        );
        assert_eq!(MapYaml::parse("m.yaml", GOOD).unwrap().movers, None);
        let with = |mover: &str| error(&format!("{GOOD}movers:\n  - {mover}\n"));
        assert_eq!(
            with("{radius: 0, speed: 1, path: [[0, 0]]}"),
            "m.yaml:7:1: movers entry 0: radius must be in (0, 1] m, got 0"
        );
        assert_eq!(
            with("{radius: 0.2, speed: 30, path: [[0, 0]]}"),
            "m.yaml:7:1: movers entry 0: speed must be in (0, 3] m/s, got 30"
        );
        assert_eq!(
            with("{radius: 0.2, speed: .nan, path: [[0, 0]]}"),
            "m.yaml:7:1: movers entry 0: speed must be in (0, 3] m/s, got NaN"
        );
        assert_eq!(
            with("{radius: 0.2, speed: 1, path: []}"),
            "m.yaml:7:1: movers entry 0: path must hold at least one [x, y] point"
        );
        assert_eq!(
            with("{radius: 0.2, speed: 1, path: [[0, 0], [1, 2, 3]]}"),
            "m.yaml:7:1: movers entry 0: path point 1 must be [x, y], got 3 values"
        );
        assert_eq!(
            with("{radius: 0.2, speed: 1, path: [[0, .inf]]}"),
            "m.yaml:7:1: movers entry 0: path point 0 must be finite, got [0, inf]"
        );
        let err = with("{radius: 0.2, speed: 1, path: [[0, 0]], colour: red}");
        assert!(err.starts_with("m.yaml:8:"), "{err}");
        assert!(err.contains("unknown field `colour`"), "{err}");
        assert!(with("{radius: 0.2, path: [[0, 0]]}").contains("missing field `speed`"));
    }
}
