//! `Model.aeolian()`: the Aeolian severity of `spanfe aeolian MODEL`, from the same library
//! call, so its numbers are the CLI's JSON to the bit.

use crate::convert::{arr, arr_i, data_frame, py_err};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use spanfe::aeolian::severity::{self, Configuration, Row};
use spanfe::model::Model;

/// One device configuration's severity curve: one entry per wind speed in every array
/// (shape (v,)), and the life over the site's wind.
#[pyclass(module = "spanfe", frozen, get_all)]
pub struct SeverityCurve {
    /// `bare`, `dampers`, `robot` or `robot-at-antinode`.
    pub name: String,
    /// What is on the span.
    pub description: String,
    /// Miner's damage per year (None without a site wind distribution).
    pub damage_per_year: Option<f64>,
    /// 1/damage (years; None without a wind distribution or without damage).
    pub life_years: Option<f64>,
    /// Wind speed V (m/s).
    pub wind_speed_m_s: Py<PyArray1<f64>>,
    /// Strouhal frequency S·V/D (Hz).
    pub strouhal_hz: Py<PyArray1<f64>>,
    /// Locked-in natural frequency (Hz).
    pub frequency_hz: Py<PyArray1<f64>>,
    /// Rank of the locked-in mode in the spectrum.
    pub n: Py<PyArray1<i64>>,
    /// Largest antinode amplitude (m, zero to peak).
    pub y_max_m: Py<PyArray1<f64>>,
    /// y_max/D.
    pub y_max_over_d: Py<PyArray1<f64>>,
    /// Wind input over the span (W).
    pub wind_power_w: Py<PyArray1<f64>>,
    /// Conductor self-damping over the span (W).
    pub self_damping_power_w: Py<PyArray1<f64>>,
    /// All devices' dissipation (W).
    pub device_power_w: Py<PyArray1<f64>>,
    /// Y_b at x_b from the worse clamp (m, zero to peak).
    pub y_b_m: Py<PyArray1<f64>>,
    /// Outer-wire bending strain amplitude at the worse clamp (µε, zero to peak).
    pub clamp_strain_microstrain: Py<PyArray1<f64>>,
    /// E_wire × that strain (MPa).
    pub clamp_stress_mpa: Py<PyArray1<f64>>,
    /// Poffenberger–Swart stress amplitude from Y_b (MPa): the fatigue stress.
    pub poffenberger_swart_mpa: Py<PyArray1<f64>>,
    /// Peak-to-peak strain over 150 µε.
    pub strain_pp_over_150: Py<PyArray1<f64>>,
    /// Poffenberger–Swart stress over the endurance limit.
    pub stress_over_endurance_limit: Py<PyArray1<f64>>,
    /// Poffenberger–Swart stress over the safe border line at 5·10⁸ cycles.
    pub stress_over_safe_border_5e8: Py<PyArray1<f64>>,
    /// Per wind speed: False when the balance lies outside the wind curve's data.
    pub wind_curve_in_range: Py<PyList>,
    /// Per wind speed: the robot's position (m) in the robot configurations, else None.
    pub robot_position_m: Py<PyList>,
    /// The rows as dicts with the keys of `spanfe aeolian --format json`
    /// (`configurations[].rows[]`), each device's share under `devices`.
    pub rows: Py<PyList>,
}

/// The column names of [`SeverityCurve::to_pandas`], in order.
const COLUMNS: [&str; 18] = [
    "wind_speed_m_s",
    "strouhal_hz",
    "frequency_hz",
    "n",
    "y_max_m",
    "y_max_over_d",
    "wind_power_w",
    "self_damping_power_w",
    "device_power_w",
    "y_b_m",
    "clamp_strain_microstrain",
    "clamp_stress_mpa",
    "poffenberger_swart_mpa",
    "strain_pp_over_150",
    "stress_over_endurance_limit",
    "stress_over_safe_border_5e8",
    "wind_curve_in_range",
    "robot_position_m",
];

