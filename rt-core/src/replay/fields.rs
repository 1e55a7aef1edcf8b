//! Field-by-field bit comparison of the messages a tick publishes: the first byte two copies
//! differ in, named by its field and element, with both values. Bytes are compared, not floats,
//! so `-0.0` against `0.0` and two different NaNs are divergences too.

use std::mem::{offset_of, size_of};

use bytemuck::Pod;

use publishers::header::Header;
use publishers::msg::control::{ControlStatus, MotorCommand};
use publishers::msg::diagnostics::Diagnostics;
use publishers::msg::state::State;

/// How a field's elements are encoded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    F64,
    U64,
    U32,
}

impl Kind {
    fn size(self) -> usize {
        match self {
            Kind::F64 | Kind::U64 => 8,
            Kind::U32 => 4,
        }
    }

    fn show(self, bytes: &[u8]) -> String {
        match self {
            Kind::F64 => {
                let v = f64::from_le_bytes(bytes.try_into().expect("8 bytes"));
                format!("{v:?} (bits 0x{:016x})", v.to_bits())
            }
            Kind::U64 => u64::from_le_bytes(bytes.try_into().expect("8 bytes")).to_string(),
            Kind::U32 => u32::from_le_bytes(bytes.try_into().expect("4 bytes")).to_string(),
        }
    }
}

/// One field of a message: `count` elements of `kind` from `offset`.
#[derive(Debug, Clone, Copy)]
pub struct Field {
    pub name: &'static str,
    pub offset: usize,
    pub kind: Kind,
    pub count: usize,
}

impl Field {
    pub fn size(&self) -> usize {
        self.kind.size() * self.count
    }
}

/// Where two messages first differ.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FieldDiff {
    /// `robot_pose[2]`, `header.seq`, ...
    pub field: String,
    pub recorded: String,
    pub replayed: String,
}

/// A message whose fields are listed for comparison.
pub trait Fields: Pod {
    /// Every field, in layout order, covering every byte (checked by the tests).
    const FIELDS: &'static [Field];
}

macro_rules! field {
    ($t:ty, header.$f:ident) => {
        Field {
            name: concat!("header.", stringify!($f)),
            offset: offset_of!($t, header) + offset_of!(Header, $f),
            kind: Kind::U64,
            count: 1,
        }
    };
    ($t:ty, $f:ident: $k:ident) => {
        field!($t, $f: $k * 1)
    };
    ($t:ty, $f:ident: $k:ident * $n:expr) => {
        Field {
            name: stringify!($f),
            offset: offset_of!($t, $f),
            kind: Kind::$k,
            count: $n,
        }
    };
}

impl Fields for MotorCommand {
    const FIELDS: &'static [Field] = &[
        field!(MotorCommand, header.stamp_ns),
        field!(MotorCommand, header.seq),
        field!(MotorCommand, wheel_rates: F64 * 3),
        field!(MotorCommand, joint_rate: F64),
        field!(MotorCommand, source_stamp_ns: U64),
    ];
}

impl Fields for State {
    const FIELDS: &'static [Field] = &[
        field!(State, header.stamp_ns),
        field!(State, header.seq),
        field!(State, robot_pose: F64 * 3),
        field!(State, robot_pose_cov: F64 * 9),
        field!(State, robot_twist: F64 * 3),
        field!(State, robot_twist_cov: F64 * 9),
        field!(State, camera_angle: F64),
        field!(State, camera_angle_var: F64),
        field!(State, camera_rate: F64),
        field!(State, camera_rate_var: F64),
        field!(State, merged_pose: F64 * 3),
        field!(State, merged_pose_cov: F64 * 9),
        field!(State, merged_twist: F64 * 3),
        field!(State, merged_twist_cov: F64 * 9),
        field!(State, slam_source: U32),
        field!(State, fixes: U32),
    ];
}

