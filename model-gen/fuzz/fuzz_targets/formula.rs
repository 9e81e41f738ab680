//! The formula parser alone, on arbitrary UTF-8: it must return a formula or
//! a syntax error whose span lies inside the text, never panic, and a formula
//! it accepts must survive the passes every formula goes through (its names,
//! its constant folding, the finiteness check).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|bytes: &[u8]| {
    let Ok(text) = std::str::from_utf8(bytes) else { return };
    // An offset as in a file, so that spans are checked to be file positions.
    let offset = 7;
    match model_gen::formula::parse(text, offset) {
        Ok(ast) => {
            for (_, span) in ast.names() {
                assert!(offset <= span.start && span.start <= span.end && span.end <= offset + text.len(), "name span {span:?}");
            }
            let _ = ast.constant();
            let _ = ast.non_finite();
            let _ = ast.eval(&|_| 0.5);
        }
        Err(e) => {
            assert!(offset <= e.span.start && e.span.start <= e.span.end && e.span.end <= offset + text.len(), "error span {:?}", e.span);
        }
    }
});
