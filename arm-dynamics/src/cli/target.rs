//! Where a command's result goes: a file, written whole or not at all
//! ([`AtomicFile`]), or standard output. One writer for both, so every
//! command treats I/O and model errors the same way: a model error in the
//! middle leaves no file behind (on standard output the rows before it stay,
//! flushed, since they cannot be taken back), and an I/O error names where it
//! happened.

use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

use super::Error;
use crate::output::{AtomicFile, FiniteCsv, non_finite};

/// A file or standard output.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Target {
    /// This file, replaced whole.
    File(PathBuf),
    /// Standard output.
    Stdout,
}

impl Target {
    /// `--out FILE`, or standard output without it.
    pub fn new(out: Option<&Path>) -> Self {
        out.map_or(Target::Stdout, |p| Target::File(p.to_owned()))
    }

    /// Writes what `body` writes. `body` returns `Err` for an I/O error and
    /// `Ok(Err(e))` for a failure of the computation, which leaves no file.
    pub fn write<T, E>(&self, body: impl FnOnce(&mut dyn Write) -> io::Result<Result<T, E>>) -> Result<T, Error>
    where
        Error: From<E>,
    {
        match self {
            Target::File(path) => {
                let io = |source: io::Error| match non_finite(&source) {
                    Some(cell) => Error::NonFinite(cell.clone()),
                    None => Error::Write { path: path.clone(), source },
                };
                let mut f = AtomicFile::create(path).map_err(io)?;
                let r = body(&mut f).map_err(io)??;
                f.commit().map_err(io)?;
                Ok(r)
            }
            Target::Stdout => {
                let stdout = io::stdout();
                let mut lock = BufWriter::new(stdout.lock());
                let r = body(&mut lock);
                let stdout = |source: io::Error| match non_finite(&source) {
                    Some(cell) => Error::NonFinite(cell.clone()),
                    None => Error::Stdout(source),
                };
                lock.flush().map_err(stdout)?;
                Ok(r.map_err(stdout)??)
            }
        }
    }

    /// A CSV: `header`, then what `body` writes, every cell a finite number
    /// or a name ([`FiniteCsv`]: a `NaN` or `inf` is [`Error::NonFinite`],
    /// and a file is then not written).
    pub fn csv<T, E>(&self, header: &str, body: impl FnOnce(&mut dyn Write) -> io::Result<Result<T, E>>) -> Result<T, Error>
    where
        Error: From<E>,
    {
        self.write_csv(|w| {
            writeln!(w, "{header}")?;
            body(w)
        })
    }

    /// A CSV that `body` writes whole, its header first, checked as [`Target::csv`].
    pub fn write_csv<T, E>(&self, body: impl FnOnce(&mut dyn Write) -> io::Result<Result<T, E>>) -> Result<T, Error>
    where
        Error: From<E>,
    {
        self.write(|w| {
            let mut checked = FiniteCsv::new(w);
            let r = body(&mut checked)?;
            checked.flush()?;
            Ok(r)
        })
    }

    /// A text, as it is.
    pub fn text(&self, text: &str) -> Result<(), Error> {
        self.write(|w| w.write_all(text.as_bytes()).map(Ok::<(), Error>))
    }

    /// "wrote 51 rows to m.csv" on standard error for a file; nothing for
    /// standard output, where the rows speak for themselves.
    pub fn note_rows(&self, rows: usize) {
        if let Target::File(path) = self {
            crate::say!("wrote {rows} rows to {}", path.display());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("arm-target-{}-{name}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn a_file_is_written_whole() {
        let path = scratch("whole").join("t.csv");
        let n = Target::new(Some(&path)).csv("a,b", |w| writeln!(w, "1,2").map(|()| Ok::<_, Error>(1))).unwrap();
        assert_eq!((n, std::fs::read_to_string(&path).unwrap()), (1, "a,b\n1,2\n".to_owned()));
    }

    #[test]
    fn a_failed_computation_leaves_no_file_and_keeps_its_error() {
        let dir = scratch("failed");
        let path = dir.join("t.csv");
        let e = Target::new(Some(&path))
            .csv("a,b", |w| writeln!(w, "1,2").map(|()| Err::<(), _>(Error::Value("--step is 0".into()))))
            .unwrap_err();
        assert!(matches!(&e, Error::Value(m) if m == "--step is 0"), "{e}");
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0, "neither the file nor a partial one");
    }

    /// A cell that is not a finite number is an error of the computation
    /// naming its row and column, and the file is not written.
    #[test]
    fn a_non_finite_cell_writes_no_file() {
        let dir = scratch("nan");
        let path = dir.join("t.csv");
        let e = Target::new(Some(&path)).csv("swa_deg,f", |w| writeln!(w, "0,1\n5,NaN").map(Ok::<(), Error>)).unwrap_err();
        assert!(matches!(&e, Error::NonFinite(c) if c.row == 2 && c.column == "f"), "{e}");
        assert_eq!(e.kind(), super::super::Kind::Computation);
        assert!(e.to_string().starts_with("row 2 of the result (swa_deg = 5): `f` is NaN"), "{e}");
        assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
    }

    #[test]
    fn an_io_error_names_the_file() {
        let path = scratch("io").join("no-such-dir").join("t.csv");
        let e = Target::File(path.clone()).text("x").unwrap_err();
        assert!(matches!(&e, Error::Write { path: p, .. } if *p == path), "{e}");
        assert!(e.to_string().starts_with("cannot write `"), "{e}");
        assert_eq!(e.kind(), super::super::Kind::Output);
    }
}
