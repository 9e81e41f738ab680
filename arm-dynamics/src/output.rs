//! Files that are either complete or absent.
//!
//! An output file is written to `<name>.partial` beside its target and renamed
//! into place only when everything was written; on any error (or a panic
//! unwinding through) the partial file is removed, so a file with the target's
//! name is always complete.

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

/// A file being written, renamed into place by [`commit`](AtomicFile::commit).
pub struct AtomicFile {
    target: PathBuf,
    partial: PathBuf,
    writer: Option<BufWriter<File>>,
}

impl AtomicFile {
    /// Starts writing `target` (through `target.partial`).
    pub fn create(target: &Path) -> io::Result<Self> {
        let mut partial = target.as_os_str().to_owned();
        partial.push(".partial");
        let partial = PathBuf::from(partial);
        let writer = BufWriter::new(File::create(&partial)?);
        Ok(AtomicFile { target: target.to_owned(), partial, writer: Some(writer) })
    }

    /// Flushes and moves the file into place.
    pub fn commit(mut self) -> io::Result<()> {
        if let Some(w) = self.writer.take() {
            w.into_inner().map_err(|e| e.into_error())?.sync_all()?;
        }
        std::fs::rename(&self.partial, &self.target)
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.writer.as_mut().map_or(Ok(0), |w| w.write(buf))
    }
    fn flush(&mut self) -> io::Result<()> {
        self.writer.as_mut().map_or(Ok(()), |w| w.flush())
    }
}

impl Drop for AtomicFile {
    fn drop(&mut self) {
        if self.writer.take().is_some() {
            let _ = std::fs::remove_file(&self.partial);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failed_write_leaves_no_file() {
        let dir = std::env::temp_dir().join(format!("arm-atomic-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let target = dir.join("out.csv");
        {
            let mut f = AtomicFile::create(&target).unwrap();
            writeln!(f, "half").unwrap();
            // Dropped without commit: as if an error had stopped the sweep.
        }
        assert!(!target.exists() && !dir.join("out.csv.partial").exists());
        let mut f = AtomicFile::create(&target).unwrap();
        writeln!(f, "whole").unwrap();
        f.commit().unwrap();
        assert_eq!(std::fs::read_to_string(&target).unwrap(), "whole\n");
    }
}
