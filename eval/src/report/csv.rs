//! How the report's CSV files are written: through the `csv` crate (RFC 4180, so a text with a
//! comma, a quote or a line break is quoted), numbers with six decimals, and an empty field for
//! a value that is missing.

/// A number with six decimals; empty for `None` or a non-finite value.
pub fn number(v: Option<f64>) -> String {
    match v {
        Some(v) if v.is_finite() => format!("{v:.6}"),
        _ => String::new(),
    }
}

/// A CSV file being written in memory, one record per line (`\n`).
pub struct Document(::csv::Writer<Vec<u8>>);

impl Document {
    /// A file that starts with the `header` record.
    pub fn new<T: AsRef<[u8]>>(header: impl IntoIterator<Item = T>) -> Self {
        let mut doc = Self(::csv::Writer::from_writer(Vec::new()));
        doc.record(header);
        doc
    }

    /// Appends one record. Every record must have as many fields as the header: a report line
    /// that does not is a bug here, not a fault of the input, hence the panic.
    pub fn record<T: AsRef<[u8]>>(&mut self, fields: impl IntoIterator<Item = T>) {
        self.0
            .write_record(fields)
            .expect("a report CSV record has the header's fields (writing to memory cannot fail)");
    }

    /// The text of the file.
    pub fn finish(self) -> String {
        let bytes = self
            .0
            .into_inner()
            .expect("flushing into memory cannot fail");
        String::from_utf8(bytes).expect("every field was a str")
    }
}
