//! `Model.modes`: the modal table ([`spanfe::modal_table::analyse`], as `spanfe modes`) as
//! numpy arrays, one `Mode` per row, and the inertia certificate.

use crate::convert::{arg_err, arr, arr_i, data_frame, json_to_py, py_err};
use numpy::prelude::*;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use spanfe::modal::{Method, Request, Settings};
use spanfe::modal_table::{self, ModalTable};
use spanfe::model::Model;

/// One natural mode: frequency, string and beam formulas, nodes, antinodes and loops.
#[pyclass(module = "spanfe", frozen, get_all)]
pub struct Mode {
    /// Rank in the whole spectrum (1 = lowest), also for a band request.
    pub n: usize,
    /// Natural frequency (Hz).
    pub frequency_hz: f64,
    /// Taut-string formula n/(2L)·√(T/m) (Hz), for a bare span; None otherwise.
    pub string_hz: Option<f64>,
    /// Tensioned-beam formula of a bare pinned span (Hz); None otherwise.
    pub beam_hz: Option<f64>,
    /// Interior zero crossings of the conductor's shape (m from the left support).
    pub nodes_m: Py<PyArray1<f64>>,
    /// Positions of the largest |w| of each loop (m).
    pub antinodes_m: Py<PyArray1<f64>>,
    /// Lengths of the loops between supports and nodes (m).
    pub loop_lengths_m: Py<PyArray1<f64>>,
    /// Modal mass of the shape scaled to a unit peak (kg).
    pub modal_mass_kg: f64,
    /// Estimated relative frequency error of the mesh at this mode.
    pub estimated_relative_error: f64,
    /// Normwise backward error of the eigenpair.
    pub residual: f64,
    /// Share of the strain energy in axial stretching (with gravity), else None.
    pub axial_energy_fraction: Option<f64>,
    /// Per attachment: `name`, `position_m`, `relative_amplitude` (w there over the peak)
    /// and, with an absorber, `absorber_relative_amplitude`.
    pub attachments: Py<PyList>,
    /// w(x) at `ModalResult.stations_m`, scaled to a peak of +1, when asked for.
    pub shape: Option<Py<PyArray1<f64>>>,
}

#[pymethods]
impl Mode {
    /// Number of loops (antinodes).
    #[getter]
    fn loops(&self, py: Python<'_>) -> usize {
        self.antinodes_m.bind(py).len()
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        format!(
            "Mode(n={}, frequency_hz={:.6}, loops={}, modal_mass_kg={:.6})",
            self.n,
            self.frequency_hz,
            self.loops(py),
            self.modal_mass_kg
        )
    }
}

/// The result of `Model.modes`: arrays over the modes (ascending frequency), the modes
/// themselves, and the Sylvester-inertia certificate that none is missing.
#[pyclass(module = "spanfe", frozen)]
pub struct ModalResult {
    /// Model title.
    #[pyo3(get)]
    pub model: String,
    /// Rank of each mode in the spectrum (int64, shape (k,)).
    #[pyo3(get)]
    pub n: Py<PyArray1<i64>>,
    /// Natural frequencies (Hz, shape (k,)).
    #[pyo3(get)]
    pub frequency_hz: Py<PyArray1<f64>>,
    /// Angular frequencies 2πf (rad/s, shape (k,)).
    #[pyo3(get)]
    pub omega_rad_s: Py<PyArray1<f64>>,
    /// Modal masses for unit-peak shapes (kg, shape (k,)).
    #[pyo3(get)]
    pub modal_mass_kg: Py<PyArray1<f64>>,
    /// Estimated relative frequency errors of the mesh (shape (k,)).
    #[pyo3(get)]
    pub estimated_relative_error: Py<PyArray1<f64>>,
    /// Normwise backward errors (shape (k,)).
    #[pyo3(get)]
    pub residual: Py<PyArray1<f64>>,
    /// The modes, as `Mode` objects.
    #[pyo3(get)]
    pub modes: Py<PyList>,
    /// `{"method", "certified", "band_hz", "modes_below_band", "modes_below_top",
    /// "expected", "returned"}`, as in `spanfe modes --format json`.
    #[pyo3(get)]
    pub certificate: Py<PyAny>,
    /// The mesh: `elements`, `max_element_length_m`, `automatic`, `design_frequency_hz`,
    /// `tolerance`, `estimated_max_relative_error`, `within_tolerance` (false when some mode's
    /// estimate exceeds the tolerance: the frequencies are not certified to it).
    #[pyo3(get)]
    pub mesh: Py<PyAny>,
    /// The eigen-solver: `method` ("dense" | "lanczos"), `slices`.
    #[pyo3(get)]
    pub solver: Py<PyAny>,
    /// Number of unknowns of the system.
    #[pyo3(get)]
    pub dofs: usize,
    /// Stations of the sampled shapes (m, shape (s,)), when `shapes=True`.
    #[pyo3(get)]
    pub stations_m: Option<Py<PyArray1<f64>>>,
    /// Mode shapes at the stations, each scaled to a peak of +1 (shape (k, s)), when
    /// `shapes=True`.
    #[pyo3(get)]
    pub shapes: Option<Py<PyArray2<f64>>>,
    doc: serde_json::Value,
}

