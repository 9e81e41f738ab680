#![doc = include_str!("../README.md")]

use std::path::Path;

pub mod check;
pub mod conformance;
pub mod reference;

pub use conformance::{EXACT_TOL, FD_TOL, GeneratedModel, check_model};
pub use reference::Reference;

/// Reads and parses the topology file at `path` for a [`Reference`].
///
/// It panics, with the generator's diagnostics (file, line, column), rather
/// than returning the error: it is meant for tests, and the file is the one
/// the build script compiled, so a mistake in it has already stopped the build.
pub fn topology_file(path: impl AsRef<Path>) -> model_gen::Topology {
    let path = path.as_ref();
    let source = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    model_gen::Topology::parse(&path.display().to_string(), &source).unwrap_or_else(|e| panic!("{e}"))
}
