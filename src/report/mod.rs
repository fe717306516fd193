//! Formatting results as a human table, CSV or JSON, and writing files whole or not at all.
//!
//! The core computes; this module only formats. Each command's result is one typed
//! document (a `#[derive(Serialize)]` struct, one module per command) from which its JSON
//! is serialised and its table and CSV are written (the [`Document`] trait, for the
//! documents that implement it):
//!
//! - JSON and CSV carry full precision: the shortest decimal that reads back to the same
//!   f64 ([`fmt_full`] in CSV, serde_json's own in JSON);
//! - tables round for reading, every number through [`fmt_sig`] (plain decimal, scientific
//!   only for very small or very large magnitudes);
//! - a CSV has one value per cell: list-valued quantities get one column per item (or one
//!   row per item, with a `kind` column), never a separated list inside a cell.

use crate::model::Model;
use serde::Serialize;
use std::path::Path;

pub mod aeolian;
pub mod fit;
pub mod harmonic;
pub mod modes;
pub mod statics;
pub mod track;
pub mod transient;
pub mod validate;
pub use modes::{modes_csv, modes_json, modes_table, write_modes_json};

/// Output format of a command.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// Aligned text for reading.
    Table,
    /// Comma-separated values, one value per cell (lists spread over columns or rows).
    Csv,
    /// JSON with full precision.
    Json,
}

impl Format {
    /// Parses `table`, `csv` or `json`.
    pub fn parse(s: &str) -> Option<Format> {
        match s {
            "table" => Some(Format::Table),
            "csv" => Some(Format::Csv),
            "json" => Some(Format::Json),
            _ => None,
        }
    }
}

/// Writes `contents` to `path` whole or not at all: see [`crate::output::write_whole`]
/// (a temporary file and a rename; symbolic links followed; FIFOs and devices written
/// through).
pub fn write_atomic(path: &Path, contents: &[u8]) -> std::io::Result<()> {
    crate::output::write_whole(path, contents)
}

/// The first two lines of every table report: the model's name, then its span, tension,
/// mass, EI, ends and number of attachments.
pub fn model_summary(model: &Model) -> String {
    let c = &model.conductor;
    format!(
        "{}\nspan {} m, T = {} N, m = {} kg/m, EI = {} N m², ends {}–{}, {} attachment(s)\n",
        model.name,
        fmt_sig(c.length_m, 6),
        fmt_sig(c.tension_n, 6),
        fmt_sig(c.mass_per_length_kg_m, 5),
        fmt_sig(c.flexural_rigidity_nm2, 7),
        model.left.as_str(),
        model.right.as_str(),
        model.attachments.len()
    )
}

/// `x` to `digits` significant digits for a table: plain decimal for 1e-4 ≤ |x| < 1e7
/// (after rounding), scientific (`1.5e-5`, `2.5e7`) outside, exactly `0` for zero, trailing
/// zeros dropped (`872`, not `872.000`). `digits` is at least 1. Results are never NaN or
/// infinite by the time they reach a table; if one did, it would print as `NaN`/`inf`.
pub fn fmt_sig(x: f64, digits: usize) -> String {
    if x == 0.0 {
        return "0".into();
    }
    if !x.is_finite() {
        return format!("{x}");
    }
    let digits = digits.max(1);
    // the exponent after rounding to `digits` digits decides the form (9.99995 → 10.000)
    let sci = format!("{:.*e}", digits - 1, x);
    let (mantissa, exp) = sci.split_once('e').expect("an exponent");
    let exp: i32 = exp.parse().expect("an integer exponent");
    if (-4..7).contains(&exp) {
        let decimals = (digits as i32 - 1 - exp).max(0) as usize;
        trim_zeros(format!("{x:.decimals$}"))
    } else {
        format!("{}e{exp}", trim_zeros(mantissa.to_string()))
    }
}

