//! `spanfe.study`, `Model.track` and `spanfe.fit`: parameter studies, the robot's simulated
//! antinode search and model updating, through the library calls the CLI makes.

use crate::convert::{arg_err, arr, arr_i, data_frame, json_to_py, py_err};
use crate::model::Model as PyModel;
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use spanfe::fit::{self, Measured, Options, Parameter};
use spanfe::model::Model;
use spanfe::study::{self, Cell, Study};
use spanfe::tracking::{self, Drive, Rig, Sensor, STRATEGIES};
use std::path::Path;

/// Configurations solved between two checks for Ctrl-C (as the CLI's chunk).
const STUDY_CHUNK: usize = 256;

// ----------------------------------------------------------------------------- study

/// The rows of a parameter study (as `spanfe study`), one per configuration, with the
/// study's stable columns.
#[pyclass(module = "spanfe", frozen)]
pub struct StudyResult {
    /// The study file.
    #[pyo3(get)]
    pub study: String,
    /// The model file it varies.
    #[pyo3(get)]
    pub model: String,
    /// Column names, in order.
    #[pyo3(get)]
    pub columns: Py<PyList>,
    /// The rows: dicts column → value (full precision; None where a quantity does not
    /// exist for a configuration; lists for list columns).
    #[pyo3(get)]
    pub rows: Py<PyList>,
    doc: serde_json::Value,
}

fn cell_to_py(py: Python<'_>, c: &Cell) -> PyResult<Py<PyAny>> {
    use pyo3::IntoPyObjectExt;
    match c {
        Cell::Int(i) => i.into_py_any(py),
        // a non-finite number is `null` in the CLI's JSON: None here too, never NaN
        Cell::Num(x) if !x.is_finite() => Ok(py.None()),
        Cell::Num(x) => x.into_py_any(py),
        Cell::List(v) => v.clone().into_py_any(py),
        Cell::Text(s) => s.into_py_any(py),
        Cell::Empty => Ok(py.None()),
    }
}

#[pymethods]
impl StudyResult {
    /// The rows as a DataFrame, columns in study order (needs pandas).
    fn to_pandas(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let pd = py.import("pandas").map_err(|_| {
            pyo3::exceptions::PyImportError::new_err(
                "to_pandas() needs pandas, which is not installed: pip install pandas",
            )
        })?;
        let kw = PyDict::new(py);
        kw.set_item("columns", &self.columns)?;
        Ok(pd
            .getattr("DataFrame")?
            .call((self.rows.bind(py),), Some(&kw))?
            .unbind())
    }

    /// The study as `spanfe study --format json` prints it (values rounded to 10
    /// significant digits, as there).
    fn to_dict(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        json_to_py(py, &self.doc)
    }

    /// One column as a list over the rows.
    fn column<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyList>> {
        let columns: Vec<String> = self.columns.bind(py).extract()?;
        if !columns.iter().any(|c| c == name) {
            return Err(arg_err(
                "name",
                format!("no column '{name}' (columns: {})", columns.join(", ")),
            ));
        }
        let v = self
            .rows
            .bind(py)
            .iter()
            .map(|r| r.get_item(name).map(|x| x.unbind()))
            .collect::<PyResult<Vec<_>>>()?;
        PyList::new(py, v)
    }

    fn __len__(&self, py: Python<'_>) -> usize {
        self.rows.bind(py).len()
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        format!(
            "StudyResult({:?} on {:?}: {} configuration(s), {} column(s))",
            self.study,
            self.model,
            self.rows.bind(py).len(),
            self.columns.bind(py).len()
        )
    }
}

/// Runs every configuration of the study file at `path` (or shard `k` of `n`).
pub fn run_study(py: Python<'_>, path: &str, shard: Option<(i64, i64)>) -> PyResult<StudyResult> {
    let (k, n) = match shard {
        None => (1, 1),
        Some((k, n)) if n >= 1 && (1..=n).contains(&k) => (k as usize, n as usize),
        Some((k, n)) => {
            return Err(arg_err(
                "shard",
                format!("expected (k, n) with 1 ≤ k ≤ n (got ({k}, {n}))"),
            ))
        }
    };
    let s = py
        .detach(|| Study::from_file(Path::new(path)))
        .map_err(py_err)?;
    let mine: Vec<usize> = (0..s.len()).filter(|i| i % n == k - 1).collect();
    let refs = py.detach(|| study::references(&s, &mine)).map_err(py_err)?;
    let mut rows = Vec::with_capacity(mine.len());
    for chunk in mine.chunks(STUDY_CHUNK) {
        rows.extend(py.detach(|| study::run(&s, &refs, chunk)).map_err(py_err)?);
        py.check_signals()?;
    }
    let columns = s.columns();
    let doc = study::json(&s, &rows);
    let items = PyList::empty(py);
    for r in &rows {
        let o = PyDict::new(py);
        for (c, v) in columns.iter().zip(&r.cells) {
            o.set_item(c, cell_to_py(py, v)?)?;
        }
        items.append(o)?;
    }
    Ok(StudyResult {
        study: s.source.clone(),
        model: s.model.source.clone(),
        columns: PyList::new(py, &columns)?.unbind(),
        rows: items.unbind(),
        doc,
    })
}

