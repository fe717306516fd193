//! What a run is asked for ([`Settings`]) and the time grid and mesh fixed before it starts
//! ([`Plan`], [`plan`], [`mesh_for`]).

use super::{
    RobotUpdate, Scheme, AEOLIAN_UPPER_HZ, DEFAULT_RMS_PERIODS, DEFAULT_STATIONS,
    DESIGN_FORCE_FACTOR, MAX_SAMPLES, MAX_STEPS, MESH_TO_TIME_ERROR, MIN_STEPS_PER_PERIOD,
};
use crate::error::InputError;
use crate::mesh::{self, MeshChoice};
use crate::model::Model;
use std::f64::consts::PI;

/// What to run and what to record.
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    /// The time-stepping scheme (default: average acceleration).
    pub scheme: Scheme,
    /// Length of the run (s).
    pub duration_s: f64,
    /// Time step (s); `None` for the default (see the module docs).
    pub dt_s: Option<f64>,
    /// Positions (m) whose displacement, velocity and acceleration are recorded.
    pub probes_m: Vec<f64>,
    /// Stations of the RMS profile, evenly spaced, both supports included (≥ 2).
    pub stations: usize,
    /// Forcing periods (of the lowest forcing frequency) at the end of the run over which
    /// RMS values and the fundamental are taken.
    pub rms_periods: usize,
    /// Store every `every`-th step; `None` keeps at most [`MAX_SAMPLES`] samples.
    pub every: Option<usize>,
    /// Frequencies (Hz) the modal ratio is made exact at; `None` for the forcing range.
    pub zeta_fit_hz: Option<(f64, f64)>,
    /// How moving devices update the effective matrix.
    pub robot_update: RobotUpdate,
}

impl Settings {
    /// Defaults for a run of `duration_s` seconds.
    pub fn new(duration_s: f64) -> Self {
        Self {
            scheme: Scheme::default(),
            duration_s,
            dt_s: None,
            probes_m: Vec::new(),
            stations: DEFAULT_STATIONS,
            rms_periods: DEFAULT_RMS_PERIODS,
            every: None,
            zeta_fit_hz: None,
            robot_update: RobotUpdate::default(),
        }
    }
}

/// The time grid of a run, fixed before meshing.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// Time step (s).
    pub dt_s: f64,
    /// Number of steps.
    pub steps: usize,
    /// Highest frequency the step and mesh are designed for (Hz).
    pub design_frequency_hz: f64,
    /// Stride of the stored samples (steps).
    pub every: usize,
    /// Frequency whose periods the RMS window counts (Hz): the lowest forcing frequency.
    pub rms_frequency_hz: f64,
    /// Steps in the RMS window (the last ones of the run).
    pub window_steps: usize,
    /// Things the user should know about the grid.
    pub warnings: Vec<String>,
}

impl Plan {
    /// Steps per period of `f_hz` (Hz).
    pub fn steps_per_period(&self, f_hz: f64) -> f64 {
        1.0 / (f_hz * self.dt_s)
    }
}

pub(super) fn cli_error(key: &str, reason: impl Into<String>) -> InputError {
    InputError::new("command line", key, reason)
}

/// The design frequency of a transient of `model` (Hz): max(1.5 f_force,max, 150 Hz).
pub fn design_frequency_hz(model: &Model) -> f64 {
    model
        .forces
        .iter()
        .map(|f| DESIGN_FORCE_FACTOR * f.frequency_hz)
        .fold(AEOLIAN_UPPER_HZ, f64::max)
}

/// The default time step (s): at least [`MIN_STEPS_PER_PERIOD`] steps per period of the
/// design frequency, and a whole number of steps per period of the lowest forcing frequency.
pub fn default_dt_s(model: &Model) -> f64 {
    let fd = design_frequency_hz(model);
    match model.forces.iter().map(|f| f.frequency_hz).reduce(f64::min) {
        Some(f) => {
            let k = (MIN_STEPS_PER_PERIOD as f64 * fd / f - 1e-9).ceil();
            1.0 / (f * k)
        }
        None => 1.0 / (MIN_STEPS_PER_PERIOD as f64 * fd),
    }
}

