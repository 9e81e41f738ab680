//! The error catalogue `docs/errors.md`, run: every `model-gen` row is fed
//! to the binary and its exit status and message checked; every test row
//! of model-gen is checked to exist and to check what the row says.

#[path = "../../tests/catalogue.rs"]
mod catalogue;

#[test]
fn every_model_gen_row_of_the_catalogue_holds() {
    catalogue::check_all("model-gen", env!("CARGO_BIN_EXE_model-gen"), 20);
}
