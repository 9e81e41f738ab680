//! The `driver-arm` command line's own layer (feature `cli`): the parser, the
//! one writer for "a file or standard output", the one error type with its
//! exit statuses, and the reports the commands print. The binary
//! (`src/bin/driver-arm.rs`) is the commands, each a few lines: parse, call
//! the library, write.
//!
//! Behind a feature because a library user (a benchmark, another model's
//! crate) has no use for clap and indicatif.

pub mod args;
pub mod error;
pub mod report;
pub mod target;

pub use args::Cli;
pub use error::{Error, Kind};
pub use target::Target;

use std::io::IsTerminal;

/// A progress bar on standard error for a long job, when standard error is a
/// terminal (never in a pipe or a log); cleared when dropped.
pub struct Progress(Option<indicatif::ProgressBar>);

impl Progress {
    /// A bar for `len` steps if `len` exceeds `threshold` and standard error is a terminal.
    pub fn new(len: usize, threshold: usize) -> Self {
        Progress((len > threshold && std::io::stderr().is_terminal()).then(|| indicatif::ProgressBar::new(len as u64)))
    }

    /// One step done.
    pub fn tick(&self) {
        if let Some(b) = &self.0 {
            b.inc(1);
        }
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        if let Some(b) = &self.0 {
            b.finish_and_clear();
        }
    }
}
