//! `spanfe.Model`: a checked model together with the TOML document it was read from, so
//! that every change made from Python is re-read by the same strict reader as a file.

use crate::convert::{arg_err, dict_to_toml, py_err, table_to_py, to_toml};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use spanfe::model::Model as Inner;
use std::path::Path;

/// Keys of `[conductor]` that `Model.replace` sets directly.
const CONDUCTOR_KEYS: [&str; 7] = [
    "length",
    "mass_per_length",
    "tension",
    "diameter",
    "youngs_modulus",
    "flexural_rigidity",
    "axial_rigidity",
];

/// A span model: a conductor between two supports with its devices, damping, gravity and
/// forces, checked as strictly as a model file (SI units: m, kg, N, Pa, s, Hz).
///
/// Build one with `Model.from_toml(path_or_text)` or `Model.from_dict(d)`; derive variants
/// with `replace(...)`, `with_attachment(...)` and `with_force(...)` (a model is immutable:
/// each returns a new one). The analyses are its methods: `modes`, `static`, `harmonic`,
/// `sweep`, `transient`, `track`.
#[pyclass(module = "spanfe", name = "Model", frozen)]
pub struct Model {
    /// The document, as read (keys as in the file).
    pub table: toml::Table,
    /// The checked model the engine runs on.
    pub inner: Inner,
}

impl Model {
    /// Checks `table` by writing it as TOML and reading it back with the file reader.
    pub fn from_table(table: toml::Table, source: &str) -> PyResult<Model> {
        let text = toml::to_string(&table).map_err(|e| {
            py_err(spanfe::error::InputError::new(
                source,
                "",
                format!("cannot be written as TOML: {e}"),
            ))
        })?;
        let inner = Inner::from_toml_str(&text, source).map_err(py_err)?;
        Ok(Model { table, inner })
    }

    /// Reads model text exactly as the CLI reads a file with that content.
    pub fn from_text(text: &str, source: &str) -> PyResult<Model> {
        let inner = Inner::from_toml_str(text, source).map_err(py_err)?;
        let table: toml::Table = text
            .parse()
            .map_err(|e| arg_err("path_or_text", format!("not TOML: {e}")))?;
        Ok(Model { table, inner })
    }

    fn derived(&self, table: toml::Table) -> PyResult<Model> {
        Model::from_table(table, &self.inner.source)
    }

    fn list_of_dicts(&self, py: Python<'_>, key: &str) -> PyResult<Py<PyList>> {
        let items = match self.table.get(key) {
            Some(toml::Value::Array(a)) => a
                .iter()
                .map(|v| crate::convert::toml_to_py(py, v))
                .collect::<PyResult<Vec<_>>>()?,
            _ => Vec::new(),
        };
        Ok(PyList::new(py, items)?.unbind())
    }
}

/// The path a `from_toml` argument names, or `None` when it is model text.
fn as_path(py: Python<'_>, arg: &Bound<'_, PyAny>) -> PyResult<Option<String>> {
    if let Ok(s) = arg.extract::<String>() {
        // text has a newline or an `=`; a path to a model file has neither
        let is_path = !s.contains('\n') && (Path::new(&s).is_file() || !s.contains('='));
        return Ok(is_path.then_some(s));
    }
    let fspath = py.import("os")?.getattr("fspath")?;
    match fspath.call1((arg,)) {
        Ok(p) => Ok(Some(p.extract::<String>().map_err(|_| {
            arg_err(
                "path_or_text",
                "expected a str path, os.PathLike or model text",
            )
        })?)),
        Err(_) => Err(arg_err(
            "path_or_text",
            "expected a str path, os.PathLike or model text",
        )),
    }
}

#[pymethods]
impl Model {
    /// Reads a model from a TOML file (str or os.PathLike) or from TOML text.
    ///
    /// A string with a newline or an `=` is model text (messages name it `source`,
    /// default `<string>`); otherwise it is a path, and messages name the path as given,
    /// exactly as `spanfe modes PATH` does. Raises `InputError` on any bad value.
    #[staticmethod]
    #[pyo3(signature = (path_or_text, source = None))]
    fn from_toml(
        py: Python<'_>,
        path_or_text: &Bound<'_, PyAny>,
        source: Option<String>,
    ) -> PyResult<Model> {
        match as_path(py, path_or_text)? {
            Some(path) => {
                // the CLI's reader, for its messages and its label (the path as given)
                let inner = Inner::from_file(Path::new(&path)).map_err(py_err)?;
                let text = std::fs::read_to_string(&path).map_err(|e| {
                    py_err(spanfe::error::InputError::new(
                        &path,
                        "",
                        format!("cannot read the file: {e}"),
                    ))
                })?;
                let table: toml::Table = text
                    .parse()
                    .map_err(|e| arg_err("path_or_text", format!("not TOML: {e}")))?;
                Ok(Model { table, inner })
            }
            None => {
                let text: String = path_or_text.extract()?;
                Model::from_text(&text, source.as_deref().unwrap_or("<string>"))
            }
        }
    }

