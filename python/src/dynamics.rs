//! `Model.static`, `Model.harmonic`, `Model.sweep` and `Model.transient`: the library jobs
//! that `spanfe static`, `harmonic`, `sweep` and `transient` run, with the same defaults and
//! checks, their results as numpy arrays.

use crate::convert::{arg_err, arr, arr2, arr2_c, arr_c, data_frame, py_err};
use numpy::prelude::*;
use numpy::{Complex64, PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use spanfe::harmonic::{self, Harmonic};
use spanfe::model::Model;
use spanfe::statics::{self, closed_form, StaticSettings};
use spanfe::transient::{self, RobotUpdate, Scheme, Transient};

/// Largest number of stations accepted (as the CLI's `--stations`).
const MAX_STATIONS: i64 = 1_000_000;

/// Frequencies solved between two checks for Ctrl-C in a sweep.
const SWEEP_CHUNK: usize = 64;

fn stations_arg(stations: i64) -> PyResult<usize> {
    if !(2..=MAX_STATIONS).contains(&stations) {
        return Err(arg_err(
            "stations",
            format!(
                "expected 2 to {MAX_STATIONS} stations, both supports included (got {stations})"
            ),
        ));
    }
    Ok(stations as usize)
}

// ---------------------------------------------------------------------------- static

/// The sagged static state of a model with `[gravity]` (as `spanfe static`): sag positive
/// downwards from the chord between the supports.
#[pyclass(module = "spanfe", frozen, get_all)]
pub struct StaticResult {
    /// Model title.
    pub model: String,
    /// Horizontal positions of the stations (m, shape (s,)).
    pub x_m: Py<PyArray1<f64>>,
    /// Sag at the stations (m, shape (s,)).
    pub sag_m: Py<PyArray1<f64>>,
    /// Slope dw/dx at the stations (shape (s,)).
    pub slope: Py<PyArray1<f64>>,
    /// Axial tension at the stations (N, shape (s,)).
    pub tension_n: Py<PyArray1<f64>>,
    /// Sag at midspan (m).
    pub midspan_sag_m: f64,
    /// Largest sag (m) and where it is (m).
    pub max_sag_m: f64,
    /// Position of the largest sag (m).
    pub max_sag_position_m: f64,
    /// Largest sag over the span length.
    pub sag_to_span: f64,
    /// Horizontal tension H (N).
    pub horizontal_tension_n: f64,
    /// Largest axial tension in the span (N).
    pub max_tension_n: f64,
    /// Weight of conductor and devices (N).
    pub weight_n: f64,
    /// Unstretched conductor length (m).
    pub unstretched_length_m: f64,
    /// Arc length of the sagged conductor (m).
    pub arc_length_m: f64,
    /// Axial stiffness EA used (N).
    pub axial_rigidity_n: f64,
    /// Gravitational acceleration (m/s²).
    pub g_m_s2: f64,
    /// Irvine's parameter λ² of the bare conductor at H.
    pub irvine_lambda_squared: f64,
    /// Parabolic midspan sag m g L²/(8H) of the bare conductor (m).
    pub parabolic_midspan_sag_m: f64,
    /// Catenary midspan sag of the bare conductor (m).
    pub catenary_midspan_sag_m: f64,
    /// Per device: `name`, `position_m`, `horizontal_position_m`, `sag_m`, `slope`,
    /// `slope_rad`, `tension_n` (N), `weight_n` (N), `absorber_static_extension_m`.
    pub attachments: Py<PyList>,
    /// `{"left"|"right": {"horizontal_n", "vertical_n", "moment_nm"}}` (N, N m).
    pub reactions: Py<PyDict>,
    /// Newton iterations in all, load steps, final residual.
    pub iterations: usize,
    /// Load steps taken.
    pub load_steps: usize,
    /// Final relative residual of the Newton solve.
    pub residual: f64,
}

#[pymethods]
impl StaticResult {
    /// The profile: x_m, sag_m, slope, tension_n per station (needs pandas).
    fn to_pandas(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let c = PyDict::new(py);
        c.set_item("x_m", &self.x_m)?;
        c.set_item("sag_m", &self.sag_m)?;
        c.set_item("slope", &self.slope)?;
        c.set_item("tension_n", &self.tension_n)?;
        data_frame(py, &c)
    }

    fn __repr__(&self) -> String {
        format!(
            "StaticResult({:?}: midspan sag {:.6} m, max sag {:.6} m at {:.4} m, H = {} N, {} Newton iteration(s))",
            self.model, self.midspan_sag_m, self.max_sag_m, self.max_sag_position_m,
            self.horizontal_tension_n, self.iterations
        )
    }
}

/// Runs the static solve as `spanfe static` does.
pub fn run_static(py: Python<'_>, model: &Model, stations: i64) -> PyResult<StaticResult> {
    let stations = stations_arg(stations)?;
    statics::requirements(model).map_err(py_err)?;
    let (state, profile) = py
        .detach(|| {
            let choice = statics::static_mesh(model);
            let state = statics::solve(model, choice.mesh.clone(), &StaticSettings::default())?;
            let l = model.conductor.length_m;
            let profile: Vec<_> = (0..stations)
                .map(|i| state.at_horizontal(l * i as f64 / (stations - 1) as f64))
                .collect();
            Ok::<_, spanfe::error::Error>((state, profile))
        })
        .map_err(py_err)?;
    let c = &model.conductor;
    let (m, l, h, g) = (
        c.mass_per_length_kg_m,
        c.length_m,
        c.tension_n,
        state.g_m_s2,
    );
    let attachments = PyList::empty(py);
    for (i, a) in model.attachments.iter().enumerate() {
        let p = state.attachment(i);
        let o = PyDict::new(py);
        o.set_item("name", &a.name)?;
        o.set_item("position_m", a.position_m)?;
        o.set_item("horizontal_position_m", p.x_m)?;
        o.set_item("sag_m", p.sag_m)?;
        o.set_item("slope", p.slope)?;
        o.set_item("slope_rad", p.slope.atan())?;
        o.set_item("tension_n", p.tension_n)?;
        o.set_item("weight_n", state.devices[i].weight_n)?;
        if let Some(ab) = &a.absorber {
            o.set_item(
                "absorber_static_extension_m",
                ab.mass_kg * g / ab.stiffness_n_m,
            )?;
        }
        attachments.append(o)?;
    }
    let reactions = PyDict::new(py);
    for (side, r) in ["left", "right"].iter().zip(&state.reactions) {
        let o = PyDict::new(py);
        o.set_item("horizontal_n", r.horizontal_n)?;
        o.set_item("vertical_n", r.vertical_n)?;
        o.set_item("moment_nm", r.moment_nm)?;
        reactions.set_item(side, o)?;
    }
    let max = state.max_sag();
    let col = |f: &dyn Fn(&statics::StaticPoint) -> f64| profile.iter().map(f).collect();
    Ok(StaticResult {
        model: model.name.clone(),
        x_m: arr(py, col(&|p| p.x_m)),
        sag_m: arr(py, col(&|p| p.sag_m)),
        slope: arr(py, col(&|p| p.slope)),
        tension_n: arr(py, col(&|p| p.tension_n)),
        midspan_sag_m: state.midspan_sag_m(),
        max_sag_m: max.sag_m,
        max_sag_position_m: max.x_m,
        sag_to_span: max.sag_m / l,
        horizontal_tension_n: state.horizontal_tension_n,
        max_tension_n: state.max_tension().tension_n,
        weight_n: state.total_weight_n,
        unstretched_length_m: state.unstretched_length_m(),
        arc_length_m: state.arc_length_m(),
        axial_rigidity_n: state.section.axial_rigidity_n,
        g_m_s2: g,
        irvine_lambda_squared: closed_form::irvine_lambda_squared(
            m,
            g,
            l,
            h,
            state.section.axial_rigidity_n,
        ),
        parabolic_midspan_sag_m: closed_form::parabolic_sag_m(m, g, l, h),
        catenary_midspan_sag_m: closed_form::catenary_sag_m(m, g, l, h),
        attachments: attachments.unbind(),
        reactions: reactions.unbind(),
        iterations: state.iterations,
        load_steps: state.load_steps,
        residual: state.final_residual(),
    })
}

// -------------------------------------------------------------------------- harmonic

/// The steady state under the model's forces at one frequency (as `spanfe harmonic`):
/// w(t) = amplitude_m · sin(2π f t + phase_rad), phases relative to the forces.
#[pyclass(module = "spanfe", frozen, get_all)]
pub struct HarmonicResult {
    /// Model title.
    pub model: String,
    /// Frequency solved at (Hz).
    pub frequency_hz: f64,
    /// 2πf (rad/s).
    pub omega_rad_s: f64,
    /// Stations, both supports included (m, shape (s,)).
    pub x_m: Py<PyArray1<f64>>,
    /// Complex amplitude w at the stations (m, complex128, shape (s,)).
    pub displacement_m: Py<PyArray1<Complex64>>,
    /// Peak amplitude |w| (m, shape (s,)).
    pub amplitude_m: Py<PyArray1<f64>>,
    /// Phase of w (rad, shape (s,)).
    pub phase_rad: Py<PyArray1<f64>>,
    /// RMS displacement |w|/√2 (m, shape (s,)).
    pub rms_displacement_m: Py<PyArray1<f64>>,
    /// RMS acceleration ω²|w|/√2 (m/s², shape (s,)).
    pub rms_acceleration_m_s2: Py<PyArray1<f64>>,
    /// Per device: `name`, `position_m`, `amplitude_m`, `phase_rad`, `rms_displacement_m`,
    /// `rms_acceleration_m_s2`, and with an absorber `absorber_amplitude_m`,
    /// `absorber_phase_rad`; `absorber_power_w` (W, 0 without an absorber).
    pub attachments: Py<PyList>,
    /// Mean power put in by the forces (W).
    pub input_power_w: f64,
    /// Mean power dissipated in the conductor (W).
    pub conductor_power_w: f64,
    /// Mean power dissipated in the absorbers (W).
    pub absorber_power_total_w: f64,
    /// Conductor plus absorbers (W); equals the input to solver precision.
    pub dissipated_power_w: f64,
    /// How the damping enters, in words.
    pub damping: String,
    /// Elements of the mesh.
    pub elements: usize,
    /// Unknowns of the system.
    pub dofs: usize,
}

#[pymethods]
impl HarmonicResult {
    /// One row per station: x_m, amplitude_m, phase_rad, rms_displacement_m,
    /// rms_acceleration_m_s2 (needs pandas).
    fn to_pandas(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let c = PyDict::new(py);
        c.set_item("x_m", &self.x_m)?;
        c.set_item("amplitude_m", &self.amplitude_m)?;
        c.set_item("phase_rad", &self.phase_rad)?;
        c.set_item("rms_displacement_m", &self.rms_displacement_m)?;
        c.set_item("rms_acceleration_m_s2", &self.rms_acceleration_m_s2)?;
        data_frame(py, &c)
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let a = self.amplitude_m.bind(py).to_vec()?;
        let peak = a.iter().copied().fold(0.0, f64::max);
        Ok(format!(
            "HarmonicResult({:?} at {} Hz: {} stations, peak |w| {:.6e} m, input {:.6e} W)",
            self.model,
            self.frequency_hz,
            a.len(),
            peak,
            self.input_power_w
        ))
    }
}

/// Runs the harmonic job as `spanfe harmonic` does.
pub fn run_harmonic(
    py: Python<'_>,
    model: &Model,
    frequency: Option<f64>,
    stations: i64,
) -> PyResult<HarmonicResult> {
    let stations = stations_arg(stations)?;
    if let Some(f) = frequency {
        if !(f.is_finite() && f > 0.0) {
            return Err(arg_err(
                "frequency",
                format!("expected a frequency > 0 in Hz (got {f})"),
            ));
        }
    }
    harmonic::require_forces(model).map_err(py_err)?;
    let f = match frequency {
        Some(f) => f,
        None => {
            let f0 = model.forces[0].frequency_hz;
            if model.forces.iter().any(|x| x.frequency_hz != f0) {
                return Err(arg_err(
                    "frequency",
                    "missing: the model's forces have different frequencies; give the one to solve at",
                ));
            }
            f0
        }
    };
    let (sys, r, damping, elements) = py
        .detach(|| {
            let (choice, sys) = harmonic::discretise(model, f)?;
            let (r, damping) = {
                let h = Harmonic::new(model, &sys)?;
                (h.response(f, stations)?, h.damping().describe())
            };
            Ok::<_, spanfe::error::Error>((sys, r, damping, choice.mesh.elements()))
        })
        .map_err(py_err)?;
    let w2 = r.omega().powi(2);
    let attachments = PyList::empty(py);
    for a in &r.attachments {
        let o = PyDict::new(py);
        o.set_item("name", &a.name)?;
        o.set_item("position_m", a.position_m)?;
        o.set_item("amplitude_m", a.conductor.abs())?;
        o.set_item("phase_rad", a.conductor.arg())?;
        o.set_item(
            "rms_displacement_m",
            a.conductor.abs() / std::f64::consts::SQRT_2,
        )?;
        o.set_item(
            "rms_acceleration_m_s2",
            w2 * a.conductor.abs() / std::f64::consts::SQRT_2,
        )?;
        if let Some(y) = a.absorber {
            o.set_item("absorber_amplitude_m", y.abs())?;
            o.set_item("absorber_phase_rad", y.arg())?;
        }
        o.set_item("absorber_power_w", a.absorber_power_w.unwrap_or(0.0))?;
        attachments.append(o)?;
    }
    Ok(HarmonicResult {
        model: model.name.clone(),
        frequency_hz: r.frequency_hz,
        omega_rad_s: r.omega(),
        x_m: arr(py, r.stations_m.clone()),
        displacement_m: arr_c(py, &r.stations),
        amplitude_m: arr(py, r.amplitude_m()),
        phase_rad: arr(py, r.phase_rad()),
        rms_displacement_m: arr(py, r.rms_displacement_m()),
        rms_acceleration_m_s2: arr(py, r.rms_acceleration_m_s2()),
        attachments: attachments.unbind(),
        input_power_w: r.input_power_w,
        conductor_power_w: r.conductor_power_w,
        absorber_power_total_w: r.absorber_power_w(),
        dissipated_power_w: r.dissipated_power_w(),
        damping,
        elements,
        dofs: sys.len(),
    })
}

// ----------------------------------------------------------------------------- sweep

/// The frequency response over a grid (as `spanfe sweep`); arrays are (frequencies,
/// probes) or (frequencies, attachments).
#[pyclass(module = "spanfe", frozen, get_all)]
pub struct SweepResult {
    /// Model title.
    pub model: String,
    /// The frequencies (Hz, shape (F,)).
    pub frequencies_hz: Py<PyArray1<f64>>,
    /// Probe positions (m, shape (P,)).
    pub probes_m: Py<PyArray1<f64>>,
    /// Complex amplitude w at each probe (m, complex128, shape (F, P)).
    pub response_m: Py<PyArray2<Complex64>>,
    /// |w| at each probe (m, shape (F, P)).
    pub amplitude_m: Py<PyArray2<f64>>,
    /// Phase of w at each probe (rad, shape (F, P)).
    pub phase_rad: Py<PyArray2<f64>>,
    /// Attachment names, in model order (length A).
    pub attachment_names: Py<PyList>,
    /// |w| of the conductor under each attachment (m, shape (F, A)).
    pub attachment_amplitude_m: Py<PyArray2<f64>>,
    /// |y| of each absorber mass (m, shape (F, A); 0 for a device without absorber).
    pub absorber_amplitude_m: Py<PyArray2<f64>>,
    /// Mean power into each absorber (W, shape (F, A); 0 without absorber).
    pub absorber_power_w: Py<PyArray2<f64>>,
    /// Mean power put in by the forces (W, shape (F,)).
    pub input_power_w: Py<PyArray1<f64>>,
    /// How the damping enters, in words.
    pub damping: String,
    /// Elements of the mesh.
    pub elements: usize,
}

#[pymethods]
impl SweepResult {
    /// One row per frequency: frequency_hz, amplitude and phase at each probe
    /// (`probe_{x}_amplitude_m`, `probe_{x}_phase_rad`), input_power_w (needs pandas).
    fn to_pandas(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let c = PyDict::new(py);
        c.set_item("frequency_hz", &self.frequencies_hz)?;
        let probes = self.probes_m.bind(py).to_vec()?;
        let amp = self.amplitude_m.bind(py);
        let phase = self.phase_rad.bind(py);
        for (j, x) in probes.iter().enumerate() {
            let col = pyo3::types::PySlice::full(py);
            c.set_item(
                format!("probe_{x}_amplitude_m"),
                amp.as_any().get_item((col.clone(), j))?,
            )?;
            c.set_item(
                format!("probe_{x}_phase_rad"),
                phase.as_any().get_item((col, j))?,
            )?;
        }
        c.set_item("input_power_w", &self.input_power_w)?;
        data_frame(py, &c)
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let f = self.frequencies_hz.bind(py).to_vec()?;
        Ok(format!(
            "SweepResult({:?}: {} frequencies {}–{} Hz, {} probe(s))",
            self.model,
            f.len(),
            f.first().copied().unwrap_or(0.0),
            f.last().copied().unwrap_or(0.0),
            self.probes_m.bind(py).len()
        ))
    }
}

/// Runs the sweep as `spanfe sweep` does, checking for Ctrl-C between chunks.
pub fn run_sweep(
    py: Python<'_>,
    model: &Model,
    f0: f64,
    f1: f64,
    df: f64,
    probes: Option<Vec<f64>>,
) -> PyResult<SweepResult> {
    let freqs = harmonic::frequency_grid(f0, f1, df)
        .map_err(|reason| arg_err(if f1 <= f0 { "f1" } else { "df" }, reason))?;
    harmonic::require_forces(model).map_err(py_err)?;
    let length = model.conductor.length_m;
    let mut probes = probes.unwrap_or_default();
    for &x in &probes {
        if !(0.0..=length).contains(&x) {
            return Err(arg_err(
                "probes",
                format!("expected positions in m within the span, 0 ≤ x ≤ {length} (got {x})"),
            ));
        }
    }
    if probes.is_empty() {
        for f in &model.forces {
            if !probes.contains(&f.position_m) {
                probes.push(f.position_m);
            }
        }
    }
    let f_max = *freqs.last().expect("a grid has a point");
    let (choice, sys) = py
        .detach(|| harmonic::discretise(model, f_max))
        .map_err(py_err)?;
    let h = py.detach(|| Harmonic::new(model, &sys)).map_err(py_err)?;
    let mut points = Vec::with_capacity(freqs.len());
    for chunk in freqs.chunks(SWEEP_CHUNK) {
        let s = py.detach(|| h.sweep(chunk, &probes)).map_err(py_err)?;
        points.extend(s.points);
        py.check_signals()?;
    }
    let (nf, np, na) = (points.len(), probes.len(), model.attachments.len());
    let names: Vec<&str> = model.attachments.iter().map(|a| a.name.as_str()).collect();
    Ok(SweepResult {
        model: model.name.clone(),
        frequencies_hz: arr(py, points.iter().map(|p| p.frequency_hz).collect()),
        probes_m: arr(py, probes.clone()),
        response_m: arr2_c(py, nf, np, |i, j| points[i].probes[j]),
        amplitude_m: arr2(py, nf, np, |i, j| points[i].probes[j].abs()),
        phase_rad: arr2(py, nf, np, |i, j| points[i].probes[j].arg()),
        attachment_names: PyList::new(py, names)?.unbind(),
        attachment_amplitude_m: arr2(py, nf, na, |i, j| points[i].attachments[j].abs()),
        absorber_amplitude_m: arr2(py, nf, na, |i, j| {
            points[i].absorbers[j].map_or(0.0, |y| y.abs())
        }),
        absorber_power_w: arr2(py, nf, na, |i, j| {
            points[i].absorber_power_w[j].unwrap_or(0.0)
        }),
        input_power_w: arr(py, points.iter().map(|p| p.input_power_w).collect()),
        damping: h.damping().describe(),
        elements: choice.mesh.elements(),
    })
}

// ------------------------------------------------------------------------- transient

/// Time integration from rest under the model's forces (as `spanfe transient`); histories
/// are (steps recorded, probes).
#[pyclass(module = "spanfe", frozen, get_all)]
pub struct TransientResult {
    /// Model title.
    pub model: String,
    /// Scheme: "newmark" or "generalized-alpha".
    pub scheme: String,
    /// Time step (s).
    pub dt_s: f64,
    /// Steps taken.
    pub steps: usize,
    /// Recorded times (s, shape (S,)).
    pub time_s: Py<PyArray1<f64>>,
    /// Probe positions (m, shape (P,)).
    pub probes_m: Py<PyArray1<f64>>,
    /// Displacement at the probes (m, shape (S, P)).
    pub displacement_m: Py<PyArray2<f64>>,
    /// Velocity at the probes (m/s, shape (S, P)).
    pub velocity_m_s: Py<PyArray2<f64>>,
    /// Acceleration at the probes (m/s², shape (S, P)).
    pub acceleration_m_s2: Py<PyArray2<f64>>,
    /// RMS displacement at each probe over the RMS window (m, shape (P,)).
    pub rms_displacement_m: Py<PyArray1<f64>>,
    /// Amplitude of the forcing-frequency component at each probe (m, shape (P,)).
    pub amplitude_m: Py<PyArray1<f64>>,
    /// Its phase (rad, shape (P,)).
    pub phase_rad: Py<PyArray1<f64>>,
    /// Per device: `name`, `moving`, `position_m` (array over time if moving),
    /// `conductor_m` (array, m), and with an absorber `absorber_stroke_m` (array, m),
    /// `rms_stroke_m`, `peak_stroke_m`.
    pub attachments: Py<PyList>,
    /// `kinetic_j`, `strain_j`, `input_work_j`, `dissipated_j`, `residual_j`: arrays (J,
    /// shape (S,)).
    pub energy: Py<PyDict>,
    /// Stations of the RMS profile (m, shape (s,)).
    pub profile_x_m: Py<PyArray1<f64>>,
    /// RMS displacement along the span over the window (m, shape (s,)).
    pub profile_rms_m: Py<PyArray1<f64>>,
    /// Frequency of the RMS window and fundamental (Hz).
    pub rms_frequency_hz: f64,
    /// Damping as applied in the time domain, in words.
    pub damping: String,
    /// Warnings (under-resolved forcing, …).
    pub warnings: Py<PyList>,
}

#[pymethods]
impl TransientResult {
    /// One row per recorded time: time_s and the displacement at each probe
    /// (`probe_{x}_m`) (needs pandas).
    fn to_pandas(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        let c = PyDict::new(py);
        c.set_item("time_s", &self.time_s)?;
        let probes = self.probes_m.bind(py).to_vec()?;
        for (j, x) in probes.iter().enumerate() {
            let col = pyo3::types::PySlice::full(py);
            c.set_item(
                format!("probe_{x}_m"),
                self.displacement_m.bind(py).as_any().get_item((col, j))?,
            )?;
        }
        data_frame(py, &c)
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        Ok(format!(
            "TransientResult({:?}: {} steps of {:.4e} s ({}), {} probe(s))",
            self.model,
            self.steps,
            self.dt_s,
            self.scheme,
            self.probes_m.bind(py).len()
        ))
    }
}

/// The scheme of the transient's arguments, checked as `spanfe transient` checks them.
fn scheme(
    name: &str,
    beta: Option<f64>,
    gamma: Option<f64>,
    rho_inf: Option<f64>,
) -> PyResult<Scheme> {
    let s = match name {
        "newmark" => {
            if rho_inf.is_some() {
                return Err(arg_err(
                    "rho_inf",
                    "belongs to scheme=\"generalized-alpha\"",
                ));
            }
            Scheme::Newmark {
                beta: beta.unwrap_or(0.25),
                gamma: gamma.unwrap_or(0.5),
            }
        }
        "generalized-alpha" => {
            if beta.is_some() || gamma.is_some() {
                let k = if beta.is_some() { "beta" } else { "gamma" };
                return Err(arg_err(
                    k,
                    "belongs to scheme=\"newmark\" (generalized-α takes rho_inf)",
                ));
            }
            Scheme::GeneralizedAlpha {
                rho_inf: rho_inf.unwrap_or(transient::DEFAULT_RHO_INF),
            }
        }
        other => {
            return Err(arg_err(
                "scheme",
                format!("expected newmark or generalized-alpha (got '{other}')"),
            ))
        }
    };
    let key = match s {
        Scheme::Newmark { .. } if gamma.is_some() && beta.is_none() => "gamma",
        Scheme::Newmark { .. } => "beta",
        Scheme::GeneralizedAlpha { .. } => "rho_inf",
    };
    s.check().map_err(|r| arg_err(key, r))?;
    Ok(s)
}

/// Arguments of `Model.transient`, as the CLI's options.
pub struct TransientArgs<'a> {
    /// Length of the run (s).
    pub duration: f64,
    /// Time step (s), or the default.
    pub dt: Option<f64>,
    /// Probe positions (m), or each force position.
    pub probes: Option<Vec<f64>>,
    /// Scheme name.
    pub scheme: &'a str,
    /// Newmark β.
    pub beta: Option<f64>,
    /// Newmark γ.
    pub gamma: Option<f64>,
    /// Generalized-α spectral radius.
    pub rho_inf: Option<f64>,
    /// Forcing periods of the RMS window.
    pub rms_periods: Option<i64>,
    /// Stations of the RMS profile.
    pub stations: Option<i64>,
    /// Record every k-th step.
    pub every: Option<i64>,
    /// Frequencies (Hz) between which ζ is fitted as Rayleigh damping.
    pub zeta_fit: Option<(f64, f64)>,
    /// "woodbury" or "refactor".
    pub robot_update: &'a str,
}

