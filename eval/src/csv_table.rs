//! Reading the CSV files of a run directory and of a report (`truth.csv`, `series.csv`,
//! `loops.csv`, `map_samples.csv`, `directions.csv`, …): a header of column names, then one row
//! per record; columns are found by name, so a file with added columns still reads. Parsed by the
//! `csv` crate, so quoted fields (a report's `(Y0, Y0_NC)`) read as written (RFC 4180).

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

impl From<csv::Error> for CsvError {
    fn from(e: csv::Error) -> Self {
        let line = e.position().map_or(0, |p| p.line() as usize);
        match e.into_kind() {
            csv::ErrorKind::Io(io) => CsvError::Io(io),
            other => CsvError::Parse {
                line,
                message: format!("{other:?}"),
            },
        }
    }
}

/// A header and its rows.
pub struct Table {
    columns: Vec<String>,
    pub rows: Vec<Row>,
}

/// One data record: its 1-based line number and its fields.
pub struct Row {
    line: usize,
    fields: Vec<String>,
}

impl Table {
    /// Reads the header and every record that is not blank. Rows may have fewer or more fields
    /// than the header (a field beyond the row is an error when asked for).
    pub fn read(input: impl std::io::Read) -> Result<Self, CsvError> {
        Self::read_with_comments(input, None)
    }

    /// [`Table::read`], skipping every line that starts with `comment` (a shipped data file's
    /// notes; no file a run or a report writes has any).
    pub fn read_with_comments(
        mut input: impl std::io::Read,
        comment: Option<u8>,
    ) -> Result<Self, CsvError> {
        // Whole, to number rows by the file's lines (the csv crate's own count skips blank ones);
        // these files are a few MB at most.
        let mut bytes = Vec::new();
        input.read_to_end(&mut bytes)?;
        let line_at = |p: Option<&csv::Position>| {
            p.map_or(0, |p| {
                // A record's position is where the reader started it, before the blank lines
                // it skipped.
                let mut upto = (p.byte() as usize).min(bytes.len());
                while upto < bytes.len() && matches!(bytes[upto], b'\n' | b'\r') {
                    upto += 1;
                }
                1 + bytes[..upto].iter().filter(|&&b| b == b'\n').count()
            })
        };
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(true)
            .flexible(true)
            .trim(csv::Trim::All)
            .comment(comment)
            .from_reader(bytes.as_slice());
        let header = reader.headers()?;
        if header.is_empty() {
            return Err(CsvError::Empty);
        }
        let columns = header.iter().map(str::to_owned).collect();
        let mut rows = Vec::new();
        for record in reader.records() {
            let record = record?;
            if record.iter().all(str::is_empty) {
                continue;
            }
            rows.push(Row {
                line: line_at(record.position()),
                fields: record.iter().map(str::to_owned).collect(),
            });
        }
        Ok(Self { columns, rows })
    }

    /// The column names, in order.
    pub fn header(&self) -> &[String] {
        &self.columns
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
    /// The 1-based line of the file the record starts on.
    pub fn line(&self) -> usize {
        self.line
    }

    /// Number of fields.
    pub fn field_count(&self) -> usize {
        self.fields.len()
    }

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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quoted_fields_blank_lines_and_line_numbers_read_as_written() {
        let text = "pair, direction,held\n\"(Y0, Y0_NC)\",lower,1\n\n\"say \"\"hi\"\"\",x,0\n";
        let t = Table::read(text.as_bytes()).unwrap();
        let [pair, held] = t.columns(["pair", "held"]).unwrap();
        assert_eq!(t.rows.len(), 2);
        assert_eq!(t.rows[0].text(pair).unwrap(), "(Y0, Y0_NC)");
        assert_eq!(t.rows[1].text(pair).unwrap(), "say \"hi\"");
        assert_eq!(t.rows[1].parse::<u32>(held).unwrap(), 0);
        assert_eq!(t.rows[1].line, 4);
        assert!(matches!(t.column("nope"), Err(CsvError::MissingColumn(_))));
        assert!(matches!(Table::read(&b""[..]), Err(CsvError::Empty)));
        // A row too short for a column is an error naming its line.
        let short = Table::read(&b"a,b\n1\n"[..]).unwrap();
        assert!(matches!(
            short.rows[0].text(1),
            Err(CsvError::Parse { line: 2, .. })
        ));
    }
}