// ----------------------------------------------------------------------------- track

/// One strategy's simulated antinode search (as one run of `spanfe track`).
#[pyclass(module = "spanfe", frozen, get_all)]
pub struct TrackRun {
    /// "hill", "scan" or "parabolic".
    pub strategy: String,
    /// Excitation frequency (Hz).
    pub frequency_hz: f64,
    /// Start position (m).
    pub start_m: f64,
    /// Where the robot declared the antinode (m).
    pub final_m: f64,
    /// True when the strategy stopped by its own rule (not the stop limit).
    pub converged: bool,
    /// Distance driven (m).
    pub distance_m: f64,
    /// Time taken, driving, settling and sampling (s).
    pub time_s: f64,
    /// The local maximum of the robot's response near the final position (m).
    pub local_maximum_m: f64,
    /// final_m − local_maximum_m (m).
    pub error_to_local_maximum_m: f64,
    /// Where the span is quietest with the robot within half a wavelength (m).
    pub quietest_position_m: f64,
    /// Positions of the stops (m, shape (k,)).
    pub path_position_m: Py<PyArray1<f64>>,
    /// Accelerometer RMS read at each stop (m/s², shape (k,)).
    pub path_g_rms_m_s2: Py<PyArray1<f64>>,
    /// The decision taken at each stop.
    pub decisions: Py<PyList>,
}

#[pymethods]
impl TrackRun {
    /// One row per stop: position_m, g_rms_m_s2, decision (needs pandas).
    fn to_pandas(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let c = PyDict::new(py);
        c.set_item("position_m", &self.path_position_m)?;
        c.set_item("g_rms_m_s2", &self.path_g_rms_m_s2)?;
        c.set_item("decision", &self.decisions)?;
        data_frame(py, &c)
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        format!(
            "TrackRun({}: {} stops, final {:.4} m, local maximum {:.4} m, {:.1} s, {})",
            self.strategy,
            self.decisions.bind(py).len(),
            self.final_m,
            self.local_maximum_m,
            self.time_s,
            if self.converged {
                "converged"
            } else {
                "step limit"
            }
        )
    }
}

/// Arguments of `Model.track`, as the CLI's options.
pub struct TrackArgs {
    /// "hill", "scan", "parabolic" or "all".
    pub strategy: String,
    /// Start (m), or the robot's position.
    pub start: Option<f64>,
    /// Frequency (Hz), or the first force's.
    pub frequency: Option<f64>,
    /// The robot's attachment name, or "robot", or the first attachment.
    pub robot: Option<String>,
    /// Step (m).
    pub step: f64,
    /// Hill-climb margin (m/s²).
    pub margin: f64,
    /// Scan region (m).
    pub region: Option<(f64, f64)>,
    /// Accelerometer noise (m/s²).
    pub noise: f64,
    /// Noise seed.
    pub seed: u64,
    /// Stop limit.
    pub max_steps: i64,
}

fn robot_index(model: &Model, robot: Option<&str>) -> PyResult<usize> {
    tracking::robot_attachment(model, robot).map_err(|e| match e {
        tracking::NoRobot::Named(name) => arg_err(
            "robot",
            format!("no attachment named '{name}' in the model"),
        ),
        tracking::NoRobot::NoAttachments => py_err(tracking::no_robot_error(model)),
    })
}