#[pymethods]
impl SeverityCurve {
    /// One row per wind speed, the array attributes as columns (needs pandas).
    fn to_pandas(slf: &Bound<'_, Self>) -> PyResult<Py<PyAny>> {
        let py = slf.py();
        let c = PyDict::new(py);
        for key in COLUMNS {
            c.set_item(key, slf.getattr(key)?)?;
        }
        data_frame(py, &c)
    }

    fn __len__(&self, py: Python<'_>) -> usize {
        self.rows.bind(py).len()
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        let life = self
            .life_years
            .map_or("no life".to_string(), |y| format!("life {y:.4e} years"));
        format!(
            "SeverityCurve({:?}: {} wind speeds, {life})",
            self.name,
            self.rows.bind(py).len()
        )
    }
}

/// The Aeolian severity of a model with an `[aeolian]` table, one curve per device
/// configuration (as `spanfe aeolian`).
#[pyclass(module = "spanfe", frozen, get_all)]
pub struct AeolianResult {
    /// Model title.
    pub model: String,
    /// The wind-power curve used.
    pub wind_power: String,
    /// The self-damping law used.
    pub self_damping: String,
    /// Safe border line class ("single" | "multi").
    pub fatigue_class: String,
    /// Statements about how the numbers were made.
    pub notes: Vec<String>,
    /// The curves, in the order of the `[aeolian] configurations`.
    pub configurations: Vec<Py<SeverityCurve>>,
}

#[pymethods]
impl AeolianResult {
    /// The curve of configuration `name` (`bare`, `dampers`, `robot`, `robot-at-antinode`);
    /// KeyError when the result has none of that name.
    fn __getitem__(&self, py: Python<'_>, name: &str) -> PyResult<Py<SeverityCurve>> {
        self.configurations
            .iter()
            .find(|c| c.get().name == name)
            .map(|c| c.clone_ref(py))
            .ok_or_else(|| pyo3::exceptions::PyKeyError::new_err(name.to_string()))
    }

    fn __len__(&self) -> usize {
        self.configurations.len()
    }

    /// The result as `spanfe aeolian --format json` writes it (plain dicts and lists).
    fn to_dict(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let d = PyDict::new(py);
        d.set_item("model", &self.model)?;
        d.set_item("wind_power", &self.wind_power)?;
        d.set_item("self_damping", &self.self_damping)?;
        d.set_item("fatigue_class", &self.fatigue_class)?;
        d.set_item("notes", &self.notes)?;
        let configurations = PyList::empty(py);
        for c in &self.configurations {
            let c = c.get();
            let o = PyDict::new(py);
            o.set_item("name", &c.name)?;
            o.set_item("description", &c.description)?;
            o.set_item("damage_per_year", c.damage_per_year)?;
            o.set_item("life_years", c.life_years)?;
            // copies, so that editing the dict leaves the result as it was
            let rows = PyList::empty(py);
            for r in c.rows.bind(py).iter() {
                rows.append(py.import("copy")?.call_method1("deepcopy", (r,))?)?;
            }
            o.set_item("rows", rows)?;
            configurations.append(o)?;
        }
        d.set_item("configurations", configurations)?;
        Ok(d.into_any().unbind())
    }

    fn __repr__(&self) -> String {
        let names: Vec<&str> = self
            .configurations
            .iter()
            .map(|c| c.get().name.as_str())
            .collect();
        format!(
            "AeolianResult({:?}: {}; {}, {})",
            self.model,
            names.join(", "),
            self.wind_power,
            self.self_damping
        )
    }
}

