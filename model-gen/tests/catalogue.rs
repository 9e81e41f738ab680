//! The error catalogue `docs/errors.md`, run: every `model-gen` row is fed
//! to the binary and its exit status and message checked; every test row
//! of model-gen is checked to exist and to check what the row says.

#[path = "../../tests/catalogue.rs"]
mod catalogue;

use catalogue::{Feed, check_seen, check_test, entries, run};

const EXE: &str = env!("CARGO_BIN_EXE_model-gen");

#[test]
fn every_model_gen_row_of_the_catalogue_holds() {
    let all = entries();
    let ours: Vec<_> = all.iter().filter(|e| e.owner() == "model-gen").collect();
    assert!(ours.len() >= 20, "the catalogue has only {} model-gen rows", ours.len());
    let scratch = std::env::temp_dir().join(format!("model-gen-errors-{}", std::process::id()));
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
