//! Arbitrary bytes as a topology file, through the entry point of the
//! command line: the bytes must be UTF-8 (`whole_file::read_input` refuses
//! the rest with an error before the generator sees them), then
//! `model_gen::generate` parses, checks, derives and emits. Every input must
//! give generated code or an `Error`, never a panic, an abort or a hang.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|bytes: &[u8]| {
    let Ok(source) = std::str::from_utf8(bytes) else { return };
    let options = model_gen::Options::default();
    match model_gen::generate("fuzz.toml", source, &options) {
        Ok(file) => assert!(file.content.starts_with("// @generated")),
        Err(e) => {
            // Rendering the error (carets, line and column) must not panic either.
            let _ = e.to_string();
        }
    }
});
