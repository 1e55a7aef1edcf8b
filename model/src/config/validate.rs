//! Rule checks run after deserialisation, and the violations they report.
//!
//! A violation lists candidates: each names one key involved in the broken rule and says, from that
//! key's side, what is wrong. A single-key rule has one candidate; a cross-field rule has one per
//! key, and the loader reports the key the user set most recently (see `tree::Rank`), since that is
//! most likely the one they got wrong.

use std::fmt::Display;

use super::Section;
use super::document::KeyPath;

/// A broken rule inside one section; paths are relative to the section.
#[derive(Debug)]
pub(crate) struct Violation {
    first: (KeyPath, String),
    others: Vec<(KeyPath, String)>,
}

pub(crate) type Checked = Result<(), Violation>;

impl Violation {
    /// `field` is a dotted path (`"grid.range_min"`); `message` completes "<field> …".
    pub(crate) fn new(field: &str, message: impl Into<String>) -> Self {
        Self {
            first: (split(field), message.into()),
            others: Vec::new(),
        }
    }

    /// The same broken rule seen from another key.
    pub(crate) fn or(mut self, field: &str, message: impl Into<String>) -> Self {
        self.others.push((split(field), message.into()));
        self
    }

    /// Puts the violation's keys under table `key` (for a sub-table's own rules).
    pub(crate) fn under(mut self, key: &str) -> Self {
        for (path, _) in std::iter::once(&mut self.first).chain(&mut self.others) {
            path.insert(0, key.to_owned());
        }
        self
    }

    pub(crate) fn in_section(self, section: Section) -> ConfigViolation {
        let place = |(path, message)| (section, path, message);
        ConfigViolation {
            first: place(self.first),
            others: self.others.into_iter().map(place).collect(),
        }
    }
}

/// A key involved in a broken rule, and what is wrong from its side.
pub(crate) type Candidate = (Section, KeyPath, String);

/// A broken rule of a whole configuration; its keys may lie in different sections.
#[derive(Debug)]
pub(crate) struct ConfigViolation {
    pub first: Candidate,
    pub others: Vec<Candidate>,
}

impl ConfigViolation {
    pub(crate) fn new(section: Section, field: &str, message: impl Into<String>) -> Self {
        Self {
            first: (section, split(field), message.into()),
            others: Vec::new(),
        }
    }

    pub(crate) fn or(mut self, section: Section, field: &str, message: impl Into<String>) -> Self {
        self.others.push((section, split(field), message.into()));
        self
    }
}

/// A float as a message shows it: plainly, but in exponent form when plain digits would run long
/// (`1e300`, not 301 digits; `1e-9`, not `0.000000001`).
fn num(value: f64) -> String {
    let size = value.abs();
    if value.is_finite() && value != 0.0 && !(1e-4..1e15).contains(&size) {
        format!("{value:e}")
    } else {
        format!("{value}")
    }
}

fn split(field: &str) -> KeyPath {
    field.split('.').map(str::to_owned).collect()
}

/// NaN and infinities are never valid: every float check starts here.
pub(crate) fn finite(field: &str, value: f64) -> Checked {
    if value.is_finite() {
        Ok(())
    } else {
        Err(Violation::new(
            field,
            format!("must be finite, got {}", num(value)),
        ))
    }
}

pub(crate) fn non_negative(field: &str, value: f64) -> Checked {
    finite(field, value)?;
    if value >= 0.0 {
        Ok(())
    } else {
        Err(Violation::new(
            field,
            format!("must be >= 0, got {}", num(value)),
        ))
    }
}

pub(crate) fn positive(field: &str, value: f64) -> Checked {
    above(field, value, 0.0)
}

/// `holds(value, limit)`, else "must be <op> limit": the one comparison behind the bound checks.
fn compared(field: &str, value: f64, limit: f64, op: &str, holds: fn(f64, f64) -> bool) -> Checked {
    finite(field, value)?;
    if holds(value, limit) {
        Ok(())
    } else {
        Err(Violation::new(
            field,
            format!("must be {op} {}, got {}", num(limit), num(value)),
        ))
    }
}

