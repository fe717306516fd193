//! The validation catalogue: cases as data, run by `spanfe validate` and by `cargo test`.
//!
//! A case is a folder under `validation/` holding `case.toml` (and usually the model it
//! uses). The case names the model, the modes to compare, and one or more references,
//! each with where it comes from and either a tolerance with its reason (an *asserted*
//! comparison, which must pass) or `reported = true` (a comparison with measurements or
//! other models, whose differences are information, not a verdict):
//!
//! ```toml
//! title = "Bare final bench, thesis Table 2.5"
//! model = "../../models/bench-final.toml"   # relative to this file
//! modes = 5                                 # the lowest 5; or a list: [3, 6]
//!
//! [[reference]]
//! label = "beam formula"
//! formula = "beam"          # string | beam (pinned closed form or exact clamped roots)
//!                           # | bare-beam (the beam formula of the span without its devices)
//! source = "f_n = n/(2L)·√(T/m + (nπ/L)² EI/m)"
//! tolerance = 1e-6
//! reason = "the automatic mesh targets 1e-7 relative"
//!
//! [[reference]]
//! label = "measured"
//! values = [3.88, 7.38, 11.50, 15.47, 19.94]
//! source = "thesis Table 2.5, impact hammer"
//! reported = true
//! ```
//!
//! An *Aeolian case* compares one column of `spanfe aeolian`'s rows for one device
//! configuration, one value per wind speed of the model's `[aeolian]` table:
//!
//! ```toml
//! title = "Aster 570 at 15 % RTS: antinode amplitude, CIGRE wind, Foti damping"
//! model = "model.toml"            # with an [aeolian] table
//! aeolian = "y_max_over_d"        # y_max_over_d | y_max_m | frequency_hz |
//!                                 # clamp_strain_microstrain | poffenberger_swart_mpa
//! configuration = "bare"          # optional (default bare)
//! ```
//!
//! A *study case* compares one numeric column of a parameter study (see [`crate::study`])
//! instead of frequencies, one value per configuration, e.g. loop shortening against a
//! measurement:
//!
//! ```toml
//! title = "Original bench: first-loop shortening, thesis Table 2.3"
//! study = "../../studies/table-2.3.toml"     # replaces model and modes
//! column = "shortening_device_m"
//! # relative_to = "bare_rms_max_m"           # optional: divide by another column
//! scale = 100.0                              # optional factor, here m to cm
//! quantity = "first-loop shortening [cm]"
//!
//! [[reference]]
//! label = "measured"
//! values = [12.25, 23.0, 32.0, 39.25, 42.25] # one per configuration
//! source = "thesis Table 2.3"
//! reported = true
//! ```

use crate::error::{Error, InputError};
use crate::modal::{Request, Settings};
use crate::modal_table::{self, formula_frequencies};
use crate::model::Model;
use crate::report::fmt_sig;
use crate::report::validate::signed_sig;
use std::path::{Path, PathBuf};

/// How a reference is judged.
#[derive(Debug, Clone, PartialEq)]
pub enum Judgement {
    /// Must agree within this relative tolerance, for the stated reason.
    Asserted {
        /// Relative tolerance.
        tolerance: f64,
        /// Why that tolerance means something.
        reason: String,
    },
    /// Differences are reported, not judged.
    Reported,
}

/// Where a reference's values come from.
#[derive(Debug, Clone, PartialEq)]
pub enum Values {
    /// A closed form evaluated for the case's model: `string` or `beam`.
    Formula(String),
    /// Tabulated values, one per compared mode.
    Table(Vec<f64>),
}

/// One reference of a case.
#[derive(Debug, Clone, PartialEq)]
pub struct Reference {
    /// Short label.
    pub label: String,
    /// Source (formula, table, measurement).
    pub source: String,
    /// The values.
    pub values: Values,
    /// Asserted or reported.
    pub judgement: Judgement,
}

/// A validation case.
#[derive(Debug, Clone)]
pub struct Case {
    /// Folder name.
    pub name: String,
    /// Title.
    pub title: String,
    /// The model.
    pub model: Model,
    /// Mode numbers compared (1-based ranks); for a study case, 1 … configurations.
    pub modes: Vec<usize>,
    /// References.
    pub references: Vec<Reference>,
    /// For a case whose engine values come from a parameter study's column rather than
    /// from natural frequencies.
    pub study: Option<StudyColumn>,
    /// For a case whose engine values are a column of the Aeolian severity rows.
    pub aeolian: Option<AeolianColumn>,
}