/// Runs each strategy asked for as `spanfe track` does (without `--study`).
pub fn run_track(py: Python<'_>, model: &Model, a: TrackArgs) -> PyResult<Vec<TrackRun>> {
    let robot = robot_index(model, a.robot.as_deref())?;
    let check = |name: &str, v: f64, ok: bool, rule: &str| {
        if v.is_finite() && ok {
            Ok(v)
        } else {
            Err(arg_err(name, format!("expected {rule} (got {v})")))
        }
    };
    let step = check("step", a.step, a.step > 0.0, "a step > 0 in m")?;
    let margin = check("margin", a.margin, a.margin >= 0.0, "a margin ≥ 0 in m/s²")?;
    let noise = check(
        "noise",
        a.noise,
        a.noise >= 0.0,
        "a noise level ≥ 0 in m/s²",
    )?;
    if a.max_steps <= 0 {
        return Err(arg_err(
            "max_steps",
            format!("expected a positive integer (got {})", a.max_steps),
        ));
    }
    let max_steps = a.max_steps as usize;
    let sensor = Sensor {
        noise_m_s2: noise,
        ..Sensor::default()
    };
    let drive = Drive::default();
    let names: Vec<&str> = match a.strategy.as_str() {
        "all" => STRATEGIES.to_vec(),
        s if STRATEGIES.contains(&s) => vec![s],
        s => {
            return Err(arg_err(
                "strategy",
                format!("expected hill, scan, parabolic or all (got '{s}')"),
            ))
        }
    };
    let f = match a.frequency {
        Some(f) => check("frequency", f, f > 0.0, "a frequency > 0 in Hz")?,
        None => model
            .forces
            .first()
            .map(|f| f.frequency_hz)
            .ok_or_else(|| {
                py_err(spanfe::error::InputError::new(
                    &model.source,
                    "forces",
                    "missing: the robot needs a shaker ([[forces]])",
                ))
            })?,
    };
    let rig = Rig::new(model, robot, f, &drive).map_err(py_err)?;
    let start = match a.start {
        Some(x) => check(
            "start",
            x,
            x > rig.bounds_m.0 && x < rig.bounds_m.1,
            "a start inside the span's reachable part",
        )?,
        None => model.attachments[robot].position_m,
    };
    // default scan region: one wavelength centred on the start, so it holds an antinode
    let loop_half = tracking::loop_half_m(model, f);
    let region = match a.region {
        Some((lo, hi)) if lo.is_finite() && hi.is_finite() && lo < hi => (lo, hi),
        Some((lo, hi)) => {
            return Err(arg_err(
                "region",
                format!("expected (a, b) with a < b (got ({lo}, {hi}))"),
            ))
        }
        None => (
            (start - loop_half).max(rig.bounds_m.0),
            (start + loop_half).min(rig.bounds_m.1),
        ),
    };
    let mut out = Vec::new();
    for name in names {
        let req = tracking::RunRequest {
            step_m: step,
            margin_m_s2: margin,
            region_m: region,
            start_m: start,
            sensor: &sensor,
            drive: &drive,
            seed: a.seed,
            max_steps,
        };
        let judged = py
            .detach(|| tracking::judged_run(&rig, name, &req).expect("checked above"))
            .map_err(py_err)?;
        let (r, local, quiet) = (
            judged.run,
            judged.local_maximum_m,
            judged.quietest_position_m,
        );
        py.check_signals()?;
        let decisions: Vec<&str> = r.path.iter().map(|p| p.decision.as_str()).collect();
        out.push(TrackRun {
            strategy: name.to_string(),
            frequency_hz: f,
            start_m: start,
            final_m: r.final_m,
            converged: r.converged,
            distance_m: r.distance_m,
            time_s: r.time_s,
            local_maximum_m: local,
            error_to_local_maximum_m: r.final_m - local,
            quietest_position_m: quiet,
            path_position_m: arr(py, r.path.iter().map(|p| p.position_m).collect()),
            path_g_rms_m_s2: arr(py, r.path.iter().map(|p| p.g_rms_m_s2).collect()),
            decisions: PyList::new(py, decisions)?.unbind(),
        });
    }
    Ok(out)
}

// ------------------------------------------------------------------------------- fit

/// Effective conductor parameters fitted to measured frequencies (as `spanfe fit`).
#[pyclass(module = "spanfe", frozen, get_all)]
pub struct FitResult {
    /// Per parameter shown: `name` ("tension", "flexural_rigidity", "axial_rigidity"),
    /// `unit`, `fitted`, `model` (the model's value), `linear_estimate`, `value`, `sigma`
    /// (1σ, or None), `lower_bound`, `upper_bound` (None when unbounded), `at_bound`.
    pub parameters: Py<PyList>,
    /// Fitted values by name (N, N m², N).
    pub values: Py<PyDict>,
    /// 1σ by name (same units), None where not fitted or undetermined.
    pub sigmas: Py<PyDict>,
    /// Ranks of the measured modes (int64, shape (k,)).
    pub n: Py<PyArray1<i64>>,
    /// Measured frequencies (Hz, shape (k,)).
    pub measured_hz: Py<PyArray1<f64>>,
    /// The model's frequencies before the fit (Hz, shape (k,)).
    pub model_hz: Py<PyArray1<f64>>,
    /// Frequencies of the fitted model (Hz, shape (k,)).
    pub fitted_hz: Py<PyArray1<f64>>,
    /// RMS of f_model/f_measured − 1 before the fit.
    pub rms_relative_difference_model: f64,
    /// RMS of f_fitted/f_measured − 1.
    pub rms_relative_difference_fitted: f64,
    /// Correlation of the two fitted parameters, when two are fitted.
    pub correlation: Option<f64>,
    /// Levenberg–Marquardt iterations.
    pub iterations: usize,
    /// FE eigen-solves made.
    pub fe_solves: usize,
    /// True when the iteration met its tolerance.
    pub converged: bool,
    /// Notes on the fit.
    pub notes: Py<PyList>,
    /// The model with the fitted values written in (a `spanfe.Model`).
    pub fitted_model: Py<PyModel>,
}

