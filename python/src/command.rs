//! A Python call as the `driver-arm` command it stands for: the keywords
//! given become the command's options (`f_start=2` → `--f-start 2`, a list
//! → `1,2,3`, `True` → the flag), and the command line's parser reads them.
//! What is not given takes the command's default, so a keyword cannot
//! drift from its option, and a refused value says what the option says.

use arm_dynamics::cli::Cli;
use arm_dynamics::cli::args::Command;
use clap::Parser;
use pyo3::PyResult;

use crate::errors::input;

/// The arguments of one command, built from the keywords given.
pub struct Argv(Vec<String>);

impl Argv {
    /// `driver-arm COMMAND`.
    pub fn new(command: &str) -> Self {
        Argv(vec!["driver-arm".into(), command.into()])
    }

    /// `--OPTION VALUE` when a value is given.
    pub fn opt(mut self, option: &str, value: Option<impl ToString>) -> Self {
        if let Some(v) = value {
            // `--opt=VALUE`, so that a negative number reads as the value it is.
            self.0.push(format!("--{option}={}", v.to_string()));
        }
        self
    }

    /// `--OPTION A,B,C` when a list is given.
    pub fn list(self, option: &str, values: Option<Vec<f64>>) -> Self {
        let joined = values.map(|v| v.iter().map(f64::to_string).collect::<Vec<_>>().join(","));
        self.opt(option, joined)
    }

    /// `--FLAG` when true.
    pub fn flag(mut self, option: &str, on: bool) -> Self {
        if on {
            self.0.push(format!("--{option}"));
        }
        self
    }

    /// Positional arguments.
    pub fn args(mut self, values: impl IntoIterator<Item = String>) -> Self {
        self.0.extend(values);
        self
    }

    /// The command as the command line's parser reads it; a refusal is an
    /// `InputError` with the parser's message (an unknown choice, say),
    /// without its advice to try `--help`.
    pub fn parse(self) -> PyResult<Command> {
        Cli::try_parse_from(&self.0).map(|cli| cli.command).map_err(|e| {
            let text = e.to_string();
            let message: Vec<&str> = text.lines().filter(|l| !l.trim().is_empty() && !l.starts_with("For more information")).collect();
            input(message.join("\n").trim_start_matches("error: ").to_owned())
        })
    }
}