fn positive_int(name: &str, v: Option<i64>) -> PyResult<Option<usize>> {
    match v {
        None => Ok(None),
        Some(n) if n > 0 => Ok(Some(n as usize)),
        Some(n) => Err(arg_err(
            name,
            format!("expected a positive integer (got {n})"),
        )),
    }
}

fn positive(name: &str, what: &str, v: Option<f64>) -> PyResult<Option<f64>> {
    match v {
        Some(x) if !(x.is_finite() && x > 0.0) => {
            Err(arg_err(name, format!("expected {what} (got {x})")))
        }
        _ => Ok(v),
    }
}

/// Runs the transient job as `spanfe transient` does (one solve: not interruptible).
pub fn run_transient(
    py: Python<'_>,
    model: &Model,
    a: TransientArgs<'_>,
) -> PyResult<TransientResult> {
    let duration = positive("duration", "a duration > 0 in s", Some(a.duration))?.expect("given");
    let dt = positive("dt", "a time step > 0 in s", a.dt)?;
    let scheme = scheme(a.scheme, a.beta, a.gamma, a.rho_inf)?;
    let robot_update = match a.robot_update {
        "woodbury" => RobotUpdate::Woodbury,
        "refactor" => RobotUpdate::Refactor,
        other => {
            return Err(arg_err(
                "robot_update",
                format!("expected woodbury or refactor (got '{other}')"),
            ))
        }
    };
    if let Some((f1, f2)) = a.zeta_fit {
        if !(f1.is_finite() && f2.is_finite() && f1 > 0.0 && f2 >= f1) {
            return Err(arg_err(
                "zeta_fit",
                format!("expected (f1, f2) in Hz with 0 < f1 ≤ f2 (got ({f1}, {f2}))"),
            ));
        }
    }
    let mut probes = a.probes.unwrap_or_default();
    if let Some(x) = probes.iter().find(|x| !x.is_finite()) {
        return Err(arg_err(
            "probes",
            format!("expected positions in m (got {x})"),
        ));
    }
    let mut settings = transient::Settings::new(duration);
    settings.scheme = scheme;
    settings.dt_s = dt;
    settings.rms_periods =
        positive_int("rms_periods", a.rms_periods)?.unwrap_or(transient::DEFAULT_RMS_PERIODS);
    settings.stations =
        positive_int("stations", a.stations)?.unwrap_or(transient::DEFAULT_STATIONS);
    settings.every = positive_int("every", a.every)?;
    settings.zeta_fit_hz = a.zeta_fit;
    settings.robot_update = robot_update;
    if probes.is_empty() {
        for f in &model.forces {
            if !probes.contains(&f.position_m) {
                probes.push(f.position_m);
            }
        }
    }
    settings.probes_m = probes;
    let (run, warnings, damping, scheme_name, rms_f) = py
        .detach(|| {
            let job = Transient::new(model, &settings)?;
            let run = job.run()?;
            Ok::<_, spanfe::error::Error>((
                run,
                job.warnings(),
                job.damping().describe(),
                job.scheme().name(),
                job.plan().rms_frequency_hz,
            ))
        })
        .map_err(py_err)?;
    let s = run.time_s.len();
    let p = run.probes.len();
    let hist = |f: &dyn Fn(&transient::ProbeHistory) -> &Vec<f64>| {
        arr2(py, s, p, |i, j| f(&run.probes[j])[i])
    };
    let attachments = PyList::empty(py);
    for d in &run.devices {
        let o = PyDict::new(py);
        o.set_item("name", &d.name)?;
        o.set_item("moving", d.moving)?;
        if d.moving {
            o.set_item("position_m", arr(py, d.position_m.clone()))?;
        } else {
            o.set_item("position_m", d.position_m.first().copied().unwrap_or(0.0))?;
        }
        o.set_item("conductor_m", arr(py, d.conductor_m.clone()))?;
        if let Some(st) = &d.stroke_m {
            o.set_item("absorber_stroke_m", arr(py, st.clone()))?;
            o.set_item("rms_stroke_m", d.rms_stroke_m)?;
            o.set_item("peak_stroke_m", d.peak_stroke_m)?;
        }
        attachments.append(o)?;
    }
    let e = &run.energy;
    let energy = PyDict::new(py);
    energy.set_item("kinetic_j", arr(py, e.kinetic_j.clone()))?;
    energy.set_item("strain_j", arr(py, e.strain_j.clone()))?;
    energy.set_item("input_work_j", arr(py, e.input_work_j.clone()))?;
    energy.set_item("dissipated_j", arr(py, e.dissipated_j.clone()))?;
    energy.set_item("residual_j", arr(py, e.residual_j()))?;
    Ok(TransientResult {
        model: model.name.clone(),
        scheme: scheme_name.to_string(),
        dt_s: run.dt_s,
        steps: run.steps,
        time_s: arr(py, run.time_s.clone()),
        probes_m: arr(py, run.probes.iter().map(|q| q.position_m).collect()),
        displacement_m: hist(&|q| &q.displacement_m),
        velocity_m_s: hist(&|q| &q.velocity_m_s),
        acceleration_m_s2: hist(&|q| &q.acceleration_m_s2),
        rms_displacement_m: arr(py, run.probes.iter().map(|q| q.rms_m).collect()),
        amplitude_m: arr(
            py,
            run.probes.iter().map(|q| q.fundamental_m.abs()).collect(),
        ),
        phase_rad: arr(
            py,
            run.probes.iter().map(|q| q.fundamental_m.arg()).collect(),
        ),
        attachments: attachments.unbind(),
        energy: energy.unbind(),
        profile_x_m: arr(py, run.profile.x_m.clone()),
        profile_rms_m: arr(py, run.profile.rms_m.clone()),
        rms_frequency_hz: rms_f,
        damping,
        warnings: PyList::new(py, warnings)?.unbind(),
    })
}
