//! The command line's errors as Python exceptions, one class per exit status
//! of `driver-arm` ([`Kind`]), each with the message the command prints
//! (without its `error: `).
//!
//! | `driver-arm` status | exception | base |
//! |---|---|---|
//! | 1 bad input, 2 usage | `InputError` | `ValueError` |
//! | 3 failed computation | `ComputationError` | `RuntimeError` |
//! | 4 output | `OutputError` | `OSError` |
//!
//! A base class of Python's own, so that `except ValueError` catches a bad
//! value as it would from NumPy.

use arm_dynamics::cli::{Error, Kind};
use pyo3::create_exception;
use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;

create_exception!(driver_arm, InputError, PyValueError, "A value, parameter or file the model cannot use (driver-arm's status 1 or 2).");
create_exception!(
    driver_arm,
    ComputationError,
    PyRuntimeError,
    "Valid input without an answer: no posture on the wheel, a simulation, linearisation or fit that failed (status 3)."
);
create_exception!(driver_arm, OutputError, PyOSError, "A result that could not be written (status 4).");

/// Adds the exception classes to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("InputError", py.get_type::<InputError>())?;
    m.add("ComputationError", py.get_type::<ComputationError>())?;
    m.add("OutputError", py.get_type::<OutputError>())
}

/// The exception of a command-line error: its class by kind, its message as printed.
pub fn raise(e: Error) -> PyErr {
    let message = e.to_string();
    match e.kind() {
        Kind::Input | Kind::Usage => InputError::new_err(message),
        Kind::Computation => ComputationError::new_err(message),
        Kind::Output | Kind::ClosedPipe => OutputError::new_err(message),
    }
}

/// A bad argument of a Python call (a shape, a dtype, a name): an [`InputError`].
pub fn input(message: impl Into<String>) -> PyErr {
    InputError::new_err(message.into())
}

/// `Result<T, E>` where `E` becomes a command-line [`Error`] into a Python one.
pub trait OrRaise<T> {
    /// The value, or the exception of the error.
    fn or_raise(self) -> PyResult<T>;
}

impl<T, E: Into<Error>> OrRaise<T> for Result<T, E> {
    fn or_raise(self) -> PyResult<T> {
        self.map_err(|e| raise(e.into()))
    }
}
