//! How the report's CSV files spell their fields: RFC 4180 quoting of texts, numbers with six
//! decimals, and an empty field for a value that is missing.

/// A text field, quoted when it holds a comma, a quote or a line break.
pub fn text(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_owned()
    }
}

/// A number with six decimals; empty for `None` or a non-finite value.
pub fn number(v: Option<f64>) -> String {
    match v {
        Some(v) if v.is_finite() => format!("{v:.6}"),
        _ => String::new(),
    }
}

/// One line of fields joined by commas, with its line break.
pub fn line(fields: &[String]) -> String {
    let mut s = fields.join(",");
    s.push('\n');
    s
}