#[pymethods]
impl FitResult {
    /// One row per measured mode: n, measured_hz, model_hz, fitted_hz (needs pandas).
    fn to_pandas(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let c = PyDict::new(py);
        c.set_item("n", &self.n)?;
        c.set_item("measured_hz", &self.measured_hz)?;
        c.set_item("model_hz", &self.model_hz)?;
        c.set_item("fitted_hz", &self.fitted_hz)?;
        data_frame(py, &c)
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let mut parts = Vec::new();
        for (k, v) in self.values.bind(py).iter() {
            let k: String = k.extract()?;
            let v: f64 = v.extract()?;
            let s: Option<f64> = match self.sigmas.bind(py).get_item(&k)? {
                Some(x) => x.extract()?,
                None => None,
            };
            parts.push(match s {
                Some(s) => format!("{k} = {v:.6} ± {s:.2}"),
                None => format!("{k} = {v:.6}"),
            });
        }
        Ok(format!(
            "FitResult({}; RMS {:.2}% → {:.2}%{})",
            parts.join(", "),
            100.0 * self.rms_relative_difference_model,
            100.0 * self.rms_relative_difference_fitted,
            if self.converged {
                ""
            } else {
                ", NOT converged"
            }
        ))
    }
}

/// A measured-data TOML document from Python: a list of frequencies (modes 1, 2, …), a
/// list of (n, frequency) pairs, or a dict {n: frequency}; `bounds` as the file's.
fn measured_text(
    py: Python<'_>,
    measured: &Bound<'_, PyAny>,
    bounds: Option<&Bound<'_, PyDict>>,
) -> PyResult<String> {
    let mut modes: Vec<(Option<i64>, f64)> = Vec::new();
    let bad = || {
        arg_err(
            "measured",
            "expected a measured-data file (path), its TOML text, a list of frequencies (Hz), \
             a list of (n, frequency) pairs or a dict {n: frequency}",
        )
    };
    if let Ok(d) = measured.cast::<PyDict>() {
        for (k, v) in d.iter() {
            modes.push((
                Some(k.extract().map_err(|_| bad())?),
                v.extract().map_err(|_| bad())?,
            ));
        }
    } else {
        let items = measured
            .call_method0("__iter__")
            .map_err(|_| bad())?
            .try_iter()?;
        for item in items {
            let item = item?;
            if let Ok(f) = item.extract::<f64>() {
                modes.push((None, f));
            } else if let Ok((n, f)) = item.extract::<(i64, f64)>() {
                modes.push((Some(n), f));
            } else {
                return Err(bad());
            }
        }
    }
    let mut root = toml::Table::new();
    let list = modes
        .into_iter()
        .map(|(n, f)| {
            let mut t = toml::Table::new();
            if let Some(n) = n {
                t.insert("n".into(), toml::Value::Integer(n));
            }
            t.insert("frequency".into(), toml::Value::Float(f));
            toml::Value::Table(t)
        })
        .collect();
    root.insert("mode".into(), toml::Value::Array(list));
    if let Some(b) = bounds {
        root.insert(
            "bounds".into(),
            toml::Value::Table(crate::convert::dict_to_toml(b, "<measured>", "bounds")?),
        );
    }
    let _ = py;
    toml::to_string(&root).map_err(|e| arg_err("measured", e.to_string()))
}

