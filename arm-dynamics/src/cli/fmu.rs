//! `driver-arm fmu`: the FMU's zip (FMI 2.0 §2.3, the distribution format):
//! `modelDescription.xml`, `binaries/linux64/<modelIdentifier>.so` and
//! `resources/start.json`, built in memory and written whole by the caller.

use std::io::{Cursor, Write};
use std::path::{Path, PathBuf};

use zip::write::SimpleFileOptions;

use super::Error;
use crate::fmu::{MODEL_IDENTIFIER, START_FILE, Settings, model_description};

/// The file name of the cdylib `cargo build --release -p driver-arm-fmu` writes.
pub const LIBRARY: &str = "libdriver_arm_fmu.so";

/// The command that builds the library next to `driver-arm`.
pub const BUILD: &str = "cargo build --release -p driver-arm-fmu -p arm-dynamics";

/// Where the library is: `--library`, or [`LIBRARY`] next to the running executable
/// (cargo puts both in target/release).
pub fn library_path(given: Option<&Path>) -> Result<PathBuf, Error> {
    if let Some(p) = given {
        return Ok(p.to_owned());
    }
    let exe = std::env::current_exe()
        .map_err(|e| Error::Value(format!("cannot tell where driver-arm runs from ({e}): give the FMU's library with --library")))?;
    Ok(exe.with_file_name(LIBRARY))
}

/// The library's bytes, refused unless it is an ELF shared object that
/// exports `fmi2DoStep` (the error names the path and the build command).
pub fn read_library(path: &Path, given: bool) -> Result<Vec<u8>, Error> {
    let how = if given {
        format!("build it with `{BUILD}` and give target/release/{LIBRARY}")
    } else {
        format!("build it with `{BUILD}` (which puts it next to driver-arm), or give its path with --library")
    };
    let bytes = std::fs::read(path)
        .map_err(|e| Error::Value(format!("the FMU's shared library `{}` cannot be read ({e}): {how}", path.display())))?;
    let exports = bytes.windows(b"fmi2DoStep".len()).any(|w| w == b"fmi2DoStep");
    if !(bytes.starts_with(b"\x7fELF") && exports) {
        return Err(Error::Value(format!(
            "`{}` is not the FMU's shared library (an ELF file exporting the FMI 2.0 functions such as fmi2DoStep): {how}",
            path.display()
        )));
    }
    Ok(bytes)
}

/// The FMU as bytes: a zip with deflated entries (§2.3: "the FMU is a zip file").
pub fn package(settings: &Settings, library: &[u8]) -> std::io::Result<Vec<u8>> {
    let mut zip = zip::ZipWriter::new(Cursor::new(Vec::new()));
    // A fixed time stamp, so that the same export gives the same bytes.
    let options = SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .last_modified_time(zip::DateTime::default())
        .unix_permissions(0o644);
    let (description, start) = (model_description(settings), settings.start_json());
    let entries: [(String, &[u8]); 3] = [
        ("modelDescription.xml".into(), description.as_bytes()),
        (format!("binaries/linux64/{MODEL_IDENTIFIER}.so"), library),
        (format!("resources/{START_FILE}"), start.as_bytes()),
    ];
    for (name, bytes) in entries {
        zip.start_file(name, options).map_err(std::io::Error::other)?;
        zip.write_all(bytes)?;
    }
    Ok(zip.finish().map_err(std::io::Error::other)?.into_inner())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Read;

    /// The zip holds the three entries of §2.3 under their names, deflated;
    /// read back they are the description, the library and the start values
    /// (which give back the settings); the same export gives the same bytes.
    #[test]
    fn the_package_reads_back() {
        let settings = Settings { swa_deg: 15.0, amplitude: 0.25, ..Settings::default() };
        let library = b"\x7fELF not a real library, but fmi2DoStep is named".repeat(100);
        let bytes = package(&settings, &library).unwrap();
        assert_eq!(bytes, package(&settings, &library).unwrap(), "deterministic");
        let mut zip = zip::ZipArchive::new(Cursor::new(&bytes)).unwrap();
        let names: Vec<String> = zip.file_names().map(str::to_owned).collect();
        assert_eq!(names, ["modelDescription.xml", "binaries/linux64/driver_arm.so", "resources/start.json"]);
        let mut read = |name: &str| {
            let mut f = zip.by_name(name).unwrap();
            assert_eq!(f.compression(), zip::CompressionMethod::Deflated);
            let mut v = Vec::new();
            f.read_to_end(&mut v).unwrap();
            v
        };
        assert_eq!(read("modelDescription.xml"), model_description(&settings).into_bytes());
        assert_eq!(read("binaries/linux64/driver_arm.so"), library);
        let start = String::from_utf8(read("resources/start.json")).unwrap();
        assert_eq!(Settings::from_start_json(&start).unwrap(), (settings.clone(), crate::fmu::guid(&settings)));
        assert!(bytes.len() < library.len(), "deflated");
    }

    /// A file that is not an ELF library exporting the FMI functions is refused, naming the build command.
    #[test]
    fn only_the_fmus_library_is_packed() {
        let dir = std::env::temp_dir().join(format!("driver-arm-fmu-lib-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let fake = dir.join("fake.so");
        std::fs::write(&fake, b"\x7fELF but nothing exported").unwrap();
        let e = read_library(&fake, true).unwrap_err().to_string();
        assert!(e.contains("is not the FMU's shared library") && e.contains(BUILD), "{e}");
        std::fs::write(&fake, b"\x7fELF ... fmi2DoStep ...").unwrap();
        assert!(read_library(&fake, true).is_ok());
        let e = read_library(&dir.join("none.so"), false).unwrap_err().to_string();
        assert!(e.contains("cannot be read") && e.contains("or give its path with --library"), "{e}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
