//! `Params`: the arm's parameters, as `driver-arm params` prints them and
//! `--params` reads them (spec §2). A `Params` is validated whenever it is
//! made, by the library's own reader (`Params::from_json`), so a value the
//! model cannot use never reaches a computation, and the messages are those
//! of a bad `--params` file.

use arm_dynamics::model::params::{self, NAMES, SCALING};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use crate::errors::{OrRaise, input};

/// The parameters of the arm and the wheel (spec §2), validated.
#[pyclass(module = "driver_arm", frozen, eq, from_py_object)]
#[derive(Clone, PartialEq)]
pub struct Params(pub params::Params);

/// `json.dumps(values, indent=1)`: one key per line, so that a message's line
/// names the key. A NumPy array or scalar is written as its list or number; any
/// other value JSON has no form for as its text, which the reader then refuses
/// with the key's name and the type it wants.
fn dumps(values: &Bound<'_, PyDict>) -> PyResult<String> {
    let py = values.py();
    let json = py.import("json")?;
    let kwargs = PyDict::new(py);
    kwargs.set_item("indent", 1)?;
    kwargs.set_item("default", py.eval(c"lambda o: o.tolist() if hasattr(o, 'tolist') else str(o)", None, None)?)?;
    json.call_method("dumps", (values,), Some(&kwargs))?.extract()
}

impl Params {
    /// Reads `text` as a `--params` file named `source` in messages.
    fn read(source: &str, text: &str) -> PyResult<Self> {
        params::Params::from_json(source, text).or_raise().map(Params)
    }
}

#[pymethods]
impl Params {
    /// `Params(**values)`: the defaults with `values` changed, any subset of
    /// the names of `Params.NAMES` (and `body_mass_kg`, `stature_m`, which
    /// rescale the anthropometric defaults); validated.
    #[new]
    #[pyo3(signature = (**values))]
    fn new(values: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        match values {
            None => Ok(Params(params::Params::default())),
            Some(v) => Params::read("Params(…)", &dumps(v)?),
        }
    }

    /// The parameters of a JSON text, as a `--params` file holds them
    /// (`source` names it in messages).
    #[staticmethod]
    #[pyo3(signature = (text, source = "<json>"))]
    fn from_json(text: &str, source: &str) -> PyResult<Self> {
        Params::read(source, text)
    }

    /// The parameters of a `--params` file.
    #[staticmethod]
    fn load(path: std::path::PathBuf) -> PyResult<Self> {
        params::Params::from_file(&path).or_raise().map(Params)
    }

    /// The names of the parameters, in the order of spec §2.
    #[classattr]
    #[allow(non_snake_case)]
    fn NAMES() -> Vec<&'static str> {
        NAMES.to_vec()
    }

    /// The JSON that `driver-arm params` prints, byte for byte (without its newline).
    fn to_json(&self) -> String {
        self.0.to_json()
    }

    /// The parameters as a dict of numbers and lists.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        py.import("json")?.call_method1("loads", (self.0.to_json(),))
    }

    /// A copy with `changes` made, validated as a whole.
    #[pyo3(signature = (**changes))]
    fn replace(&self, py: Python<'_>, changes: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let all = self.to_dict(py)?.cast_into::<PyDict>()?;
        if let Some(changes) = changes {
            // The rescaling names only mean something for the defaults they rescale.
            for name in SCALING {
                if changes.contains(name)? {
                    return Err(input(format!(
                        "{name} rescales the anthropometric defaults, not a parameter set: give it to Params({name}=…) instead of replace()"
                    )));
                }
            }
            all.update(changes.as_mapping())?;
        }
        Params::read("replace(…)", &dumps(&all)?)
    }

    fn __getitem__<'py>(&self, py: Python<'py>, name: &Bound<'py, PyString>) -> PyResult<Bound<'py, PyAny>> {
        let all = self.to_dict(py)?;
        all.get_item(name).map_err(|_| input(format!("no parameter named {name}; the names are {}", NAMES.join(", "))))
    }

    fn __getattr__<'py>(&self, py: Python<'py>, name: &Bound<'py, PyString>) -> PyResult<Bound<'py, PyAny>> {
        let all = self.to_dict(py)?;
        all.get_item(name).map_err(|_| pyo3::exceptions::PyAttributeError::new_err(format!("Params has no attribute or parameter {name}")))
    }

    fn __repr__(&self) -> String {
        format!("driver_arm.Params.from_json('''{}''')", self.0.to_json())
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        Ok((py.get_type::<Params>().getattr("from_json")?, (self.0.to_json(),)))
    }
}
