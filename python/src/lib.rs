//! Python bindings of spanfe: the `spanfe._spanfe` extension module behind the `spanfe`
//! package. Every analysis calls the same library function as the matching CLI command, so
//! the numbers are the CLI's to the bit; solves run with the GIL released.

// pyo3's generated glue for `PyResult` returns trips this lint on every method
#![allow(clippy::useless_conversion)]

mod aeolian;
mod convert;
mod dynamics;
mod model;
mod modes;
mod studies;

use pyo3::prelude::*;

/// Runs every configuration of a parameter study file (`spanfe study PATH`); `shard=(k, n)`
/// runs the k-th of n deterministic slices. Returns a `StudyResult` (`.to_pandas()` for a
/// DataFrame). Checks for Ctrl-C between chunks of configurations.
#[pyfunction]
#[pyo3(signature = (path, shard = None))]
fn study(
    py: Python<'_>,
    path: &Bound<'_, PyAny>,
    shard: Option<(i64, i64)>,
) -> PyResult<studies::StudyResult> {
    let path: String = py
        .import("os")?
        .getattr("fspath")?
        .call1((path,))?
        .extract()?;
    studies::run_study(py, &path, shard)
}

/// Fits effective tension T (N) and bending stiffness EI (N m²) — and EA (N) with gravity —
/// to measured natural frequencies (`spanfe fit MODEL --measured FILE`).
///
/// `measured`: a measured-data file (path), its TOML text, a list of frequencies (Hz) for
/// modes 1, 2, …, a list of (n, frequency) pairs, or a dict {n: frequency}. `parameters`:
/// names among "tension", "flexural_rigidity", "axial_rigidity" (default the first two).
/// `bounds`: {"tension": [lo, hi], ...} when the measurements are given as numbers.
#[pyfunction]
#[pyo3(signature = (model, measured, parameters = None, bounds = None))]
fn fit(
    py: Python<'_>,
    model: &model::Model,
    measured: &Bound<'_, PyAny>,
    parameters: Option<Vec<String>>,
    bounds: Option<&Bound<'_, pyo3::types::PyDict>>,
) -> PyResult<studies::FitResult> {
    studies::run_fit(py, model, measured, parameters, bounds)
}

#[pymodule]
fn _spanfe(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("InputError", py.get_type::<convert::InputError>())?;
    m.add("SolveError", py.get_type::<convert::SolveError>())?;
    m.add_class::<model::Model>()?;
    m.add_class::<modes::ModalResult>()?;
    m.add_class::<modes::Mode>()?;
    m.add_class::<dynamics::StaticResult>()?;
    m.add_class::<dynamics::HarmonicResult>()?;
    m.add_class::<dynamics::SweepResult>()?;
    m.add_class::<dynamics::TransientResult>()?;
    m.add_class::<studies::StudyResult>()?;
    m.add_class::<studies::TrackRun>()?;
    m.add_class::<studies::FitResult>()?;
    m.add_class::<aeolian::AeolianResult>()?;
    m.add_class::<aeolian::SeverityCurve>()?;
    m.add_function(wrap_pyfunction!(study, m)?)?;
    m.add_function(wrap_pyfunction!(fit, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