#[pymethods]
impl ModalResult {
    /// The whole result as `spanfe modes --format json` prints it (dicts and lists).
    fn to_dict(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        json_to_py(py, &self.doc)
    }

    /// One row per mode: n, frequency_hz, omega_rad_s, string_hz, beam_hz, loops,
    /// modal_mass_kg, estimated_relative_error, residual, nodes_m, antinodes_m,
    /// loop_lengths_m (needs pandas).
    fn to_pandas(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let cols = PyDict::new(py);
        let modes = self.modes.bind(py);
        let field = |name: &str| -> PyResult<Py<PyList>> {
            let v = modes
                .iter()
                .map(|m| m.getattr(name).map(|x| x.unbind()))
                .collect::<PyResult<Vec<_>>>()?;
            Ok(PyList::new(py, v)?.unbind())
        };
        cols.set_item("n", &self.n)?;
        cols.set_item("frequency_hz", &self.frequency_hz)?;
        cols.set_item("omega_rad_s", &self.omega_rad_s)?;
        cols.set_item("string_hz", field("string_hz")?)?;
        cols.set_item("beam_hz", field("beam_hz")?)?;
        cols.set_item("loops", field("loops")?)?;
        cols.set_item("modal_mass_kg", &self.modal_mass_kg)?;
        cols.set_item("estimated_relative_error", &self.estimated_relative_error)?;
        cols.set_item("residual", &self.residual)?;
        for k in ["nodes_m", "antinodes_m", "loop_lengths_m"] {
            let v = modes
                .iter()
                .map(|m| m.getattr(k)?.call_method0("tolist").map(|x| x.unbind()))
                .collect::<PyResult<Vec<_>>>()?;
            cols.set_item(k, PyList::new(py, v)?)?;
        }
        data_frame(py, &cols)
    }

    fn __len__(&self, py: Python<'_>) -> usize {
        self.modes.bind(py).len()
    }

    fn __getitem__<'py>(&self, py: Python<'py>, i: isize) -> PyResult<Bound<'py, PyAny>> {
        self.modes.bind(py).as_any().get_item(i)
    }

    fn __iter__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        Ok(self.modes.bind(py).as_any().try_iter()?.into_any())
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let f = self.frequency_hz.bind(py).to_vec()?;
        let certified: bool = self.certificate.bind(py).get_item("certified")?.extract()?;
        let range = match (f.first(), f.last()) {
            (Some(a), Some(b)) => format!("{a:.4}–{b:.4} Hz"),
            _ => "none".to_string(),
        };
        Ok(format!(
            "ModalResult({:?}: {} mode(s), {range}, {} unknowns, {})",
            self.model,
            f.len(),
            self.dofs,
            if certified {
                "certified by Sylvester inertia"
            } else {
                "NOT certified"
            }
        ))
    }
}

/// The request of `modes(count=…, band=…)`, checked as the CLI checks `--count`/`--band`.
fn request(count: Option<i64>, band: Option<(f64, f64)>) -> PyResult<Request> {
    match (count, band) {
        (Some(_), Some(_)) => Err(arg_err("band", "give count or band, not both")),
        (Some(n), None) if n > 0 => Ok(Request::Lowest(n as usize)),
        (Some(n), None) => Err(arg_err(
            "count",
            format!("expected a positive integer (got {n})"),
        )),
        (None, Some((lo, hi))) => {
            if !(lo.is_finite() && hi.is_finite() && lo >= 0.0 && hi > lo) {
                return Err(arg_err(
                    "band",
                    format!("expected (f_lo, f_hi) in Hz with 0 ≤ f_lo < f_hi (got ({lo}, {hi}))"),
                ));
            }
            Ok(Request::Band {
                lo_hz: lo,
                hi_hz: hi,
            })
        }
        (None, None) => Ok(Request::Lowest(12)),
    }
}