    /// Builds a model from a dict shaped like the model file (`{"conductor": {...},
    /// "supports": {...}, "attachments": [...], ...}`); `None` values count as absent.
    /// Messages name the dict `source` (default `<dict>`) and the dotted key.
    #[staticmethod]
    #[pyo3(signature = (d, source = None))]
    fn from_dict(d: &Bound<'_, PyDict>, source: Option<String>) -> PyResult<Model> {
        let source = source.unwrap_or_else(|| "<dict>".to_string());
        let table = dict_to_toml(d, &source, "")?;
        Model::from_table(table, &source)
    }

    /// A copy with some values changed; `None` removes a key (e.g. `flexural_rigidity=None`
    /// falls back to E·π·D⁴/64).
    ///
    /// Keys: the `[conductor]` keys (`length` m, `mass_per_length` kg/m, `tension` N,
    /// `diameter` m, `youngs_modulus` Pa, `flexural_rigidity` N m², `axial_rigidity` N),
    /// `name`, `left`/`right` (`"pinned"` | `"clamped"`), and the whole tables or lists
    /// `mesh`, `damping`, `gravity` (dicts) and `attachments`, `forces` (lists of dicts).
    #[pyo3(signature = (**changes))]
    fn replace(&self, changes: Option<&Bound<'_, PyDict>>) -> PyResult<Model> {
        let source = self.inner.source.clone();
        let mut table = self.table.clone();
        let Some(changes) = changes else {
            return self.derived(table);
        };
        for (k, v) in changes.iter() {
            let key: String = k.extract()?;
            let (section, name) = if CONDUCTOR_KEYS.contains(&key.as_str()) {
                (Some("conductor"), key.as_str())
            } else if key == "left" || key == "right" {
                (Some("supports"), key.as_str())
            } else if [
                "name",
                "mesh",
                "damping",
                "gravity",
                "attachments",
                "forces",
            ]
            .contains(&key.as_str())
            {
                (None, key.as_str())
            } else {
                return Err(arg_err(
                    &key,
                    "unknown: replace() takes the [conductor] keys, name, left, right, mesh, \
                     damping, gravity, attachments and forces",
                ));
            };
            let path = match section {
                Some(s) => format!("{s}.{name}"),
                None => name.to_string(),
            };
            let target = match section {
                Some(s) => match table
                    .entry(s)
                    .or_insert_with(|| toml::Value::Table(toml::Table::new()))
                {
                    toml::Value::Table(t) => t,
                    _ => return Err(arg_err(&key, format!("[{s}] is not a table in the model"))),
                },
                None => &mut table,
            };
            if v.is_none() {
                target.remove(name);
            } else {
                target.insert(name.to_string(), to_toml(&v, &source, &path)?);
            }
        }
        self.derived(table)
    }

    /// A copy with one more device at `position` (m from the left support): a rigid `mass`
    /// (kg), an `absorber` dict `{"mass": kg, "stiffness": N/m, "damping": N s/m}`, or both
    /// (a robot); optional `name` and transient `motion` dict as in the model file.
    #[pyo3(signature = (position, mass = None, absorber = None, name = None, motion = None))]
    fn with_attachment(
        &self,
        py: Python<'_>,
        position: &Bound<'_, PyAny>,
        mass: Option<&Bound<'_, PyAny>>,
        absorber: Option<&Bound<'_, PyAny>>,
        name: Option<String>,
        motion: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Model> {
        let d = PyDict::new(py);
        if let Some(n) = name {
            d.set_item("name", n)?;
        }
        d.set_item("position", position)?;
        if let Some(m) = mass {
            d.set_item("mass", m)?;
        }
        if let Some(a) = absorber {
            d.set_item("absorber", a)?;
        }
        if let Some(m) = motion {
            d.set_item("motion", m)?;
        }
        self.append("attachments", &d)
    }

    /// A copy with one more harmonic point force F = amplitude · sin(2π f t): `position` (m),
    /// `amplitude` (N), `frequency` (Hz).
    fn with_force(
        &self,
        py: Python<'_>,
        position: &Bound<'_, PyAny>,
        amplitude: &Bound<'_, PyAny>,
        frequency: &Bound<'_, PyAny>,
    ) -> PyResult<Model> {
        let d = PyDict::new(py);
        d.set_item("position", position)?;
        d.set_item("amplitude", amplitude)?;
        d.set_item("frequency", frequency)?;
        self.append("forces", &d)
    }

    /// The model document as a dict (the shape `from_dict` takes).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        table_to_py(py, &self.table)
    }

