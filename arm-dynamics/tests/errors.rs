//! The error catalogue `docs/errors.md`, run: every `driver-arm` row is fed
//! to the binary and its exit status and message checked; every test row
//! outside model-gen is checked to exist and to check what the row says.

#[path = "../../tests/catalogue.rs"]
mod catalogue;

use catalogue::{Feed, check_seen, check_test, entries, run};

const EXE: &str = env!("CARGO_BIN_EXE_driver-arm");

#[test]
fn every_row_of_the_catalogue_holds() {
    let all = entries();
    let ours: Vec<_> = all.iter().filter(|e| e.owner() == "arm-dynamics").collect();
    assert!(ours.len() >= 40, "the catalogue has only {} driver-arm rows", ours.len());
    let scratch = std::env::temp_dir().join(format!("driver-arm-errors-{}", std::process::id()));
    let mut failures = Vec::new();
    for e in &ours {
        let checked = match &e.feed {
            Feed::Command { words, .. } => check_seen(e, &run(EXE, words, &scratch.join(&e.id))),
            Feed::Test { file, function } => check_test(e, file, function),
        };
        failures.extend(checked.err());
    }
    let _ = std::fs::remove_dir_all(&scratch);
    assert!(failures.is_empty(), "{} of {} rows fail:\n{}", failures.len(), ours.len(), failures.join("\n"));
}