/// Runs `modal_table::analyse` with the GIL released and packs the result.
pub fn run(
    py: Python<'_>,
    model: &Model,
    count: Option<i64>,
    band: Option<(f64, f64)>,
    solver: &str,
    shapes: bool,
    stations: i64,
) -> PyResult<ModalResult> {
    let request = request(count, band)?;
    let method = match solver {
        "auto" => Method::Auto,
        "dense" => Method::Dense,
        "lanczos" => Method::Lanczos,
        _ => {
            return Err(arg_err(
                "solver",
                format!("expected auto, dense or lanczos (got '{solver}')"),
            ))
        }
    };
    let settings = Settings {
        method,
        // the vectors are only read for `shapes`: without it none outlives its slice
        keep_vectors: shapes,
        ..Settings::default()
    };
    if shapes && !(2..=1_000_000).contains(&stations) {
        return Err(arg_err(
            "stations",
            format!("expected 2 to 1000000 stations, both supports included (got {stations})"),
        ));
    }
    let stations = stations as usize;
    let (table, sampled) = py
        .detach(|| {
            let table = modal_table::analyse(model, request, &settings)?;
            let sampled = shapes.then(|| sample_shapes(&table, stations));
            Ok::<_, spanfe::error::SolveError>((table, sampled))
        })
        .map_err(py_err)?;
    let doc = spanfe::report::modes_json(model, &table);
    let col = |f: &dyn Fn(&modal_table::ModeRow) -> f64| -> Vec<f64> {
        table.rows.iter().map(f).collect()
    };
    let mut modes = Vec::with_capacity(table.rows.len());
    for (i, r) in table.rows.iter().enumerate() {
        let devices = PyList::empty(py);
        for d in &r.devices {
            let o = PyDict::new(py);
            o.set_item("name", &d.name)?;
            o.set_item("position_m", d.position_m)?;
            o.set_item("relative_amplitude", d.relative_amplitude)?;
            if let Some(a) = d.absorber_relative_amplitude {
                o.set_item("absorber_relative_amplitude", a)?;
            }
            devices.append(o)?;
        }
        let shape = sampled.as_ref().map(|(_, w)| arr(py, w[i].clone()));
        modes.push(Py::new(
            py,
            Mode {
                n: r.n,
                frequency_hz: r.frequency_hz,
                string_hz: r.string_hz,
                beam_hz: r.beam_hz,
                nodes_m: arr(py, r.nodes_m.clone()),
                antinodes_m: arr(py, r.antinodes_m.clone()),
                loop_lengths_m: arr(py, r.loop_lengths_m.clone()),
                modal_mass_kg: r.modal_mass_kg,
                estimated_relative_error: r.estimated_error,
                residual: r.residual,
                axial_energy_fraction: r.axial_energy_fraction,
                attachments: devices.unbind(),
                shape,
            },
        )?);
    }
    let (stations_m, shapes) = match sampled {
        Some((x, w)) => {
            let k = w.len();
            let s = x.len();
            (
                Some(arr(py, x)),
                Some(crate::convert::arr2(py, k, s, |i, j| w[i][j])),
            )
        }
        None => (None, None),
    };
    Ok(ModalResult {
        model: model.name.clone(),
        n: arr_i(py, table.rows.iter().map(|r| r.n as i64).collect()),
        frequency_hz: arr(py, col(&|r| r.frequency_hz)),
        omega_rad_s: arr(py, col(&|r| 2.0 * std::f64::consts::PI * r.frequency_hz)),
        modal_mass_kg: arr(py, col(&|r| r.modal_mass_kg)),
        estimated_relative_error: arr(py, col(&|r| r.estimated_error)),
        residual: arr(py, col(&|r| r.residual)),
        modes: PyList::new(py, modes)?.unbind(),
        certificate: json_to_py(py, &doc["certificate"])?,
        mesh: json_to_py(py, &doc["mesh"])?,
        solver: json_to_py(py, &doc["solver"])?,
        dofs: table.dofs,
        stations_m,
        shapes,
        doc,
    })
}

/// Each mode's w at `stations` evenly spaced points, scaled so its peak is +1 (the exact
/// antinode extrema, not only the samples, set the scale, as in `spanfe modes --plot`).
fn sample_shapes(table: &ModalTable, stations: usize) -> (Vec<f64>, Vec<Vec<f64>>) {
    let mut x = Vec::new();
    let mut w = Vec::new();
    for u in &table.vectors {
        let pts = spanfe::shape::sample(&table.system, u, stations);
        let f = spanfe::shape::features(&table.system, u);
        let peak = f
            .antinode_values
            .iter()
            .chain(pts.iter().map(|p| &p.1))
            .fold(0.0f64, |a, &v| if v.abs() > a.abs() { v } else { a });
        let scale = if peak == 0.0 { 1.0 } else { 1.0 / peak };
        if x.is_empty() {
            x = pts.iter().map(|p| p.0).collect();
        }
        w.push(pts.iter().map(|p| p.1 * scale).collect());
    }
    if x.is_empty() {
        let l = table.system.mesh.length();
        x = (0..stations)
            .map(|i| l * i as f64 / (stations - 1) as f64)
            .collect();
    }
    (x, w)
}
