//! What the report binaries (`codegen-report`, `scaling-report`) share: the
//! workspace's files and the median time of a generation.

use std::time::{Duration, Instant};

use model_gen::{GeneratedFile, Options};

/// A file of the workspace, by its path from the workspace's root.
///
/// # Panics
///
/// If it cannot be read (a report of a checkout without it means nothing).
pub fn read(relative: &str) -> String {
    let path = format!("{}/../{relative}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("cannot read {path}: {e}"))
}

/// Generates `source` `runs` times with `options`; the last file and the
/// median wall-clock time.
///
/// # Panics
///
/// If the generation fails, or `runs` is 0.
pub fn time_generation(name: &str, source: &str, options: &Options, runs: usize) -> (GeneratedFile, Duration) {
    let mut times = Vec::with_capacity(runs);
    let mut file = None;
    for _ in 0..runs {
        let start = Instant::now();
        let generated = model_gen::generate(name, source, options).unwrap_or_else(|e| panic!("{name}: {e}"));
        times.push(start.elapsed());
        file = Some(generated);
    }
    times.sort();
    (file.expect("at least one run"), times[times.len() / 2])
}
