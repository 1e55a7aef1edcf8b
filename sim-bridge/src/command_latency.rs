//! The real-time sim's log of the motor commands it takes, for end-to-end latency: per new command,
//! when the sim took it, the command's stamp and the stamp of the sensor sample it answers
//! (`MotorCommand::source_stamp_ns`), all on `CLOCK_MONOTONIC`; written as CSV after the run
//! (`command_latency.csv`, by the `csv` crate with serde rows) and read back by the latency
//! benchmarks.
//!
//! The log is preallocated and never grows during the run: commands beyond its capacity are
//! counted, not logged.

use std::io::{self, Write};
use std::path::{Path, PathBuf};

use publishers::msg::control::MotorCommand;
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// The CSV header line.
pub const CSV_HEADER: &str = "received_ns,command_stamp_ns,source_stamp_ns,seq";

/// Most rows a log holds (32 MiB), whatever the run's length.
pub const MAX_ROWS: usize = 1 << 20;

/// One command as the sim took it: a row of the CSV, its fields in [`CSV_HEADER`]'s order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct CommandTaken {
    /// When the sim took it off the wire, ns.
    pub received_ns: u64,
    /// The command's stamp: when rt-core's tick started computing it, ns.
    pub command_stamp_ns: u64,
    /// The newest sensor sample its tick took in, ns; 0 when none.
    pub source_stamp_ns: u64,
    /// The command's sequence number.
    pub seq: u64,
}

/// The preallocated log.
#[derive(Debug)]
pub struct CommandLatencyLog {
    rows: Vec<CommandTaken>,
    /// Commands that arrived when the log was full.
    overflow: u64,
}

impl CommandLatencyLog {
    /// Room for `rows` commands (at most [`MAX_ROWS`]), allocated now.
    pub fn with_capacity(rows: usize) -> Self {
        Self {
            rows: Vec::with_capacity(rows.min(MAX_ROWS)),
            overflow: 0,
        }
    }

    /// Logs `command`, taken at `received_ns`; counts it instead once the log is full.
    pub fn push(&mut self, received_ns: u64, command: &MotorCommand) {
        if self.rows.len() == self.rows.capacity() {
            self.overflow += 1;
            return;
        }
        self.rows.push(CommandTaken {
            received_ns,
            command_stamp_ns: command.header.stamp_ns,
            source_stamp_ns: command.source_stamp_ns,
            seq: command.header.seq,
        });
    }

    pub fn rows(&self) -> &[CommandTaken] {
        &self.rows
    }

    /// Commands not logged because the log was full.
    pub fn overflow(&self) -> u64 {
        self.overflow
    }

    /// The CSV: [`CSV_HEADER`], then one row per command in the order taken. The header is
    /// written by hand so that an empty log still has one (serde's comes with the first row).
    pub fn write_csv(&self, w: &mut impl Write) -> io::Result<()> {
        let mut w = csv::WriterBuilder::new().has_headers(false).from_writer(w);
        w.write_record(CSV_HEADER.split(','))?;
        for r in &self.rows {
            w.serialize(r)?;
        }
        w.flush()
    }

    /// Writes the CSV to `path`.
    pub fn write_file(&self, path: &Path) -> io::Result<()> {
        let mut w = io::BufWriter::new(model::regular_file::create_regular(path)?);
        self.write_csv(&mut w)?;
        w.flush()
    }
}

/// `command_latency.csv` in `dir`, `command_latency.K.csv` for incarnation K > 0.
pub fn file_path(dir: &Path, incarnation: u32) -> PathBuf {
    if incarnation == 0 {
        dir.join("command_latency.csv")
    } else {
        dir.join(format!("command_latency.{incarnation}.csv"))
    }
}

/// Why a command-latency CSV could not be read.
#[derive(Debug, Error)]
#[error("line {line}: {message}")]
pub struct ParseError {
    /// 1-based line of the file.
    pub line: u64,
    pub message: String,
}

/// Reads the CSV [`CommandLatencyLog::write_csv`] writes, with the `csv` crate; the error names
/// the line.
pub fn parse_csv(text: &str) -> Result<Vec<CommandTaken>, ParseError> {
    let at = |e: csv::Error| ParseError {
        line: e.position().map_or(0, csv::Position::line),
        message: match e.kind() {
            csv::ErrorKind::UnequalLengths {
                expected_len, len, ..
            } => format!("expected {expected_len} fields, got {len}"),
            csv::ErrorKind::Deserialize { err, .. } => err.to_string(),
            other => format!("{other:?}"),
        },
    };
    let mut reader = csv::Reader::from_reader(text.as_bytes());
    let header = reader.headers().map_err(at)?;
    if !header.iter().eq(CSV_HEADER.split(',')) {
        return Err(ParseError {
            line: 1,
            message: format!("expected the header {CSV_HEADER:?}"),
        });
    }
    reader.deserialize().map(|row| row.map_err(at)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use publishers::Header;

    fn command(stamp_ns: u64, source_stamp_ns: u64, seq: u64) -> MotorCommand {
        MotorCommand {
            header: Header { stamp_ns, seq },
            wheel_rates: [0.0; 3],
            joint_rate: 0.0,
            source_stamp_ns,
        }
    }

    #[test]
    fn the_csv_reads_back_and_a_full_log_counts_instead_of_growing() {
        let mut log = CommandLatencyLog::with_capacity(2);
        log.push(150, &command(120, 100, 1));
        log.push(260, &command(220, 0, 2));
        log.push(370, &command(320, 300, 3));
        assert_eq!(log.rows().len(), 2);
        assert_eq!(log.overflow(), 1);
        let mut csv = Vec::new();
        log.write_csv(&mut csv).unwrap();
        let back = parse_csv(std::str::from_utf8(&csv).unwrap()).unwrap();
        assert_eq!(back, log.rows());
        assert_eq!(
            back[0],
            CommandTaken {
                received_ns: 150,
                command_stamp_ns: 120,
                source_stamp_ns: 100,
                seq: 1
            }
        );
        assert!(parse_csv("x\n1,2,3,4\n").is_err());
        let err = parse_csv(&format!("{CSV_HEADER}\n1,2,3\n")).unwrap_err();
        assert_eq!(err.to_string(), "line 2: expected 4 fields, got 3");
        let err = parse_csv(&format!("{CSV_HEADER}\n1,2,3,4\n1,x,3,4\n")).unwrap_err();
        assert_eq!(err.line, 3, "{err}");
        assert_eq!(
            file_path(Path::new("d"), 2),
            Path::new("d").join("command_latency.2.csv")
        );
    }
}