/// `value < limit`, for an exclusive upper bound.
pub(crate) fn below(field: &str, value: f64, limit: f64) -> Checked {
    compared(field, value, limit, "<", |v, l| v < l)
}

/// `value > limit`, for an exclusive lower bound.
pub(crate) fn above(field: &str, value: f64, limit: f64) -> Checked {
    compared(field, value, limit, ">", |v, l| v > l)
}

/// `value >= limit`, for an inclusive lower bound.
pub(crate) fn at_least(field: &str, value: f64, limit: f64) -> Checked {
    compared(field, value, limit, ">=", |v, l| v >= l)
}

/// `value <= limit`, for an inclusive upper bound.
pub(crate) fn at_most(field: &str, value: f64, limit: f64) -> Checked {
    compared(field, value, limit, "<=", |v, l| v <= l)
}

/// Fastest rate any stream or loop may run at, Hz: beyond 10 kHz nothing on a robot publishes.
pub(crate) const MAX_RATE_HZ: f64 = 10_000.0;
/// Slowest rate, Hz: a period above 100 s is no longer a stream.
pub(crate) const MIN_RATE_HZ: f64 = 0.01;
/// Largest weight, gain or cost factor: a million times a unit error already swamps every other
/// term of any cost a robot would use.
pub(crate) const MAX_WEIGHT: f64 = 1e6;
/// Largest variance or process noise, in squared state units (a σ of 1000 m, rad, m/s …).
pub(crate) const MAX_VARIANCE: f64 = 1e6;
/// Fastest translation a ground robot is configured for, m/s.
pub(crate) const MAX_SPEED: f64 = 10.0;
/// Fastest rotation of the base or the camera joint, rad/s (about 3 turns per second).
pub(crate) const MAX_YAW_RATE: f64 = 20.0;
/// Longest distance any key may hold, m: larger than any building the robot explores.
pub(crate) const MAX_DISTANCE: f64 = 1000.0;
/// Longest duration, timeout or interval, s: one hour.
pub(crate) const MAX_DURATION: f64 = 3600.0;

/// A rate in Hz: `> 0`, and within [`MIN_RATE_HZ`, `MAX_RATE_HZ`].
pub(crate) fn rate_hz(field: &str, value: f64) -> Checked {
    positive(field, value)?;
    at_least(field, value, MIN_RATE_HZ)?;
    at_most(field, value, MAX_RATE_HZ)
}

/// `0 < value <= high`.
pub(crate) fn positive_at_most(field: &str, value: f64, high: f64) -> Checked {
    positive(field, value)?;
    at_most(field, value, high)
}

/// `0 <= value <= high`, reported as one of the two bounds.
pub(crate) fn non_negative_at_most(field: &str, value: f64, high: f64) -> Checked {
    non_negative(field, value)?;
    at_most(field, value, high)
}

/// `low <= value <= high`.
pub(crate) fn within(field: &str, value: f64, low: f64, high: f64) -> Checked {
    finite(field, value)?;
    if (low..=high).contains(&value) {
        Ok(())
    } else {
        Err(Violation::new(
            field,
            format!(
                "must be in [{}, {}], got {}",
                num(low),
                num(high),
                num(value)
            ),
        ))
    }
}

/// A probability that must leave room on both sides: `0 < value < 1`.
pub(crate) fn probability(field: &str, value: f64) -> Checked {
    finite(field, value)?;
    if value > 0.0 && value < 1.0 {
        Ok(())
    } else {
        Err(Violation::new(
            field,
            format!("must be in (0, 1), got {}", num(value)),
        ))
    }
}

/// An integer count with a lower bound.
pub(crate) fn count_at_least<T: PartialOrd + Display>(field: &str, value: T, min: T) -> Checked {
    if value >= min {
        Ok(())
    } else {
        Err(Violation::new(
            field,
            format!("must be >= {min}, got {value}"),
        ))
    }
}