/// Checks `settings` against `model` and fixes the time grid.
///
/// # Errors
/// An [`InputError`] (on the command-line option concerned, or the model's `forces`) for a
/// model without forces, a bad scheme, duration, step, stride, window or probe.
pub fn plan(model: &Model, settings: &Settings) -> Result<Plan, InputError> {
    if model.forces.is_empty() {
        return Err(InputError::new(
            &model.source,
            "forces",
            "missing: a transient needs at least one [[forces]] entry (position, amplitude, frequency)",
        ));
    }
    settings
        .scheme
        .check()
        .map_err(|r| cli_error("--scheme", r))?;
    let duration = settings.duration_s;
    if !(duration.is_finite() && duration > 0.0) {
        return Err(cli_error(
            "--duration",
            format!("expected a duration > 0 in s (got {duration})"),
        ));
    }
    let dt = match settings.dt_s {
        Some(dt) if dt.is_finite() && dt > 0.0 && dt <= duration => dt,
        Some(dt) => {
            return Err(cli_error(
                "--dt",
                format!("expected a step 0 < DT ≤ the duration {duration} s (got {dt})"),
            ))
        }
        None => default_dt_s(model),
    };
    let steps_f = (duration / dt * (1.0 + 1e-12)).floor();
    if steps_f > MAX_STEPS as f64 {
        return Err(cli_error(
            "--dt",
            format!("{steps_f} steps exceed the limit of {MAX_STEPS}: use a larger step or a shorter run"),
        ));
    }
    let steps = (steps_f as usize).max(1);
    let length = model.conductor.length_m;
    for &x in &settings.probes_m {
        if !(x.is_finite() && (0.0..=length).contains(&x)) {
            return Err(cli_error(
                "--probe",
                format!("expected a position in m within the span, 0 ≤ X ≤ {length} (got {x})"),
            ));
        }
    }
    if settings.stations < 2 {
        return Err(cli_error(
            "--stations",
            format!("expected at least 2 stations (got {})", settings.stations),
        ));
    }
    let every = match settings.every {
        Some(0) => return Err(cli_error("--every", "expected a positive integer")),
        Some(k) => k,
        None => steps.div_ceil(MAX_SAMPLES).max(1),
    };
    let f_low = model
        .forces
        .iter()
        .map(|f| f.frequency_hz)
        .fold(f64::INFINITY, f64::min);
    let f_high = model
        .forces
        .iter()
        .map(|f| f.frequency_hz)
        .fold(0.0, f64::max);
    let mut warnings = Vec::new();
    let per_high = 1.0 / (f_high * dt);
    if per_high < MIN_STEPS_PER_PERIOD as f64 {
        let e = settings
            .scheme
            .spectral(2.0 * PI * f_high * dt)
            .period_ratio
            .map_or("undefined".to_string(), |r| format!("{:.2e}", r - 1.0));
        warnings.push(format!(
            "dt = {dt} s under-resolves the {f_high} Hz forcing: {per_high:.1} steps per period (< {MIN_STEPS_PER_PERIOD}); \
             relative period error there {e}; use dt ≤ {:.3e} s",
            1.0 / (MIN_STEPS_PER_PERIOD as f64 * f_high)
        ));
    }
    let periods = settings.rms_periods;
    if periods == 0 {
        return Err(cli_error("--rms-periods", "expected a positive integer"));
    }
    let window_s = periods as f64 / f_low;
    if window_s > duration * (1.0 + 1e-9) {
        return Err(cli_error(
            "--rms-periods",
            format!(
                "{periods} periods of {f_low} Hz ({window_s:.6} s) exceed the duration {duration} s"
            ),
        ));
    }
    let window_exact = window_s / dt;
    let window_steps = (window_exact.round() as usize).clamp(1, steps);
    if (window_exact - window_exact.round()).abs() > 1e-6 * window_exact {
        warnings.push(format!(
            "the RMS window of {periods} periods of {f_low} Hz is not a whole number of steps of {dt} s \
             ({window_exact:.3}); it is rounded to {window_steps} steps, which biases RMS values by up to ~1/{window_steps}"
        ));
    }
    Ok(Plan {
        dt_s: dt,
        steps,
        design_frequency_hz: design_frequency_hz(model),
        every,
        rms_frequency_hz: f_low,
        window_steps,
        warnings,
    })
}

/// `model` without its moving attachments: the part assembled into the fixed
/// [`System`](crate::fe::System).
pub fn fixed_part(model: &Model) -> Model {
    let mut m = model.clone();
    m.attachments.retain(|a| a.motion.is_none());
    m
}

/// The mesh of a transient of `model` on the time grid `plan`: [`mesh::choose`] at the
/// design frequency with a relative frequency tolerance of [`MESH_TO_TIME_ERROR`] times the
/// average-acceleration period error (2π f_d Δt)²/12 there, or the model's tolerance if
/// that is looser. Moving devices put no nodes; `[mesh] elements` overrides.
pub fn mesh_for(model: &Model, plan: &Plan) -> MeshChoice {
    let mut fixed = fixed_part(model);
    let wdt = 2.0 * PI * plan.design_frequency_hz * plan.dt_s;
    let time_error = wdt * wdt / 12.0;
    fixed.mesh.tolerance = model
        .mesh
        .tolerance
        .max(MESH_TO_TIME_ERROR * time_error)
        .min(0.01);
    mesh::choose(&fixed, plan.design_frequency_hz)
}
