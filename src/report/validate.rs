//! `spanfe validate`: the catalogue's comparisons as one document ([`ValidationDoc`]),
//! written as a table (or, `--side-by-side`, one row per quantity across the cases), a CSV
//! or JSON.
//!
//! CSV layout: one row per comparison, columns `case, quantity, reference, engine,
//! reference_value, difference, tolerance, verdict`; a reference label holding a comma is
//! a quoted cell.

use super::{csv_text, fmt_full, fmt_sig, Document};
use crate::validation::{Case, Comparison, Verdict};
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
    /// `pass`, `FAIL` or `reported`.
    pub verdict: &'static str,
}

/// The catalogue run: what `spanfe validate` reports in every format.
#[derive(Debug, Clone, Serialize)]
pub struct ValidationDoc<'a> {
    /// Every comparison, case by case.
    pub comparisons: Vec<ComparisonDoc<'a>>,
    /// Asserted comparisons that failed.
    pub failed: usize,
    /// The cases run, in catalogue order (the table's count and the side-by-side columns;
    /// not in the JSON).
    #[serde(skip)]
    pub cases: Vec<&'a str>,
}

impl<'a> ValidationDoc<'a> {
    /// The document of the comparisons `rows` of `cases`.
    pub fn new(cases: &'a [Case], rows: &'a [Comparison]) -> Self {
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
            failed: rows.iter().filter(|r| r.verdict == Verdict::Fail).count(),
            cases: cases.iter().map(|c| c.name.as_str()).collect(),
        }
    }

    /// The comparisons pivoted into one Markdown table: a row per quantity, a column for
    /// each case's engine value and for each reference label (its first value seen), and,
    /// where a `measured` reference exists, each engine column's difference from it.
    pub fn side_by_side(&self) -> String {
        let rows = &self.comparisons;
        let mut quantities: Vec<&str> = Vec::new();
        let mut labels: Vec<&str> = Vec::new();
        for r in rows {
            if !quantities.contains(&r.quantity) {
                quantities.push(r.quantity);
            }
            if !labels.contains(&r.reference) {
                labels.push(r.reference);
            }
        }
        let engine = |case: &str, q: &str| {
            rows.iter()
                .find(|r| r.case == case && r.quantity == q)
                .map(|r| r.engine)
        };
        let reference = |label: &str, q: &str| {
            rows.iter()
                .find(|r| r.reference == label && r.quantity == q)
                .map(|r| r.reference_value)
        };
        let measured = labels.contains(&"measured");
        let cell = |v: Option<f64>| v.map_or("–".to_string(), |x| format!("{x:.4}"));
        let mut head = vec!["quantity".to_string()];
        head.extend(self.cases.iter().map(|c| format!("engine: {c}")));
        head.extend(labels.iter().map(|l| l.to_string()));
        if measured {
            head.extend(self.cases.iter().map(|c| format!("{c} vs measured")));
        }
        let mut table = vec![head];
        for q in &quantities {
            let mut line = vec![q.to_string()];
            line.extend(self.cases.iter().map(|c| cell(engine(c, q))));
            line.extend(labels.iter().map(|l| cell(reference(l, q))));
            if measured {
                let m = reference("measured", q);
                line.extend(self.cases.iter().map(|c| match (engine(c, q), m) {
                    (Some(e), Some(m)) => format!("{:+.1}%", 100.0 * (e / m - 1.0)),
                    _ => "–".to_string(),
                }));
            }
            table.push(line);
        }
        // Markdown, so it reads as a table on a terminal and in the README alike
        let widths: Vec<usize> = (0..table[0].len())
            .map(|j| {
                table
                    .iter()
                    .map(|r| r[j].chars().count())
                    .max()
                    .unwrap_or(1)
            })
            .collect();
        let mut out = String::new();
        for (i, r) in table.iter().enumerate() {
            let cells: Vec<String> = r
                .iter()
                .zip(&widths)
                .map(|(c, w)| format!("{c:>w$}", w = *w))
                .collect();
            out.push_str(&format!("| {} |\n", cells.join(" | ")));
            if i == 0 {
                out.push_str(&format!(
                    "|{}|\n",
                    widths
                        .iter()
                        .map(|w| format!("{}:", "-".repeat(w + 1)))
                        .collect::<Vec<_>>()
                        .join("|")
                ));
            }
        }
        out
    }
}

impl Document for ValidationDoc<'_> {
    /// The CSV (layout in the module docs).
    fn csv(&self) -> String {
        let mut t = String::from(
            "case,quantity,reference,engine,reference_value,difference,tolerance,verdict\n",
        );
        for r in &self.comparisons {
            t.push_str(&format!(
                "{},{},{},{},{},{},{},{}\n",
                csv_text(r.case),
                csv_text(r.quantity),
                csv_text(r.reference),
                fmt_full(r.engine),
                fmt_full(r.reference_value),
                fmt_full(r.difference),
                r.tolerance.map_or(String::new(), fmt_full),
                r.verdict
            ));
        }
        t
    }

    /// The comparisons as an aligned table, then how many cases, asserted comparisons and
    /// failures there were.
    fn table(&self) -> String {
        let rows = &self.comparisons;
        let width = |least: usize, f: &dyn Fn(&ComparisonDoc) -> usize| {
            rows.iter().map(f).fold(least, usize::max)
        };
        let wc = width(22, &|r| r.case.chars().count());
        let wq = width(10, &|r| r.quantity.chars().count());
        let wr = width(28, &|r| r.reference.chars().count());
        let mut out = format!(
            "{:<wc$} {:<wq$} {:<wr$} {:>12} {:>12} {:>10} {:>9}  {}\n",
            "case", "quantity", "reference", "engine", "reference", "diff", "tol", "verdict"
        );
        for r in rows {
            out.push_str(&format!(
                "{:<wc$} {:<wq$} {:<wr$} {:>12.6} {:>12.6} {:>10} {:>9}  {}\n",
                r.case,
                r.quantity,
                r.reference,
                r.engine,
                r.reference_value,
                signed_sig(r.difference, 3),
                r.tolerance.map_or("–".to_string(), |t| fmt_sig(t, 1)),
                r.verdict
            ));
        }
        let asserted = rows
            .iter()
            .filter(|r| r.verdict != Verdict::Reported.as_str())
            .count();
        out.push_str(&format!(
            "\n{} case(s), {asserted} asserted comparison(s), {} failed\n",
            self.cases.len(),
            self.failed
        ));
        out
    }
}

/// `x` through [`fmt_sig`] with its sign always shown (`+3.2e-9`, `-0.012`, `0`).
pub(crate) fn signed_sig(x: f64, digits: usize) -> String {
    let s = fmt_sig(x, digits);
    if x > 0.0 {
        format!("+{s}")
    } else {
        s
    }
}
