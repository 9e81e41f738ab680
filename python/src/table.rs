//! A command's CSV table as columns: the header's names, each with a NumPy
//! array of its numbers.
//!
//! The rows are the commands' own CSV lines (`Row::csv` and its kin), read
//! back: a line's numbers are written in the shortest form that reads back to
//! the same f64, so the columns are bit for bit what the command writes, and
//! a column the command gains appears here without a change.

use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The columns of a table being filled.
pub struct Table {
    names: Vec<String>,
    columns: Vec<Vec<f64>>,
}

impl Table {
    /// An empty table of the CSV `header`.
    pub fn new(header: &str) -> Self {
        let names: Vec<String> = header.split(',').map(str::to_owned).collect();
        let columns = vec![Vec::new(); names.len()];
        Table { names, columns }
    }

    /// The table of a whole CSV text: its header, then its lines.
    pub fn from_csv(text: &str) -> Self {
        let mut lines = text.lines();
        let mut table = Table::new(lines.next().unwrap_or_default());
        lines.for_each(|l| table.push_line(l));
        table
    }

    /// Adds one CSV line of the header's columns. A line of another width or
    /// with a field that is not a number is a bug of the command that wrote it.
    pub fn push_line(&mut self, line: &str) {
        let mut fields = 0;
        for (column, field) in self.columns.iter_mut().zip(line.split(',')) {
            column.push(field.parse().unwrap_or_else(|_| panic!("a CSV field that is not a number: {field:?} in {line:?}")));
            fields += 1;
        }
        assert_eq!(fields, self.names.len(), "a CSV line of {fields} fields under a header of {}: {line:?}", self.names.len());
    }

    /// The rows so far.
    pub fn rows(&self) -> usize {
        self.columns.first().map_or(0, Vec::len)
    }

    /// The dict `{name: array}`, in the header's order.
    pub fn into_dict(self, py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
        let dict = PyDict::new(py);
        for (name, column) in self.names.into_iter().zip(self.columns) {
            dict.set_item(name, PyArray1::from_vec(py, column))?;
        }
        Ok(dict)
    }
}