/// The engine values of an Aeolian case: one column of one configuration's rows.
#[derive(Debug, Clone)]
pub struct AeolianColumn {
    /// Row column compared ([`AEOLIAN_COLUMNS`]).
    pub column: String,
    /// Configuration name (`bare`, `dampers`, `robot`, `robot-at-antinode`).
    pub configuration: String,
    /// The wind speeds of the rows (m/s).
    pub wind_speeds_m_s: Vec<f64>,
}

/// Columns an Aeolian case may compare.
pub const AEOLIAN_COLUMNS: [&str; 5] = [
    "y_max_over_d",
    "y_max_m",
    "frequency_hz",
    "clamp_strain_microstrain",
    "poffenberger_swart_mpa",
];

impl AeolianColumn {
    fn value(&self, r: &crate::aeolian::severity::Row) -> f64 {
        match self.column.as_str() {
            "y_max_over_d" => r.y_max_over_d,
            "y_max_m" => r.y_max_m,
            "frequency_hz" => r.frequency_hz,
            "clamp_strain_microstrain" => r.clamp_strain_microstrain,
            _ => r.poffenberger_swart_mpa,
        }
    }
}

/// The engine values of a study case: one column of a parameter study, one value per
/// configuration (optionally divided by another column, and scaled).
#[derive(Debug, Clone)]
pub struct StudyColumn {
    /// The study.
    pub study: crate::study::Study,
    /// Column compared.
    pub column: String,
    /// Column it is divided by, if any.
    pub relative_to: Option<String>,
    /// Factor applied (e.g. 100 for metres to centimetres).
    pub scale: f64,
    /// Label of the quantity, with its unit.
    pub quantity: String,
}

impl Case {
    /// Where the i-th compared quantity (0-based) sits on a plot's x axis: the mode number,
    /// or for a study case the configuration's value of the study's first axis.
    pub fn abscissa(&self, i: usize) -> f64 {
        if let Some(a) = &self.aeolian {
            return a.wind_speeds_m_s[i];
        }
        match &self.study {
            Some(sc) => sc
                .study
                .values(i)
                .first()
                .copied()
                .unwrap_or(i as f64 + 1.0),
            None => self.modes[i] as f64,
        }
    }

    /// Label of the plot's x axis.
    pub fn abscissa_label(&self) -> String {
        if self.aeolian.is_some() {
            return "wind speed V [m/s]".to_string();
        }
        match &self.study {
            Some(sc) => sc
                .study
                .axes
                .first()
                .map_or("configuration".to_string(), |a| a.key.column().to_string()),
            None => "mode n".to_string(),
        }
    }

    /// Label of the i-th compared quantity (0-based).
    pub fn quantity(&self, i: usize) -> String {
        if let Some(a) = &self.aeolian {
            return format!("{} at V={} m/s", a.column, a.wind_speeds_m_s[i]);
        }
        match &self.study {
            Some(sc) => {
                let at: Vec<String> = sc
                    .study
                    .axes
                    .iter()
                    .zip(sc.study.values(i))
                    .map(|(a, v)| format!("{}={v}", a.key.column()))
                    .collect();
                format!("{}, {}", sc.quantity, at.join(" "))
            }
            None => format!("f{} [Hz]", self.modes[i]),
        }
    }
}

/// Verdict of one comparison.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// Asserted and within tolerance.
    Pass,
    /// Asserted and outside tolerance.
    Fail,
    /// Reported only.
    Reported,
}

impl Verdict {
    /// Word used in reports.
    pub fn as_str(self) -> &'static str {
        match self {
            Verdict::Pass => "pass",
            Verdict::Fail => "FAIL",
            Verdict::Reported => "reported",
        }
    }
}

/// One line of a validation report.
#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    /// Case name.
    pub case: String,
    /// Compared quantity, e.g. `f3 [Hz]`.
    pub quantity: String,
    /// Reference label.
    pub reference: String,
    /// Engine value.
    pub engine: f64,
    /// Reference value.
    pub expected: f64,
    /// Relative difference engine/reference − 1.
    pub difference: f64,
    /// Tolerance, for asserted comparisons.
    pub tolerance: Option<f64>,
    /// Verdict.
    pub verdict: Verdict,
}