impl Fields for ControlStatus {
    const FIELDS: &'static [Field] = &[
        field!(ControlStatus, header.stamp_ns),
        field!(ControlStatus, header.seq),
        field!(ControlStatus, plan_id: U64),
        field!(ControlStatus, waypoint_index: U32),
        field!(ControlStatus, state: U32),
        field!(ControlStatus, solver_iterations: U32),
        field!(ControlStatus, consecutive_failures: U32),
        field!(ControlStatus, kkt: F64),
        field!(ControlStatus, distance_to_waypoint: F64),
    ];
}

impl Fields for Diagnostics {
    const FIELDS: &'static [Field] = &[
        field!(Diagnostics, header.stamp_ns),
        field!(Diagnostics, header.seq),
        field!(Diagnostics, node: U32),
        field!(Diagnostics, reserved: U32),
        field!(Diagnostics, received: U64),
        field!(Diagnostics, rejected: U64),
        field!(Diagnostics, dropped: U64),
        field!(Diagnostics, gated: U64),
        field!(Diagnostics, deadline_misses: U64),
        field!(Diagnostics, solver_failures: U64),
        field!(Diagnostics, stale_inputs: U64),
        field!(Diagnostics, restarts: U64),
        field!(Diagnostics, safety_scaled: U64),
        field!(Diagnostics, safety_stopped: U64),
        field!(Diagnostics, command_ticks: U64),
        field!(Diagnostics, command_reversals: U64),
        field!(Diagnostics, command_variation: F64),
    ];
}

/// The first field in which `replayed` differs from `recorded`, or `None` if every bit agrees.
pub fn first_difference<T: Fields>(recorded: &T, replayed: &T) -> Option<FieldDiff> {
    let (a, b) = (bytemuck::bytes_of(recorded), bytemuck::bytes_of(replayed));
    let at = a.iter().zip(b).position(|(x, y)| x != y)?;
    let field = T::FIELDS
        .iter()
        .find(|f| (f.offset..f.offset + f.size()).contains(&at));
    Some(match field {
        Some(f) => {
            let i = (at - f.offset) / f.kind.size();
            let start = f.offset + i * f.kind.size();
            let bytes = start..start + f.kind.size();
            FieldDiff {
                field: if f.count == 1 {
                    f.name.to_owned()
                } else {
                    format!("{}[{i}]", f.name)
                },
                recorded: f.kind.show(&a[bytes.clone()]),
                replayed: f.kind.show(&b[bytes]),
            }
        }
        // Only if a table missed a field, which the tests rule out.
        None => FieldDiff {
            field: format!("byte {at}"),
            recorded: a[at].to_string(),
            replayed: b[at].to_string(),
        },
    })
}

/// Whether `T::FIELDS` covers each of `T`'s bytes exactly once, in order.
pub fn table_covers_type<T: Fields>() -> bool {
    let mut next = 0;
    for f in T::FIELDS {
        if f.offset != next {
            return false;
        }
        next += f.size();
    }
    next == size_of::<T>()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_table_covers_its_type() {
        assert!(table_covers_type::<MotorCommand>());
        assert!(table_covers_type::<State>());
        assert!(table_covers_type::<ControlStatus>());
        assert!(table_covers_type::<Diagnostics>());
    }

    #[test]
    fn the_first_differing_element_is_named_with_both_values() {
        let a: State = bytemuck::Zeroable::zeroed();
        assert_eq!(first_difference(&a, &a), None);
        let mut b = a;
        b.robot_pose_cov[4] = -0.0;
        b.merged_pose[0] = 1.0;
        let d = first_difference(&a, &b).unwrap();
        assert_eq!(d.field, "robot_pose_cov[4]");
        assert_eq!(d.recorded, "0.0 (bits 0x0000000000000000)");
        assert_eq!(d.replayed, "-0.0 (bits 0x8000000000000000)");

        let mut c: MotorCommand = bytemuck::Zeroable::zeroed();
        c.header.seq = 7;
        let d = first_difference(&bytemuck::Zeroable::zeroed(), &c).unwrap();
        assert_eq!((d.field.as_str(), d.replayed.as_str()), ("header.seq", "7"));
    }
}