    /// The model document as TOML text (readable by `spanfe` and `from_toml`).
    fn to_toml(&self) -> PyResult<String> {
        toml::to_string(&self.table).map_err(|e| arg_err("model", e.to_string()))
    }

    /// Title of the model.
    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }
    /// The file the model was read from, or the label given for text or a dict.
    #[getter]
    fn source(&self) -> String {
        self.inner.source.clone()
    }
    /// Span length, support to support (m).
    #[getter]
    fn length_m(&self) -> f64 {
        self.inner.conductor.length_m
    }
    /// Mass per unit length (kg/m).
    #[getter]
    fn mass_per_length_kg_m(&self) -> f64 {
        self.inner.conductor.mass_per_length_kg_m
    }
    /// Tension (N); the horizontal tension at the supports with gravity.
    #[getter]
    fn tension_n(&self) -> f64 {
        self.inner.conductor.tension_n
    }
    /// Bending stiffness EI as the engine uses it (N m²).
    #[getter]
    fn flexural_rigidity_nm2(&self) -> f64 {
        self.inner.conductor.flexural_rigidity_nm2
    }
    /// Axial stiffness EA (N), or None when the model gives none.
    #[getter]
    fn axial_rigidity_n(&self) -> Option<f64> {
        self.inner.conductor.axial_rigidity_n
    }
    /// Outer diameter (m), or None.
    #[getter]
    fn diameter_m(&self) -> Option<f64> {
        self.inner.conductor.diameter_m
    }
    /// Left support: "pinned" or "clamped".
    #[getter]
    fn left(&self) -> &'static str {
        self.inner.left.as_str()
    }
    /// Right support: "pinned" or "clamped".
    #[getter]
    fn right(&self) -> &'static str {
        self.inner.right.as_str()
    }
    /// Gravitational acceleration of `[gravity]` (m/s²), or None for a taut span.
    #[getter]
    fn gravity_m_s2(&self) -> Option<f64> {
        self.inner.gravity.as_ref().map(|g| g.g_m_s2)
    }
    /// The devices as in the model document: a list of dicts.
    #[getter]
    fn attachments(&self, py: Python<'_>) -> PyResult<Py<PyList>> {
        self.list_of_dicts(py, "attachments")
    }
    /// The harmonic point forces as in the model document: a list of dicts.
    #[getter]
    fn forces(&self, py: Python<'_>) -> PyResult<Py<PyList>> {
        self.list_of_dicts(py, "forces")
    }
    /// Total conductor mass between the supports (kg).
    #[getter]
    fn span_mass_kg(&self) -> f64 {
        self.inner.span_mass_kg()
    }

    /// Natural modes: the lowest `count` (default 12) or every mode in `band = (f_lo, f_hi)`
    /// Hz, certified by Sylvester inertia counts (`spanfe modes`). `solver`: "auto",
    /// "dense" or "lanczos". With `shapes=True`, each mode's w(x) at `stations` evenly
    /// spaced points (both supports included), scaled to a peak of +1.
    #[pyo3(signature = (count = None, band = None, solver = "auto", shapes = false, stations = 401))]
    fn modes(
        &self,
        py: Python<'_>,
        count: Option<i64>,
        band: Option<(f64, f64)>,
        solver: &str,
        shapes: bool,
        stations: i64,
    ) -> PyResult<crate::modes::ModalResult> {
        crate::modes::run(py, &self.inner, count, band, solver, shapes, stations)
    }

    /// The Aeolian severity (needs an `[aeolian]` table; `spanfe aeolian`): at each wind
    /// speed the locked-in mode, the energy balance's amplitude and powers, the clamp strain
    /// and stresses, per device configuration, with the life over the site's wind. Returns
    /// an `AeolianResult` (`result["bare"]` a `SeverityCurve` of numpy arrays,
    /// `.to_dict()` the CLI's JSON).
    fn aeolian(&self, py: Python<'_>) -> PyResult<crate::aeolian::AeolianResult> {
        crate::aeolian::run(py, &self.inner)
    }

    /// The sagged static state under gravity (needs `[gravity]`; `spanfe static`): sag,
    /// slope and tension at `stations` evenly spaced points, devices, reactions.
    #[pyo3(signature = (stations = 101))]
    fn r#static(&self, py: Python<'_>, stations: i64) -> PyResult<crate::dynamics::StaticResult> {
        crate::dynamics::run_static(py, &self.inner, stations)
    }

    /// Steady-state response to the model's forces at `frequency` Hz (default: the forces'
    /// own, when they share one), at `stations` points (`spanfe harmonic`).
    #[pyo3(signature = (frequency = None, stations = 101))]
    fn harmonic(
        &self,
        py: Python<'_>,
        frequency: Option<f64>,
        stations: i64,
    ) -> PyResult<crate::dynamics::HarmonicResult> {
        crate::dynamics::run_harmonic(py, &self.inner, frequency, stations)
    }

    /// Frequency response at f0, f0 + df, … ≤ f1 (Hz) at each probe position (m; default
    /// each force position), every attachment and absorber (`spanfe sweep`). Ctrl-C stops
    /// it between chunks of frequencies.
    #[pyo3(signature = (f0, f1, df, probes = None))]
    fn sweep(
        &self,
        py: Python<'_>,
        f0: f64,
        f1: f64,
        df: f64,
        probes: Option<Vec<f64>>,
    ) -> PyResult<crate::dynamics::SweepResult> {
        crate::dynamics::run_sweep(py, &self.inner, f0, f1, df, probes)
    }

    /// Time integration from rest for `duration` s under the model's forces, devices with
    /// `motion` moving (`spanfe transient`). `dt` (s) defaults to ≥ 20 steps per period of
    /// max(1.5 f, 150 Hz); `scheme` "newmark" (`beta`, `gamma`) or "generalized-alpha"
    /// (`rho_inf`); `zeta_fit = (f1, f2)` Hz; `robot_update` "woodbury" or "refactor".
    #[pyo3(signature = (duration, dt = None, probes = None, scheme = "newmark", beta = None,
        gamma = None, rho_inf = None, rms_periods = None, stations = None, every = None,
        zeta_fit = None, robot_update = "woodbury"))]
    #[allow(clippy::too_many_arguments)]
    fn transient(
        &self,
        py: Python<'_>,
        duration: f64,
        dt: Option<f64>,
        probes: Option<Vec<f64>>,
        scheme: &str,
        beta: Option<f64>,
        gamma: Option<f64>,
        rho_inf: Option<f64>,
        rms_periods: Option<i64>,
        stations: Option<i64>,
        every: Option<i64>,
        zeta_fit: Option<(f64, f64)>,
        robot_update: &str,
    ) -> PyResult<crate::dynamics::TransientResult> {
        crate::dynamics::run_transient(
            py,
            &self.inner,
            crate::dynamics::TransientArgs {
                duration,
                dt,
                probes,
                scheme,
                beta,
                gamma,
                rho_inf,
                rms_periods,
                stations,
                every,
                zeta_fit,
                robot_update,
            },
        )
    }

    /// The robot's simulated antinode search (`spanfe track`): one `TrackRun` per strategy
    /// ("hill", "scan", "parabolic", or "all"). `start`, `step`, `region` in m; `frequency`
    /// in Hz (default the first force's); `margin`, `noise` in m/s²; `robot` the attachment
    /// name (default "robot", else the first).
    #[pyo3(signature = (strategy = "all", start = None, frequency = None, robot = None,
        step = 0.0875, margin = 0.2, region = None, noise = 0.0, seed = 1, max_steps = 400))]
    #[allow(clippy::too_many_arguments)]
    fn track(
        &self,
        py: Python<'_>,
        strategy: &str,
        start: Option<f64>,
        frequency: Option<f64>,
        robot: Option<String>,
        step: f64,
        margin: f64,
        region: Option<(f64, f64)>,
        noise: f64,
        seed: u64,
        max_steps: i64,
    ) -> PyResult<Vec<crate::studies::TrackRun>> {
        crate::studies::run_track(
            py,
            &self.inner,
            crate::studies::TrackArgs {
                strategy: strategy.to_string(),
                start,
                frequency,
                robot,
                step,
                margin,
                region,
                noise,
                seed,
                max_steps,
            },
        )
    }

    fn __repr__(&self) -> String {
        let c = &self.inner.conductor;
        format!(
            "Model({:?}: L = {} m, T = {} N, m = {} kg/m, EI = {:.6} N m², {}–{}, {} attachment(s), {} force(s){})",
            self.inner.name,
            c.length_m,
            c.tension_n,
            c.mass_per_length_kg_m,
            c.flexural_rigidity_nm2,
            self.inner.left.as_str(),
            self.inner.right.as_str(),
            self.inner.attachments.len(),
            self.inner.forces.len(),
            if self.inner.gravity.is_some() { ", gravity" } else { "" }
        )
    }
}

impl Model {
    fn append(&self, key: &str, item: &Bound<'_, PyDict>) -> PyResult<Model> {
        let source = self.inner.source.clone();
        let mut table = self.table.clone();
        let index = match table.get(key) {
            Some(toml::Value::Array(a)) => a.len(),
            _ => 0,
        };
        let value = toml::Value::Table(dict_to_toml(
            item,
            &source,
            &format!("{key}[{}]", index + 1),
        )?);
        match table
            .entry(key)
            .or_insert_with(|| toml::Value::Array(Vec::new()))
        {
            toml::Value::Array(a) => a.push(value),
            _ => return Err(arg_err(key, "is not a list in the model")),
        }
        self.derived(table)
    }
}
