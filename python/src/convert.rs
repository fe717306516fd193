//! Conversions at the language boundary: engine errors to Python exceptions, Python values
//! to TOML (so every model goes through the one checking reader), JSON and TOML to Python,
//! and vectors to numpy arrays.

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2};
use pyo3::exceptions::{PyImportError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use pyo3::IntoPyObjectExt;
use spanfe::error::Error;

pyo3::create_exception!(
    spanfe,
    InputError,
    PyValueError,
    "Bad input: a model, a measured-data or study file, or an argument. The message is one \
     line, `file: key: reason`; the parts are the attributes `file`, `key` and `reason`."
);
pyo3::create_exception!(
    spanfe,
    SolveError,
    PyRuntimeError,
    "A computation that could not deliver a trustworthy answer (singular system, no \
     convergence, fewer modes than counted). The attribute `reason` says what failed."
);

/// The label of errors in the arguments of a Python call (the CLI says `command line`).
pub const ARGUMENTS: &str = "arguments";

/// The Python exception of an engine error, with its parts as attributes.
pub fn py_err(e: impl Into<Error>) -> PyErr {
    let e: Error = e.into();
    Python::attach(|py| match &e {
        Error::Input(i) => {
            let err = InputError::new_err(e.to_string());
            let v = err.value(py);
            // attributes help programs that branch on the key; failure to set them is not
            // worth hiding the error itself
            let _ = v.setattr("file", &i.file);
            let _ = v.setattr("key", &i.key);
            let _ = v.setattr("reason", &i.reason);
            err
        }
        Error::Solve(s) => {
            let err = SolveError::new_err(e.to_string());
            let _ = err.value(py).setattr("reason", &s.reason);
            err
        }
        // an output that could not be written (the CLI's exit 1): Python's own I/O error
        Error::Output(_) => pyo3::exceptions::PyOSError::new_err(e.to_string()),
    })
}

/// An [`InputError`] about the argument `key` of a Python call.
pub fn arg_err(key: &str, reason: impl Into<String>) -> PyErr {
    py_err(spanfe::error::InputError::new(ARGUMENTS, key, reason))
}

/// A Python value as TOML, for the model reader; `at` is the dotted key for messages.
pub fn to_toml(v: &Bound<'_, PyAny>, file: &str, at: &str) -> PyResult<toml::Value> {
    let bad = |what: String| py_err(spanfe::error::InputError::new(file, at, what));
    if v.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(v.extract()?));
    }
    if v.is_instance_of::<PyInt>() {
        return v
            .extract::<i64>()
            .map(toml::Value::Integer)
            .map_err(|_| bad("integer out of range".into()));
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(v.extract()?));
    }
    if let Ok(s) = v.cast::<PyString>() {
        return Ok(toml::Value::String(s.extract::<String>()?));
    }
    if let Ok(d) = v.cast::<PyDict>() {
        return Ok(toml::Value::Table(dict_to_toml(d, file, at)?));
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() || v.hasattr("tolist")? {
        // numpy arrays and scalars come through `tolist()` as plain Python values
        let plain = if v.hasattr("tolist")? {
            v.call_method0("tolist")?
        } else {
            v.clone()
        };
        if plain.is_instance_of::<PyList>() || plain.is_instance_of::<PyTuple>() {
            let mut out = Vec::new();
            // entries numbered from 1, as the model reader numbers them
            for (i, item) in plain.try_iter()?.enumerate() {
                out.push(to_toml(&item?, file, &format!("{at}[{}]", i + 1))?);
            }
            return Ok(toml::Value::Array(out));
        }
        return to_toml(&plain, file, at);
    }
    let type_name = v.get_type().name()?.to_string();
    Err(bad(format!(
        "expected a number, string, boolean, dict or list (got a {type_name})"
    )))
}

/// A Python dict as a TOML table (string keys only).
pub fn dict_to_toml(d: &Bound<'_, PyDict>, file: &str, at: &str) -> PyResult<toml::Table> {
    let mut t = toml::Table::new();
    for (k, v) in d.iter() {
        let key: String = k.extract().map_err(|_| {
            py_err(spanfe::error::InputError::new(
                file,
                at,
                "keys must be strings",
            ))
        })?;
        if v.is_none() {
            // None means "not given", as an absent key in a file
            continue;
        }
        let path = if at.is_empty() {
            key.clone()
        } else {
            format!("{at}.{key}")
        };
        t.insert(key, to_toml(&v, file, &path)?);
    }
    Ok(t)
}