/// Drops trailing zeros after a decimal point, and the point itself if nothing is left.
fn trim_zeros(s: String) -> String {
    if !s.contains('.') {
        return s;
    }
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// `x` with full precision for a CSV cell: the shortest decimal that reads back as the same
/// f64, in plain form for 1e-5 ≤ |x| < 1e16 and scientific outside (`{}` alone would write
/// hundreds of digits for 1e-300); an empty cell for a non-finite value (none is expected).
pub fn fmt_full(x: f64) -> String {
    if !x.is_finite() {
        return String::new();
    }
    if x == 0.0 || (1e-5..1e16).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// A text cell of a CSV: quoted (with inner quotes doubled) when it holds a comma, a quote
/// or a line break, as spreadsheet programs read it; as is otherwise.
pub fn csv_text(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// A name inside a CSV column header (`robot_amplitude_m`): commas, quotes, line breaks and
/// spaces become `_`, so the header stays one plain cell per column.
pub fn csv_name(s: &str) -> String {
    s.replace([',', '"', '\n', '\r', ' '], "_")
}

/// A result document as pretty-printed JSON with a final newline. The document goes
/// through [`serde_json::Value`] first, whose objects keep their keys sorted: the
/// published documents list their keys in that order whatever the field order of the
/// struct (which follows the reading order of the result instead).
pub fn json_text<T: Serialize + ?Sized>(doc: &T) -> String {
    let value = serde_json::to_value(doc).expect("result documents hold plain data");
    let mut s = serde_json::to_string_pretty(&value).expect("JSON of plain data");
    s.push('\n');
    s
}

/// A command's result as one typed document: its JSON is the struct serialised
/// ([`json_text`]), and its table and CSV are written from the same fields, so that the
/// three formats cannot tell different stories.
pub trait Document: Serialize {
    /// The table for reading.
    fn table(&self) -> String;
    /// The CSV (its layout is in the docs of the document's module).
    fn csv(&self) -> String;
    /// The document in `format`.
    fn render(&self, format: Format) -> String {
        match format {
            Format::Table => self.table(),
            Format::Csv => self.csv(),
            Format::Json => json_text(self),
        }
    }
}

/// The longest prefix of `s` of `n` characters (for fixed-width table columns).
pub fn truncate(s: &str, n: usize) -> String {
    s.chars().take(n).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fmt_sig_is_plain_decimal_inside_its_range_and_scientific_outside() {
        assert_eq!(fmt_sig(0.0, 4), "0");
        assert_eq!(fmt_sig(-0.0, 4), "0");
        assert_eq!(fmt_sig(13.44043, 7), "13.44043");
        assert_eq!(fmt_sig(-1.25, 3), "-1.25");
        assert_eq!(fmt_sig(872.0, 6), "872");
        assert_eq!(fmt_sig(1.5233760829419407, 5), "1.5234");
        assert_eq!(fmt_sig(1e-4, 3), "0.0001");
        assert_eq!(fmt_sig(-3.004621e-4, 7), "-0.0003004621");
        assert_eq!(fmt_sig(1e-5, 3), "1e-5");
        assert_eq!(fmt_sig(-1.5e-5, 3), "-1.5e-5");
        assert_eq!(fmt_sig(9_999_999.0, 7), "9999999");
        assert_eq!(fmt_sig(1e7, 3), "1e7");
        assert_eq!(fmt_sig(1.1563e7, 5), "1.1563e7");
        // rounding that carries into the next decade changes the form
        assert_eq!(fmt_sig(9_999_999.6, 7), "1e7");
        assert_eq!(fmt_sig(0.000099996, 4), "0.0001");
        assert_eq!(fmt_sig(-9.936e-15, 4), "-9.936e-15");
        assert_eq!(fmt_sig(2.6, 1), "3");
    }

    #[test]
    fn fmt_full_reads_back_to_the_same_number() {
        for x in [
            0.0,
            1.0 / 3.0,
            -2.0e-300,
            1e-5,
            9.99e-6,
            123456789.125,
            1e16,
            -7.5e22,
        ] {
            let s = fmt_full(x);
            assert_eq!(s.parse::<f64>().unwrap(), x, "{s}");
        }
        assert_eq!(fmt_full(0.25), "0.25");
        assert_eq!(fmt_full(2e-7), "2e-7");
        assert_eq!(fmt_full(f64::NAN), "");
    }

    #[test]
    fn csv_text_quotes_only_what_needs_it() {
        assert_eq!(csv_text("plain"), "plain");
        assert_eq!(csv_text("a, b"), "\"a, b\"");
        assert_eq!(csv_text("say \"hi\""), "\"say \"\"hi\"\"\"");
    }
}