/// One row as the CLI's JSON object.
fn row_dict<'py>(py: Python<'py>, r: &Row) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("wind_speed_m_s", r.wind_speed_m_s)?;
    d.set_item("strouhal_hz", r.strouhal_hz)?;
    d.set_item("frequency_hz", r.frequency_hz)?;
    d.set_item("n", r.n)?;
    d.set_item("y_max_m", r.y_max_m)?;
    d.set_item("y_max_over_d", r.y_max_over_d)?;
    d.set_item("wind_power_w", r.wind_power_w)?;
    d.set_item("self_damping_power_w", r.self_damping_power_w)?;
    d.set_item("device_power_w", r.device_power_w)?;
    let devices = PyList::empty(py);
    for dev in &r.devices {
        let o = PyDict::new(py);
        o.set_item("name", &dev.name)?;
        o.set_item("position_m", dev.position_m)?;
        o.set_item("power_w", dev.power_w)?;
        devices.append(o)?;
    }
    d.set_item("devices", devices)?;
    d.set_item("y_b_m", r.y_b_m)?;
    d.set_item("clamp_strain_microstrain", r.clamp_strain_microstrain)?;
    d.set_item("clamp_stress_mpa", r.clamp_stress_mpa)?;
    d.set_item("poffenberger_swart_mpa", r.poffenberger_swart_mpa)?;
    d.set_item("strain_pp_over_150", r.strain_ratio)?;
    d.set_item("stress_over_endurance_limit", r.endurance_ratio)?;
    d.set_item("stress_over_safe_border_5e8", r.safe_border_ratio)?;
    d.set_item("wind_curve_in_range", r.wind_in_range)?;
    d.set_item("robot_position_m", r.robot_position_m)?;
    Ok(d)
}

fn curve(py: Python<'_>, c: &Configuration) -> PyResult<SeverityCurve> {
    let col = |f: fn(&Row) -> f64| arr(py, c.rows.iter().map(f).collect());
    let rows = PyList::empty(py);
    for r in &c.rows {
        rows.append(row_dict(py, r)?)?;
    }
    Ok(SeverityCurve {
        name: c.name.clone(),
        description: c.description.clone(),
        damage_per_year: c.damage_per_year,
        life_years: c.life_years,
        wind_speed_m_s: col(|r| r.wind_speed_m_s),
        strouhal_hz: col(|r| r.strouhal_hz),
        frequency_hz: col(|r| r.frequency_hz),
        n: arr_i(py, c.rows.iter().map(|r| r.n as i64).collect()),
        y_max_m: col(|r| r.y_max_m),
        y_max_over_d: col(|r| r.y_max_over_d),
        wind_power_w: col(|r| r.wind_power_w),
        self_damping_power_w: col(|r| r.self_damping_power_w),
        device_power_w: col(|r| r.device_power_w),
        y_b_m: col(|r| r.y_b_m),
        clamp_strain_microstrain: col(|r| r.clamp_strain_microstrain),
        clamp_stress_mpa: col(|r| r.clamp_stress_mpa),
        poffenberger_swart_mpa: col(|r| r.poffenberger_swart_mpa),
        strain_pp_over_150: col(|r| r.strain_ratio),
        stress_over_endurance_limit: col(|r| r.endurance_ratio),
        stress_over_safe_border_5e8: col(|r| r.safe_border_ratio),
        wind_curve_in_range: PyList::new(py, c.rows.iter().map(|r| r.wind_in_range))?.unbind(),
        robot_position_m: PyList::new(py, c.rows.iter().map(|r| r.robot_position_m))?.unbind(),
        rows: rows.unbind(),
    })
}

/// Runs the severity job as `spanfe aeolian` does, the GIL released while it solves.
pub fn run(py: Python<'_>, model: &Model) -> PyResult<AeolianResult> {
    let s = py.detach(|| severity::analyse(model)).map_err(py_err)?;
    let configurations = s
        .configurations
        .iter()
        .map(|c| Py::new(py, curve(py, c)?))
        .collect::<PyResult<Vec<_>>>()?;
    Ok(AeolianResult {
        model: model.name.clone(),
        wind_power: s.wind,
        self_damping: s.damping,
        fatigue_class: s.fatigue_class,
        notes: s.notes,
        configurations,
    })
}