/// A TOML value as plain Python data.
pub fn toml_to_py(py: Python<'_>, v: &toml::Value) -> PyResult<Py<PyAny>> {
    Ok(match v {
        toml::Value::String(s) => s.into_py_any(py)?,
        toml::Value::Integer(i) => i.into_py_any(py)?,
        toml::Value::Float(x) => x.into_py_any(py)?,
        toml::Value::Boolean(b) => b.into_py_any(py)?,
        toml::Value::Datetime(d) => d.to_string().into_py_any(py)?,
        toml::Value::Array(a) => {
            let items = a
                .iter()
                .map(|x| toml_to_py(py, x))
                .collect::<PyResult<Vec<_>>>()?;
            PyList::new(py, items)?.into_any().unbind()
        }
        toml::Value::Table(t) => table_to_py(py, t)?.into_any().unbind(),
    })
}

/// A TOML table as a Python dict.
pub fn table_to_py<'py>(py: Python<'py>, t: &toml::Table) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (k, v) in t {
        d.set_item(k, toml_to_py(py, v)?)?;
    }
    Ok(d)
}

/// A JSON value as plain Python data (numbers keep their exact f64 bits).
pub fn json_to_py(py: Python<'_>, v: &serde_json::Value) -> PyResult<Py<PyAny>> {
    use serde_json::Value;
    Ok(match v {
        Value::Null => py.None(),
        Value::Bool(b) => b.into_py_any(py)?,
        Value::Number(n) => match (n.as_i64(), n.as_u64()) {
            (Some(i), _) => i.into_py_any(py)?,
            (None, Some(u)) => u.into_py_any(py)?,
            _ => n.as_f64().unwrap_or(0.0).into_py_any(py)?,
        },
        Value::String(s) => s.into_py_any(py)?,
        Value::Array(a) => {
            let items = a
                .iter()
                .map(|x| json_to_py(py, x))
                .collect::<PyResult<Vec<_>>>()?;
            PyList::new(py, items)?.into_any().unbind()
        }
        Value::Object(o) => {
            let d = PyDict::new(py);
            for (k, x) in o {
                d.set_item(k, json_to_py(py, x)?)?;
            }
            d.into_any().unbind()
        }
    })
}

/// A float vector as a 1-d numpy array.
pub fn arr(py: Python<'_>, v: Vec<f64>) -> Py<PyArray1<f64>> {
    v.into_pyarray(py).unbind()
}

/// An integer vector as a 1-d numpy array of int64.
pub fn arr_i(py: Python<'_>, v: Vec<i64>) -> Py<PyArray1<i64>> {
    v.into_pyarray(py).unbind()
}

/// A complex vector as a 1-d numpy array of complex128.
pub fn arr_c(py: Python<'_>, v: &[spanfe::banded::C64]) -> Py<PyArray1<numpy::Complex64>> {
    v.iter()
        .map(|c| numpy::Complex64::new(c.re, c.im))
        .collect::<Vec<_>>()
        .into_pyarray(py)
        .unbind()
}

/// A (rows, columns) array from a function of the indices.
pub fn arr2(
    py: Python<'_>,
    rows: usize,
    cols: usize,
    f: impl Fn(usize, usize) -> f64,
) -> Py<PyArray2<f64>> {
    Array2::from_shape_fn((rows, cols), |(i, j)| f(i, j))
        .into_pyarray(py)
        .unbind()
}

/// A complex (rows, columns) array from a function of the indices.
pub fn arr2_c(
    py: Python<'_>,
    rows: usize,
    cols: usize,
    f: impl Fn(usize, usize) -> spanfe::banded::C64,
) -> Py<PyArray2<numpy::Complex64>> {
    Array2::from_shape_fn((rows, cols), |(i, j)| {
        let c = f(i, j);
        numpy::Complex64::new(c.re, c.im)
    })
    .into_pyarray(py)
    .unbind()
}

/// `pandas.DataFrame(columns)`, pandas imported only when asked for.
pub fn data_frame(py: Python<'_>, columns: &Bound<'_, PyDict>) -> PyResult<Py<PyAny>> {
    let pd = py.import("pandas").map_err(|_| {
        PyImportError::new_err(
            "to_pandas() needs pandas, which is not installed: pip install pandas",
        )
    })?;
    Ok(pd.call_method1("DataFrame", (columns,))?.unbind())
}
