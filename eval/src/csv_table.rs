//! Reading the small CSV files of a run directory (`truth.csv`, `series.csv`, `loops.csv`,
//! `map_samples.csv`): a header of column names, then one row per line; columns are found by
//! name, so a file with added columns still reads. Fields hold no commas (every writer here
//! writes numbers and identifiers only).

use std::io::BufRead;
use std::str::FromStr;

use thiserror::Error;

/// Why a CSV file could not be read.
#[derive(Debug, Error)]
pub enum CsvError {
    #[error("line {line}: {message}")]
    Parse { line: usize, message: String },
    #[error("missing column `{0}` in the header")]
    MissingColumn(String),
    #[error("empty file (no header)")]
    Empty,
    #[error("{0}")]
    Io(#[from] std::io::Error),
}

/// A header and its rows.
pub(crate) struct Table {
    columns: Vec<String>,
    pub rows: Vec<Row>,
}

/// One data line: its 1-based line number and its fields.
pub(crate) struct Row {
    line: usize,
    fields: Vec<String>,
}

impl Table {
    /// Reads the header and every non-blank line.
    pub fn read(input: impl BufRead) -> Result<Self, CsvError> {
        let mut lines = input.lines().enumerate();
        let header = match lines.next() {
            Some((_, line)) => line?,
            None => return Err(CsvError::Empty),
        };
        let columns = header.split(',').map(|c| c.trim().to_owned()).collect();
        let mut rows = Vec::new();
        for (i, line) in lines {
            let line = line?;
            if !line.trim().is_empty() {
                rows.push(Row {
                    line: i + 1,
                    fields: line.split(',').map(|f| f.trim().to_owned()).collect(),
                });
            }
        }
        Ok(Self { columns, rows })
    }

    /// The index of column `name`.
    pub fn column(&self, name: &str) -> Result<usize, CsvError> {
        self.columns
            .iter()
            .position(|c| c == name)
            .ok_or_else(|| CsvError::MissingColumn(name.to_owned()))
    }

    /// The indices of `names`, in order.
    pub fn columns<const N: usize>(&self, names: [&str; N]) -> Result<[usize; N], CsvError> {
        let mut out = [0; N];
        for (slot, name) in out.iter_mut().zip(names) {
            *slot = self.column(name)?;
        }
        Ok(out)
    }
}

impl Row {
    pub fn error(&self, message: String) -> CsvError {
        CsvError::Parse {
            line: self.line,
            message,
        }
    }

    /// Field `k` as text.
    pub fn text(&self, k: usize) -> Result<&str, CsvError> {
        self.fields.get(k).map(String::as_str).ok_or_else(|| {
            self.error(format!(
                "expected at least {} fields, got {}",
                k + 1,
                self.fields.len()
            ))
        })
    }

    /// Field `k` as a finite number.
    pub fn number(&self, k: usize) -> Result<f64, CsvError> {
        let text = self.text(k)?;
        text.parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| self.error(format!("field {}: not a finite number: `{text}`", k + 1)))
    }

    /// Field `k` parsed as `T` (an integer, a flag).
    pub fn parse<T: FromStr>(&self, k: usize) -> Result<T, CsvError>
    where
        T::Err: std::fmt::Display,
    {
        let text = self.text(k)?;
        text.parse::<T>()
            .map_err(|e| self.error(format!("field {}: `{text}`: {e}", k + 1)))
    }
}
