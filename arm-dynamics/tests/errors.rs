//! The error catalogue `docs/errors.md`, run: every `driver-arm` row is fed
//! to the binary and its exit status and message checked; every test row
//! outside model-gen is checked to exist and to check what the row says.

#[path = "../../tests/catalogue.rs"]
mod catalogue;

#[test]
fn every_row_of_the_catalogue_holds() {
    catalogue::check_all("arm-dynamics", env!("CARGO_BIN_EXE_driver-arm"), 40);
}