fn bad(file: &Path, key: &str, reason: impl Into<String>) -> InputError {
    InputError::new(file.display().to_string(), key, reason)
}

/// Reads `case.toml` in folder `dir`.
pub fn load_case(dir: &Path) -> Result<Case, InputError> {
    let file = dir.join("case.toml");
    let text =
        std::fs::read_to_string(&file).map_err(|e| bad(&file, "", format!("cannot read: {e}")))?;
    let root: toml::Table = text.parse().map_err(|e: toml::de::Error| {
        bad(&file, "", format!("TOML syntax error: {}", e.message()))
    })?;
    const KNOWN: [&str; 11] = [
        "aeolian",
        "configuration",
        "title",
        "model",
        "modes",
        "reference",
        "study",
        "column",
        "relative_to",
        "scale",
        "quantity",
    ];
    for key in root.keys() {
        if !KNOWN.contains(&key.as_str()) {
            return Err(bad(
                &file,
                key,
                format!("unknown key (known here: {})", KNOWN.join(", ")),
            ));
        }
    }
    let title = root
        .get("title")
        .and_then(|v| v.as_str())
        .ok_or_else(|| bad(&file, "title", "missing (a string)"))?;
    // a string key: absent is None, present but not a string is an error
    let text = |k: &str| -> Result<Option<String>, InputError> {
        match root.get(k) {
            None => Ok(None),
            Some(toml::Value::String(v)) => Ok(Some(v.clone())),
            Some(_) => Err(bad(&file, k, "expected a string")),
        }
    };
    const STUDY_ONLY: [&str; 4] = ["column", "relative_to", "scale", "quantity"];
    let (model, modes, study, aeolian) = if let Some(study_rel) = text("study")? {
        // a study case: the engine values are one column of the study's rows
        for k in ["model", "modes"] {
            if root.contains_key(k) {
                return Err(bad(
                    &file,
                    k,
                    "a study case takes its model and configurations from the study",
                ));
            }
        }
        let study = crate::study::Study::from_file(&dir.join(&study_rel)).map_err(|e| match e {
            Error::Input(i) => i,
            other => bad(&file, "study", other.to_string()),
        })?;
        let columns = study.columns();
        let numeric = |key: &str, c: &str| {
            if !columns.iter().any(|have| have == c) {
                Err(bad(
                    &file,
                    key,
                    format!(
                        "the study has no column '{c}' (it has: {})",
                        columns.join(", ")
                    ),
                ))
            } else if c.starts_with("flag") || c.starts_with("nodes") || c.starts_with("node_") {
                Err(bad(
                    &file,
                    key,
                    format!("column '{c}' is not a single number"),
                ))
            } else {
                Ok(c.to_string())
            }
        };
        let column = text("column")?
            .ok_or_else(|| bad(&file, "column", "missing: which study column is compared"))?;
        let column = numeric("column", &column)?;
        let relative_to = match text("relative_to")? {
            Some(c) => Some(numeric("relative_to", &c)?),
            None => None,
        };
        let scale = match root.get("scale") {
            None => 1.0,
            Some(v) => v
                .as_float()
                .or_else(|| v.as_integer().map(|i| i as f64))
                .filter(|x| x.is_finite() && *x != 0.0)
                .ok_or_else(|| bad(&file, "scale", "expected a finite nonzero number"))?,
        };
        let quantity = text("quantity")?
            .ok_or_else(|| bad(&file, "quantity", "missing: a label with its unit"))?;
        let modes = (1..=study.len()).collect();
        let sc = StudyColumn {
            study,
            column,
            relative_to,
            scale,
            quantity,
        };
        (sc.study.model.clone(), modes, Some(sc), None)
    } else {
        if let Some(k) = STUDY_ONLY.iter().find(|k| root.contains_key(**k)) {
            return Err(bad(
                &file,
                k,
                "only a study case (study = \"FILE\") takes this key",
            ));
        }
        let model_rel = text("model")?.ok_or_else(|| bad(&file, "model", "missing (a path)"))?;
        let model = Model::from_file(&dir.join(model_rel))?;
        if let Some(col) = text("aeolian")? {
            if root.contains_key("modes") {
                return Err(bad(
                    &file,
                    "modes",
                    "an Aeolian case compares one value per wind speed, not modes",
                ));
            }
            if !AEOLIAN_COLUMNS.contains(&col.as_str()) {
                return Err(bad(
                    &file,
                    "aeolian",
                    format!("expected one of {}", AEOLIAN_COLUMNS.join(", ")),
                ));
            }
            let settings = model
                .aeolian
                .as_ref()
                .ok_or_else(|| bad(&file, "aeolian", "the case's model has no [aeolian] table"))?;
            let configuration = text("configuration")?.unwrap_or_else(|| "bare".into());
            if !settings
                .configurations
                .iter()
                .any(|k| k.as_str() == configuration)
            {
                return Err(bad(
                    &file,
                    "configuration",
                    format!("the model does not run a \"{configuration}\" configuration"),
                ));
            }
            let speeds = settings.wind_speeds();
            let modes = (1..=speeds.len()).collect();
            let a = AeolianColumn {
                column: col,
                configuration,
                wind_speeds_m_s: speeds,
            };
            (model, modes, None, Some(a))
        } else {
            if root.contains_key("configuration") {
                return Err(bad(
                    &file,
                    "configuration",
                    "only an Aeolian case takes this key",
                ));
            }
            let modes: Vec<usize> = match root.get("modes") {
                Some(toml::Value::Integer(n)) if *n > 0 => (1..=*n as usize).collect(),
                Some(toml::Value::Array(a)) => a
                    .iter()
                    .map(|v| v.as_integer().filter(|n| *n > 0).map(|n| n as usize))
                    .collect::<Option<Vec<_>>>()
                    .ok_or_else(|| bad(&file, "modes", "expected positive mode numbers"))?,
                _ => {
                    return Err(bad(
                        &file,
                        "modes",
                        "expected a count or a list of mode numbers",
                    ))
                }
            };
            (model, modes, None, None)
        }
    };
    let refs = root
        .get("reference")
        .and_then(|v| v.as_array())
        .ok_or_else(|| bad(&file, "reference", "missing [[reference]] tables"))?;
    let mut references = Vec::new();
    for (i, r) in refs.iter().enumerate() {
        let key = |k: &str| format!("reference[{}].{k}", i + 1);
        let t = r
            .as_table()
            .ok_or_else(|| bad(&file, &key(""), "expected a table"))?;
        for k in t.keys() {
            if ![
                "label",
                "source",
                "formula",
                "values",
                "tolerance",
                "reason",
                "reported",
            ]
            .contains(&k.as_str())
            {
                return Err(bad(&file, &key(k), "unknown key"));
            }
        }
        let s = |k: &str| t.get(k).and_then(|v| v.as_str()).map(str::to_string);
        let label = s("label").ok_or_else(|| bad(&file, &key("label"), "missing"))?;
        let source = s("source").ok_or_else(|| {
            bad(
                &file,
                &key("source"),
                "missing: say where the values come from",
            )
        })?;
        let values = match (s("formula"), t.get("values")) {
            (Some(_), None) if study.is_some() || aeolian.is_some() => {
                return Err(bad(
                    &file,
                    &key("formula"),
                    "a study or Aeolian case compares tabulated values only",
                ))
            }
            (Some(f), None) if ["string", "beam", "bare-beam"].contains(&f.as_str()) => {
                Values::Formula(f)
            }
            (Some(f), None) => {
                return Err(bad(
                    &file,
                    &key("formula"),
                    format!("unknown formula \"{f}\" (string | beam | bare-beam)"),
                ))
            }
            (None, Some(toml::Value::Array(a))) => Values::Table(
                a.iter()
                    .map(|v| v.as_float().or_else(|| v.as_integer().map(|i| i as f64)))
                    .collect::<Option<Vec<_>>>()
                    .ok_or_else(|| bad(&file, &key("values"), "expected numbers"))?,
            ),
            _ => {
                return Err(bad(
                    &file,
                    &key("values"),
                    "give exactly one of formula or values",
                ))
            }
        };
        if let Values::Table(v) = &values {
            if v.len() != modes.len() {
                return Err(bad(
                    &file,
                    &key("values"),
                    format!(
                        "{} values for {} {}",
                        v.len(),
                        modes.len(),
                        if study.is_some() {
                            "configurations"
                        } else {
                            "modes"
                        }
                    ),
                ));
            }
        }
        let reported = t.get("reported").and_then(|v| v.as_bool()).unwrap_or(false);
        let judgement = match (reported, t.get("tolerance")) {
            (true, None) => Judgement::Reported,
            (false, Some(tol)) => {
                let tolerance = tol
                    .as_float()
                    .filter(|x| *x > 0.0)
                    .ok_or_else(|| bad(&file, &key("tolerance"), "expected a positive number"))?;
                let reason = s("reason").ok_or_else(|| {
                    bad(
                        &file,
                        &key("reason"),
                        "missing: say why this tolerance means something",
                    )
                })?;
                Judgement::Asserted { tolerance, reason }
            }
            _ => {
                return Err(bad(
                    &file,
                    &key("tolerance"),
                    "give a tolerance with its reason, or reported = true",
                ))
            }
        };
        references.push(Reference {
            label,
            source,
            values,
            judgement,
        });
    }
    Ok(Case {
        name: dir
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default(),
        title: title.to_string(),
        model,
        modes,
        references,
        study,
        aeolian,
    })
}