/// Fits the model to measured frequencies as `spanfe fit` does.
pub fn run_fit(
    py: Python<'_>,
    model: &PyModel,
    measured: &Bound<'_, PyAny>,
    parameters: Option<Vec<String>>,
    bounds: Option<&Bound<'_, PyDict>>,
) -> PyResult<FitResult> {
    let inner = &model.inner;
    let mut options = Options::default();
    if let Some(ps) = parameters {
        let mut out = Vec::new();
        for word in &ps {
            let p = match word.as_str() {
                "T" | "tension" => Parameter::Tension,
                "EI" | "flexural_rigidity" => Parameter::FlexuralRigidity,
                "EA" | "axial_rigidity" => Parameter::AxialRigidity,
                _ => {
                    return Err(arg_err(
                        "parameters",
                        format!(
                        "expected tension, flexural_rigidity and/or axial_rigidity (got '{word}')"
                    ),
                    ))
                }
            };
            if out.contains(&p) {
                return Err(arg_err("parameters", format!("{} given twice", p.key())));
            }
            out.push(p);
        }
        if out.is_empty() {
            return Err(arg_err("parameters", "name at least one parameter"));
        }
        options.parameters = out;
    }
    let (measured, label) = match measured.extract::<String>().ok().or_else(|| {
        py.import("os")
            .and_then(|os| {
                os.getattr("fspath")?
                    .call1((measured,))?
                    .extract::<String>()
            })
            .ok()
    }) {
        Some(s) if s.contains('\n') || s.contains('=') => {
            if bounds.is_some() {
                return Err(arg_err(
                    "bounds",
                    "give the bounds in the measured text's [bounds]",
                ));
            }
            (
                Measured::from_toml_str(&s, "<measured>", inner).map_err(py_err)?,
                "<measured>".to_string(),
            )
        }
        Some(path) => {
            if bounds.is_some() {
                return Err(arg_err(
                    "bounds",
                    "give the bounds in the measured file's [bounds]",
                ));
            }
            (
                Measured::from_file(Path::new(&path), inner).map_err(py_err)?,
                path,
            )
        }
        None => {
            let text = measured_text(py, measured, bounds)?;
            (
                Measured::from_toml_str(&text, "<measured>", inner).map_err(py_err)?,
                "<measured>".to_string(),
            )
        }
    };
    let result = py
        .detach(|| fit::fit(inner, &measured, &options))
        .map_err(py_err)?;
    let gravity = inner.gravity.is_some();
    let params = PyList::empty(py);
    let values = PyDict::new(py);
    let sigmas = PyDict::new(py);
    for p in result
        .parameters
        .iter()
        .filter(|p| p.fitted || gravity || p.parameter != Parameter::AxialRigidity)
    {
        let o = PyDict::new(py);
        o.set_item("name", p.parameter.key())?;
        o.set_item("unit", p.parameter.unit())?;
        o.set_item("fitted", p.fitted)?;
        o.set_item("model", p.initial)?;
        o.set_item("linear_estimate", p.linear_estimate)?;
        o.set_item("value", p.value)?;
        o.set_item("sigma", p.sigma)?;
        o.set_item("lower_bound", p.bounds[0])?;
        o.set_item(
            "upper_bound",
            p.bounds[1].is_finite().then_some(p.bounds[1]),
        )?;
        o.set_item("at_bound", p.at_bound)?;
        params.append(o)?;
        values.set_item(p.parameter.key(), p.value)?;
        sigmas.set_item(p.parameter.key(), p.sigma)?;
    }
    let text = model_text(model)?;
    let updated = fit::updated_model_text(&text, &result, &label).map_err(|r| {
        py_err(spanfe::error::InputError::new(
            &inner.source,
            "conductor",
            format!("cannot update the model: {r}"),
        ))
    })?;
    let fitted_model = Py::new(py, PyModel::from_text(&updated, &inner.source)?)?;
    let col = |f: &dyn Fn(&fit::ModeFit) -> f64| result.modes.iter().map(f).collect();
    Ok(FitResult {
        parameters: params.unbind(),
        values: values.unbind(),
        sigmas: sigmas.unbind(),
        n: arr_i(py, result.modes.iter().map(|m| m.n as i64).collect()),
        measured_hz: arr(py, col(&|m| m.measured_hz)),
        model_hz: arr(py, col(&|m| m.initial_hz)),
        fitted_hz: arr(py, col(&|m| m.fitted_hz)),
        rms_relative_difference_model: result.rms_initial(),
        rms_relative_difference_fitted: result.rms_fitted(),
        correlation: result.correlation,
        iterations: result.iterations,
        fe_solves: result.evaluations,
        converged: result.converged,
        notes: PyList::new(py, &result.notes)?.unbind(),
        fitted_model,
    })
}

/// The model's document as TOML text, for writing fitted values into.
fn model_text(model: &PyModel) -> PyResult<String> {
    toml::to_string(&model.table).map_err(|e| arg_err("model", e.to_string()))
}
