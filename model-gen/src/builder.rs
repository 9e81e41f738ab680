//! The build-script API: one call from `build.rs`, in the style of `prost_build::Config`.
//!
//! ```no_run
//! // build.rs
//! fn main() -> Result<(), model_gen::Error> {
//!     model_gen::Config::new().compile("models/driver_arm.toml")?;
//!     Ok(())
//! }
//! ```
//! and in the crate:
//! ```ignore
//! pub mod generated {
//!     include!(concat!(env!("OUT_DIR"), "/driver_arm.rs"));
//! }
//! ```

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use crate::error::Error;
use crate::{GeneratedFile, Options, generate};

/// Settings of a generation run; see the module docs.
#[derive(Clone, Debug)]
pub struct Config {
    out_dir: Option<PathBuf>,
    options: Options,
    rerun_if_changed: bool,
}

impl Default for Config {
    fn default() -> Self {
        Self::new()
    }
}

impl Config {
    /// Defaults: write to `$OUT_DIR`, traits from `::model_runtime`, print `cargo:rerun-if-changed`.
    pub fn new() -> Self {
        Config { out_dir: None, options: Options::default(), rerun_if_changed: true }
    }

    /// Writes to `dir` instead of `$OUT_DIR`.
    pub fn out_dir(&mut self, dir: impl Into<PathBuf>) -> &mut Self {
        self.out_dir = Some(dir.into());
        self
    }

    /// The path of the crate that defines the model traits (default `::model_runtime`).
    pub fn runtime_crate(&mut self, path: impl Into<String>) -> &mut Self {
        self.options.runtime = path.into();
        self
    }

    /// Emits only the named kernels (see [`Options::kernels`]); by default all.
    pub fn kernels<S: Into<String>>(&mut self, names: impl IntoIterator<Item = S>) -> &mut Self {
        self.options.kernels = Some(names.into_iter().map(Into::into).collect());
        self
    }

    /// Whether to print `cargo:rerun-if-changed=<file>` (default yes; turn off outside build scripts).
    pub fn emit_rerun_if_changed(&mut self, on: bool) -> &mut Self {
        self.rerun_if_changed = on;
        self
    }

    /// Generates the code of the topology file at `path` (relative to the
    /// crate, in a build script) and writes `<model name>.rs` to the output
    /// directory, unless an identical file is there already. Returns the path written.
    ///
    /// Two files whose models have one `name` would write one output file:
    /// the second is an [`Error::SameModelName`] that names both (whichever
    /// `Config` of the build script compiles it).
    pub fn compile(&self, path: impl AsRef<Path>) -> Result<PathBuf, Error> {
        let path = path.as_ref();
        if self.rerun_if_changed {
            println!("cargo:rerun-if-changed={}", path.display());
        }
        let source = whole_file::read_input(path, TOPOLOGY_LIMIT).map_err(|source| Error::Io {
            action: "cannot read the topology file",
            path: path.to_owned(),
            source,
        })?;
        let name = display_name(path);
        let file = generate(&name, &source, &self.options)?;
        self.write(&name, &file)
    }

    /// Like [`compile`](Self::compile), from a topology held in memory (a
    /// template filled in by the build script); `name` names it in messages and in the header.
    pub fn compile_str(&self, name: &str, source: &str) -> Result<PathBuf, Error> {
        let file = generate(name, source, &self.options)?;
        self.write(name, &file)
    }

    /// Writes `file`, generated from the source named `source`, unless another
    /// source of this process wrote the same path before
    /// ([`Error::SameModelName`]: two models of one `name`).
    fn write(&self, source: &str, file: &GeneratedFile) -> Result<PathBuf, Error> {
        let dir = match &self.out_dir {
            Some(d) => d.clone(),
            None => std::env::var_os("OUT_DIR")
                .map(PathBuf::from)
                .ok_or_else(|| Error::Config("OUT_DIR is not set: call from a build script, or set Config::out_dir".into()))?,
        };
        let target = dir.join(&file.file_name);
        claim(&target, &file.model, source)?;
        write_file_if_changed(&target, file.content.as_bytes())?;
        Ok(target)
    }
}