/// Case folders under `root`, sorted by name.
pub fn catalogue(root: &Path) -> Result<Vec<PathBuf>, InputError> {
    let entries = std::fs::read_dir(root)
        .map_err(|e| bad(root, "", format!("cannot list the catalogue: {e}")))?;
    let mut dirs: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.join("case.toml").is_file())
        .collect();
    dirs.sort();
    Ok(dirs)
}

/// The engine values of a study case, one per configuration in index order.
fn study_values(sc: &StudyColumn) -> Result<Vec<f64>, Error> {
    let all: Vec<usize> = (0..sc.study.len()).collect();
    let refs = crate::study::references(&sc.study, &all)?;
    let mut rows = crate::study::run(&sc.study, &refs, &all)?;
    rows.sort_by_key(|r| r.index);
    let columns = sc.study.columns();
    // the column names were checked when the case was read
    let at = |name: &str| columns.iter().position(|c| c == name);
    let (ci, ri) = (at(&sc.column), sc.relative_to.as_deref().map(at));
    use crate::study::Cell;
    Ok(rows
        .iter()
        .map(|r| {
            let v = |j: Option<usize>| match j.and_then(|j| r.cells.get(j)) {
                Some(Cell::Num(x)) => *x,
                Some(Cell::Int(i)) => *i as f64,
                _ => f64::NAN, // an empty cell: the quantity does not exist here
            };
            sc.scale * v(ci) / ri.map_or(1.0, v)
        })
        .collect())
}

