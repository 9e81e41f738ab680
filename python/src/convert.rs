//! NumPy in and out: the checks that turn a wrong shape or dtype into an
//! error naming the argument, and JSON values into Python objects.

use numpy::{PyArray1, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use serde_json::Value;

use crate::errors::input;

/// `value` as a C-contiguous float64 array: a float64 array as it is (no
/// copy), anything else through `numpy.asarray(value, dtype=float64)` when
/// its dtype is real (bool, integer or float); a complex, string or object
/// array, or what NumPy cannot read as numbers, is an error naming `name`.
pub fn float_array<'py>(name: &str, value: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    if let Ok(a) = value.cast::<PyArrayDyn<f64>>()
        && a.is_c_contiguous()
    {
        return Ok(a.clone());
    }
    let np = value.py().import("numpy")?;
    let array = np
        .call_method1("asarray", (value,))
        .map_err(|e| input(format!("{name} must be an array of real numbers: NumPy cannot read it ({e})")))?;
    let kind: String = array.getattr("dtype")?.getattr("kind")?.extract()?;
    if !matches!(kind.as_str(), "b" | "i" | "u" | "f") {
        let dtype = array.getattr("dtype")?.str()?;
        return Err(input(format!("{name} must be real numbers (a float64 array, or one NumPy converts to it), found dtype {dtype}")));
    }
    let converted = np.call_method1("ascontiguousarray", (array, np.getattr("float64")?))?;
    Ok(converted.cast_into::<PyArrayDyn<f64>>()?)
}

/// The shape of an array of `name` as text, for messages: `(3, 8)`.
pub fn shape_text(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => format!("({})", shape.iter().map(usize::to_string).collect::<Vec<_>>().join(", ")),
    }
}

/// The `N` numbers of a vector argument, whatever its array-like type, or an
/// error naming `name` and the shape it has.
pub fn vector<const N: usize>(name: &str, value: &Bound<'_, PyAny>) -> PyResult<[f64; N]> {
    let a = float_array(name, value)?;
    let ro = a.readonly();
    let shape = ro.shape();
    if shape != [N] {
        return Err(input(format!("{name} must have shape ({N},), found {}", shape_text(shape))));
    }
    let s = ro.as_slice()?;
    let mut out = [0.0; N];
    out.copy_from_slice(s);
    Ok(out)
}

/// A 1-D array of `values`.
pub fn array1<'py>(py: Python<'py>, values: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, values)
}

/// An array of `shape` over the row-major `values` (their count is the shape's product).
pub fn array<'py>(py: Python<'py>, values: Vec<f64>, shape: &[usize]) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    PyArray1::from_vec(py, values).reshape(shape)
}

/// A JSON value as Python objects: objects as dicts (in order), arrays as lists.
pub fn json_to_py<'py>(py: Python<'py>, value: &Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match value {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => b.into_pyobject(py)?.to_owned().into_any(),
        Value::Number(n) => match (n.as_i64(), n.as_f64()) {
            (Some(i), _) => i.into_pyobject(py)?.into_any(),
            (None, Some(f)) => f.into_pyobject(py)?.into_any(),
            (None, None) => n.to_string().into_pyobject(py)?.into_any(),
        },
        Value::String(s) => s.into_pyobject(py)?.into_any(),
        Value::Array(items) => {
            let list = PyList::empty(py);
            for item in items {
                list.append(json_to_py(py, item)?)?;
            }
            list.into_any()
        }
        Value::Object(map) => {
            let dict = PyDict::new(py);
            for (k, v) in map {
                dict.set_item(k, json_to_py(py, v)?)?;
            }
            dict.into_any()
        }
    })
}
