//! `spanfe validate`: the catalogue's comparisons as one document ([`ValidationDoc`]) for
//! the JSON, and its CSV (the table is [`crate::validation::table`]).
//!
//! CSV layout: one row per comparison, columns `case, quantity, reference, engine,
//! reference_value, difference, tolerance, verdict`; a reference label holding a comma is
//! a quoted cell.

use super::{csv_text, fmt_full};
use crate::validation::Comparison;
use serde::Serialize;

/// One comparison of the engine with a reference.
#[derive(Debug, Clone, Serialize)]
pub struct ComparisonDoc<'a> {
    /// The case's name.
    pub case: &'a str,
    /// What is compared (e.g. `f3`).
    pub quantity: &'a str,
    /// The reference's label.
    pub reference: &'a str,
    /// The engine's value.
    pub engine: f64,
    /// The reference's value.
    pub reference_value: f64,
    /// engine / reference − 1 (or the case's own difference).
    pub difference: f64,
    /// The tolerance asserted; null for a reported comparison.
    pub tolerance: Option<f64>,
    /// `pass`, `fail` or `reported`.
    pub verdict: &'static str,
}

/// What `spanfe validate --format json` writes.
#[derive(Debug, Clone, Serialize)]
pub struct ValidationDoc<'a> {
    /// Every comparison, case by case.
    pub comparisons: Vec<ComparisonDoc<'a>>,
    /// Asserted comparisons that failed.
    pub failed: usize,
}

impl<'a> ValidationDoc<'a> {
    /// The document of `rows`, `failed` of them asserted and failed.
    pub fn new(rows: &'a [Comparison], failed: usize) -> Self {
        ValidationDoc {
            comparisons: rows
                .iter()
                .map(|r| ComparisonDoc {
                    case: &r.case,
                    quantity: &r.quantity,
                    reference: &r.reference,
                    engine: r.engine,
                    reference_value: r.expected,
                    difference: r.difference,
                    tolerance: r.tolerance,
                    verdict: r.verdict.as_str(),
                })
                .collect(),
            failed,
        }
    }
}

/// The comparisons as JSON.
pub fn json(rows: &[Comparison], failed: usize) -> String {
    super::json_text(&ValidationDoc::new(rows, failed))
}

/// The comparisons as CSV (layout in the module docs).
pub fn csv(rows: &[Comparison]) -> String {
    let mut t = String::from(
        "case,quantity,reference,engine,reference_value,difference,tolerance,verdict\n",
    );
    for r in rows {
        t.push_str(&format!(
            "{},{},{},{},{},{},{},{}\n",
            csv_text(&r.case),
            csv_text(&r.quantity),
            csv_text(&r.reference),
            fmt_full(r.engine),
            fmt_full(r.expected),
            fmt_full(r.difference),
            r.tolerance.map_or(String::new(), fmt_full),
            r.verdict.as_str()
        ));
    }
    t
}