/// Runs one case.
pub fn run_case(case: &Case) -> Result<Vec<Comparison>, Error> {
    let engine_values: Vec<f64> = match (&case.study, &case.aeolian) {
        (Some(sc), _) => study_values(sc)?,
        (None, Some(a)) => {
            let result = crate::aeolian::severity::analyse(&case.model)?;
            let c = result
                .configurations
                .iter()
                .find(|c| c.name == a.configuration)
                .ok_or_else(|| {
                    crate::error::SolveError::new(format!(
                        "no {} configuration in the result",
                        a.configuration
                    ))
                })?;
            c.rows.iter().map(|r| a.value(r)).collect()
        }
        (None, None) => {
            let top = *case.modes.iter().max().unwrap_or(&1);
            let table =
                modal_table::analyse(&case.model, Request::Lowest(top), &Settings::default())?;
            case.modes
                .iter()
                .map(|&n| table.rows[n - 1].frequency_hz)
                .collect()
        }
    };
    let mut out = Vec::new();
    for r in &case.references {
        for (i, &n) in case.modes.iter().enumerate() {
            let engine = engine_values[i];
            let expected = match &r.values {
                Values::Table(v) => v[i],
                Values::Formula(f) => {
                    let mut bare = case.model.clone();
                    if f == "bare-beam" {
                        bare.attachments.clear();
                    }
                    let (string, beam) = formula_frequencies(&bare, n);
                    let v = if f == "string" { string } else { beam };
                    v.ok_or_else(|| {
                        Error::Input(InputError::new(
                            &case.name,
                            "formula",
                            format!(
                                "no {f} formula for this model (needs a bare span with equal ends)"
                            ),
                        ))
                    })?
                }
            };
            let difference = engine / expected - 1.0;
            let (tolerance, verdict) = match &r.judgement {
                Judgement::Asserted { tolerance, .. } if difference.abs() <= *tolerance => {
                    (Some(*tolerance), Verdict::Pass)
                }
                Judgement::Asserted { tolerance, .. } => (Some(*tolerance), Verdict::Fail),
                Judgement::Reported => (None, Verdict::Reported),
            };
            out.push(Comparison {
                case: case.name.clone(),
                quantity: case.quantity(i),
                reference: r.label.clone(),
                engine,
                expected,
                difference,
                tolerance,
                verdict,
            });
        }
    }
    Ok(out)
}