/// An integer count with an upper bound.
pub(crate) fn count_at_most<T: PartialOrd + Display>(field: &str, value: T, max: T) -> Checked {
    if value <= max {
        Ok(())
    } else {
        Err(Violation::new(
            field,
            format!("must be <= {max}, got {value}"),
        ))
    }
}

/// An integer in `[low, high]`.
pub(crate) fn count_within<T: PartialOrd + Display>(
    field: &str,
    value: T,
    low: T,
    high: T,
) -> Checked {
    if value >= low && value <= high {
        Ok(())
    } else {
        Err(Violation::new(
            field,
            format!("must be in [{low}, {high}], got {value}"),
        ))
    }
}

/// `low < high` between two keys.
pub(crate) fn less_than<T: PartialOrd + Display>(
    low_field: &str,
    low: T,
    high_field: &str,
    high: T,
) -> Checked {
    if low < high {
        Ok(())
    } else {
        Err(Violation::new(
            low_field,
            format!("must be < {high_field} ({high}), got {low}"),
        )
        .or(
            high_field,
            format!("must be > {low_field} ({low}), got {high}"),
        ))
    }
}

/// `low <= high` between two keys.
pub(crate) fn not_above<T: PartialOrd + Display>(
    low_field: &str,
    low: T,
    high_field: &str,
    high: T,
) -> Checked {
    if low <= high {
        Ok(())
    } else {
        Err(Violation::new(
            low_field,
            format!("must be <= {high_field} ({high}), got {low}"),
        )
        .or(
            high_field,
            format!("must be >= {low_field} ({low}), got {high}"),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn message(checked: Checked) -> String {
        let (path, message) = checked.unwrap_err().first;
        format!("{} {message}", path.join("."))
    }

    #[test]
    fn messages_read_as_one_sentence_about_the_key() {
        assert_eq!(
            message(non_negative("q_x", -3.0)),
            "q_x must be >= 0, got -3"
        );
        assert_eq!(
            message(positive("dt", f64::NAN)),
            "dt must be finite, got NaN"
        );
        assert_eq!(
            message(probability("grid.prob_hit", 1.5)),
            "grid.prob_hit must be in (0, 1), got 1.5"
        );
        assert_eq!(
            message(less_than("range_min", 5.0, "range_max", 4.0)),
            "range_min must be < range_max (4), got 5"
        );
    }

    #[test]
    fn cross_field_rules_offer_every_key_involved() {
        let violation = not_above("hold", 4, "stop", 3).unwrap_err().under("rt");
        let fields: Vec<String> = std::iter::once(&violation.first)
            .chain(&violation.others)
            .map(|(path, _)| path.join("."))
            .collect();
        assert_eq!(fields, ["rt.hold", "rt.stop"]);
    }

    #[test]
    fn upper_bounds_name_the_limit() {
        assert_eq!(
            message(count_at_most("horizon", 1_000_000_000usize, 200)),
            "horizon must be <= 200, got 1000000000"
        );
        assert_eq!(
            message(rate_hz("rate_hz", 1e9)),
            "rate_hz must be <= 10000, got 1000000000"
        );
        assert_eq!(
            message(rate_hz("rate_hz", 1e-9)),
            "rate_hz must be >= 0.01, got 1e-9"
        );
        assert_eq!(
            message(positive_at_most("dt", 0.0, 1.0)),
            "dt must be > 0, got 0"
        );
        assert_eq!(
            message(at_most("d", 1e300, 1000.0)),
            "d must be <= 1000, got 1e300"
        );
        assert!(at_most("x", f64::NAN, 1.0).is_err());
        assert!(at_least("x", f64::INFINITY, 1.0).is_err());
    }

    #[test]
    fn infinities_are_rejected() {
        assert!(within("x", f64::INFINITY, 0.0, f64::MAX).is_err());
        assert!(non_negative("x", f64::NEG_INFINITY).is_err());
    }
}