/// The output files written by this process, each with the source it came
/// from. A build script is one process, and its `Config`s all write to one
/// `OUT_DIR`; so the record is the process's, not one `Config`'s, and two
/// `Config`s cannot write one file from two models unnoticed either.
static WRITTEN: Mutex<BTreeMap<PathBuf, String>> = Mutex::new(BTreeMap::new());

/// Records that `source` writes `target`: an error if another source did.
/// The same source may be generated again (it rewrites its own file).
fn claim(target: &Path, model: &str, source: &str) -> Result<(), Error> {
    let mut written = WRITTEN.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
    match written.get(target) {
        Some(first) if first != source => {
            Err(Error::SameModelName { model: model.to_owned(), first: first.clone(), second: source.to_owned(), path: target.to_owned() })
        }
        Some(_) => Ok(()),
        None => {
            written.insert(target.to_owned(), source.to_owned());
            Ok(())
        }
    }
}

/// The most a topology file may be \[bytes\]: the driver arm's, with its 38
/// muscles, is 40 kB.
pub const TOPOLOGY_LIMIT: u64 = 16 << 20;

/// Writes `content` to `path` unless the file already holds exactly that, so
/// Cargo does not rebuild for nothing. The file is written whole or not at
/// all, through a symbolic link to its target, straight into a device, and
/// never over the topology file read ([`whole_file::WholeFile`]).
pub fn write_file_if_changed(path: &Path, content: &[u8]) -> Result<(), Error> {
    use std::io::Write;
    if std::fs::metadata(path).is_ok_and(|m| m.is_file()) && std::fs::read(path).is_ok_and(|old| old == content) {
        return Ok(());
    }
    let io = |source| Error::Io { action: "cannot write", path: path.to_owned(), source };
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(io)?;
    }
    let mut file = whole_file::WholeFile::create(path).map_err(io)?;
    file.write_all(content).map_err(io)?;
    file.commit().map_err(io)
}

/// The name of the file in messages and headers: relative to the crate when
/// possible, with `/` separators, so the output does not depend on where the
/// checkout is.
fn display_name(path: &Path) -> String {
    let rel = match std::env::var_os("CARGO_MANIFEST_DIR") {
        Some(root) if path.is_absolute() => path.strip_prefix(root).unwrap_or(path),
        _ => path,
    };
    rel.components().map(|c| c.as_os_str().to_string_lossy()).collect::<Vec<_>>().join("/")
}

#[cfg(test)]
mod tests {
    use super::Config;
    use crate::Error;

    /// A one-body pendulum with parameter defaults, shared by the crate's tests.
    const PENDULUM: &str = include_str!("../tests/data/pendulum.toml");

    fn scratch(name: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("model-gen-builder-{}-{name}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn two_models_of_one_name_are_an_error_naming_both_files() {
        let dir = scratch("same-name");
        let mut config = Config::new();
        config.out_dir(&dir).emit_rerun_if_changed(false);
        let path = config.compile_str("models/pendulum.toml", PENDULUM).unwrap();
        assert_eq!(path, dir.join("pendulum.rs"));
        // The same source again rewrites its own file.
        config.compile_str("models/pendulum.toml", PENDULUM).unwrap();
        let first = std::fs::read_to_string(&path).unwrap();

        // Another file with the same `name`, through another `Config` too.
        let other = PENDULUM.replace("m = 2.0", "m = 3.0");
        let mut second = Config::new();
        second.out_dir(&dir).emit_rerun_if_changed(false);
        let err = second.compile_str("models/heavy_pendulum.toml", &other).unwrap_err();
        let Error::SameModelName { model, first: a, second: b, path: p } = &err else { panic!("{err}") };
        assert_eq!((model.as_str(), a.as_str(), b.as_str(), p), ("pendulum", "models/pendulum.toml", "models/heavy_pendulum.toml", &path));
        let message = err.to_string();
        assert!(message.contains("`models/pendulum.toml` and `models/heavy_pendulum.toml` both define the model `pendulum`"), "{message}");
        assert!(message.contains("another `name`"), "{message}");
        // And the first file stays as it was.
        assert_eq!(std::fs::read_to_string(&path).unwrap(), first);

        // In another directory the name is free.
        let elsewhere = scratch("same-name-elsewhere");
        second.out_dir(&elsewhere).compile_str("models/heavy_pendulum.toml", &other).unwrap();
    }
}