/// A Markdown report of the catalogue run: per case its title, references with sources,
/// a table engine / reference / difference / verdict, and a plot `CASE.svg` of the engine's
/// values beside every reference (relative difference on a second panel). Returns the
/// Markdown text and the (file name, SVG) pairs to write beside it.
pub fn markdown_report(cases: &[Case], rows: &[Comparison]) -> (String, Vec<(String, String)>) {
    use crate::plot::{Chart, Panel, Series, Shape};
    let mut md = String::from("# spanfe validation report\n\nProduced by `spanfe validate --report`. Asserted comparisons must agree within their tolerance; reported ones are differences from measurements or other models, shown as information.\n");
    let mut svgs = Vec::new();
    for case in cases {
        let mine: Vec<&Comparison> = rows.iter().filter(|r| r.case == case.name).collect();
        md.push_str(&format!("\n## {}\n\n{}\n\n", case.name, case.title));
        for r in &case.references {
            let how = match &r.judgement {
                Judgement::Asserted { tolerance, reason } => {
                    format!("asserted within {}: {reason}", fmt_sig(*tolerance, 2))
                }
                Judgement::Reported => "reported".to_string(),
            };
            md.push_str(&format!("- **{}** — {} ({how})\n", r.label, r.source));
        }
        md.push_str(&format!("\n![{0}]({0}.svg)\n\n| quantity | reference | engine | reference value | difference | verdict |\n|---|---|---|---|---|---|\n", case.name));
        for r in &mine {
            md.push_str(&format!(
                "| {} | {} | {:.6} | {:.6} | {} | {} |\n",
                r.quantity,
                r.reference,
                r.engine,
                r.expected,
                signed_sig(r.difference, 3),
                r.verdict.as_str()
            ));
        }
        let y_label = case
            .study
            .as_ref()
            .map_or("frequency [Hz]".to_string(), |sc| sc.quantity.clone());
        let mut values = Panel::new(y_label);
        let engine: Vec<(f64, f64)> = case
            .modes
            .iter()
            .enumerate()
            .map(|(i, _)| {
                let value = mine.iter().find(|r| r.quantity == case.quantity(i));
                (case.abscissa(i), value.map_or(f64::NAN, |r| r.engine))
            })
            .collect();
        values
            .series
            .push(Series::line("engine", engine).with_color("#000000"));
        // one colour per reference, the same in both panels
        let colours = [
            "#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf",
        ];
        let mut diffs = Panel::new("engine/reference − 1");
        let shapes = [Shape::Circle, Shape::Square, Shape::Diamond];
        for (k, r) in case.references.iter().enumerate() {
            let pts: Vec<&&Comparison> = mine.iter().filter(|c| c.reference == r.label).collect();
            let refs: Vec<(f64, f64)> = pts
                .iter()
                .enumerate()
                .map(|(i, c)| (case.abscissa(i), c.expected))
                .collect();
            let d: Vec<(f64, f64)> = pts
                .iter()
                .enumerate()
                .map(|(i, c)| (case.abscissa(i), c.difference))
                .collect();
            let colour = colours[k % colours.len()];
            values.series.push(
                Series::points(r.label.clone(), refs, shapes[k % shapes.len()]).with_color(colour),
            );
            diffs.series.push(
                Series::points(r.label.clone(), d, shapes[k % shapes.len()]).with_color(colour),
            );
        }
        let chart = Chart::new(case.title.clone(), case.abscissa_label())
            .panel(values)
            .panel(diffs);
        svgs.push((format!("{}.svg", case.name), chart.to_svg()));
    }
    (md, svgs)
}
