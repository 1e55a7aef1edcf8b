//! The ground truth a run's metrics need, as `truth.csv`: the true pose, the cumulative path
//! length and rotations, and the collision count, every 100 ms (DESIGN §7 leaves the file's
//! content to us; `ground_truth.tum` keeps the full-rate camera trajectory for ATE and evo).
//!
//! [`TruthTrack`] is fed **every** ground-truth sample (100 Hz) and accumulates from all of them,
//! so the decimated rows lose nothing: the path length and the yaw travel are sums over 10 ms
//! steps, the wheel and joint totals are the simulator's own 1 kHz integrals. Rows are kept at
//! the first sample, then at least `row_interval_s` apart, and always at the last sample.

use std::io::{BufRead, Write};

use model::angle::wrap;
use serde::{Deserialize, Serialize};

use crate::csv_table::Table;

/// One ground-truth sample as the simulator reports it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TruthSample {
    pub time_s: f64,
    /// Base x, y (m), yaw θ (rad).
    pub pose: [f64; 3],
    /// Camera joint angle relative to the base, rad.
    pub camera_angle: f64,
    /// Cumulative |rotation| of each wheel, rad.
    pub wheel_rotation: [f64; 3],
    /// Cumulative |rotation| of the camera joint, rad.
    pub joint_rotation: f64,
    pub collisions: u64,
}

/// One row of `truth.csv`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TruthRow {
    pub time_s: f64,
    pub x: f64,
    pub y: f64,
    pub yaw: f64,
    pub camera_angle: f64,
    /// Planar path length since the first sample, m.
    pub path_length_m: f64,
    /// Σ|Δθ| of the base since the first sample, rad.
    pub robot_rotation_rad: f64,
    /// Σ|Δψ| of the camera's world heading θ + γ, rad.
    pub camera_heading_rotation_rad: f64,
    /// The simulator's cumulative |joint rotation|, rad.
    pub joint_rotation_rad: f64,
    /// The simulator's cumulative |rotation| per wheel, rad.
    pub wheel_rotation_rad: [f64; 3],
    pub collisions: u64,
}

/// Accumulates ground-truth samples into decimated [`TruthRow`]s.
#[derive(Debug, Clone)]
pub struct TruthTrack {
    row_interval_s: f64,
    rows: Vec<TruthRow>,
    /// The running row at the last sample (not yet kept unless it is in `rows`).
    current: Option<TruthRow>,
    current_kept: bool,
}

/// The default row spacing of `truth.csv`, s.
pub const DEFAULT_ROW_INTERVAL_S: f64 = 0.1;

impl TruthTrack {
    pub fn new(row_interval_s: f64) -> Self {
        Self {
            row_interval_s,
            rows: Vec::new(),
            current: None,
            current_kept: false,
        }
    }

    /// Takes the next sample (in time order).
    pub fn push(&mut self, s: &TruthSample) {
        let [x, y, yaw] = s.pose;
        let row = match self.current {
            None => TruthRow {
                time_s: s.time_s,
                x,
                y,
                yaw,
                camera_angle: s.camera_angle,
                path_length_m: 0.0,
                robot_rotation_rad: 0.0,
                camera_heading_rotation_rad: 0.0,
                joint_rotation_rad: s.joint_rotation,
                wheel_rotation_rad: s.wheel_rotation,
                collisions: s.collisions,
            },
            Some(p) => TruthRow {
                time_s: s.time_s,
                x,
                y,
                yaw,
                camera_angle: s.camera_angle,
                path_length_m: p.path_length_m + (x - p.x).hypot(y - p.y),
                robot_rotation_rad: p.robot_rotation_rad + wrap(yaw - p.yaw).abs(),
                camera_heading_rotation_rad: p.camera_heading_rotation_rad
                    + wrap((yaw + s.camera_angle) - (p.yaw + p.camera_angle)).abs(),
                joint_rotation_rad: s.joint_rotation,
                wheel_rotation_rad: s.wheel_rotation,
                collisions: s.collisions,
            },
        };
        let due = self
            .rows
            .last()
            .is_none_or(|last| row.time_s - last.time_s >= self.row_interval_s - 1e-9);
        if due {
            self.rows.push(row);
        }
        self.current = Some(row);
        self.current_kept = due;
    }

    /// The rows, the last sample's included.
    pub fn finish(mut self) -> Vec<TruthRow> {
        if let (Some(row), false) = (self.current, self.current_kept) {
            self.rows.push(row);
        }
        self.rows
    }
}

/// The header of `truth.csv`.
pub const TRUTH_HEADER: &str = "time_s,x,y,yaw,camera_angle,path_length_m,robot_rotation_rad,\
camera_heading_rotation_rad,joint_rotation_rad,wheel0_rotation_rad,wheel1_rotation_rad,\
wheel2_rotation_rad,collisions";

/// Why `truth.csv` could not be read.
pub use crate::csv_table::CsvError as TruthError;

/// Writes rows as `truth.csv` through the `csv` crate, fixed formatting: time with three
/// decimals, the other numbers with six, collisions as an integer.
pub fn write_truth_csv(rows: &[TruthRow], out: &mut impl Write) -> std::io::Result<()> {
    let mut w = csv::Writer::from_writer(out);
    w.write_record(TRUTH_HEADER.split(','))?;
    for r in rows {
        let [w0, w1, w2] = r.wheel_rotation_rad;
        let mut fields = vec![format!("{:.3}", r.time_s)];
        fields.extend(
            [
                r.x,
                r.y,
                r.yaw,
                r.camera_angle,
                r.path_length_m,
                r.robot_rotation_rad,
                r.camera_heading_rotation_rad,
                r.joint_rotation_rad,
                w0,
                w1,
                w2,
            ]
            .map(|v| format!("{v:.6}")),
        );
        fields.push(r.collisions.to_string());
        w.write_record(&fields)?;
    }
    w.flush()
}

/// Reads `truth.csv` as [`write_truth_csv`] wrote it.
pub fn read_truth_csv(input: impl BufRead) -> Result<Vec<TruthRow>, TruthError> {
    let t = Table::read(input)?;
    let columns: Vec<&str> = TRUTH_HEADER.split(',').collect();
    let mut k = [0usize; 13];
    for (slot, name) in k.iter_mut().zip(&columns) {
        *slot = t.column(name)?;
    }
    t.rows
        .iter()
        .map(|row| {
            let n = |i: usize| row.number(k[i]);
            Ok(TruthRow {
                time_s: n(0)?,
                x: n(1)?,
                y: n(2)?,
                yaw: n(3)?,
                camera_angle: n(4)?,
                path_length_m: n(5)?,
                robot_rotation_rad: n(6)?,
                camera_heading_rotation_rad: n(7)?,
                joint_rotation_rad: n(8)?,
                wheel_rotation_rad: [n(9)?, n(10)?, n(11)?],
                collisions: row.parse(k[12])?,
            })
        })
        .collect()
}

/// The path length at `time_s` from rows in time order: the last row at or before it (0 before
/// the first row).
pub fn path_length_at(rows: &[TruthRow], time_s: f64) -> f64 {
    match rows.partition_point(|r| r.time_s <= time_s) {
        0 => 0.0,
        k => rows[k - 1].path_length_m,
    }
}
