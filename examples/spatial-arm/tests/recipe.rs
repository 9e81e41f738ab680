//! The recipe in the READMEs is this crate: the root README's "A new
//! topology", `model-gen/README.md` and `model-check/README.md` show its
//! `Cargo.toml` dependencies, `build.rs`, `src/lib.rs` and conformance test
//! verbatim (with `version = "0.1"` where this crate has a path into the
//! workspace), so a change to either side that the other does not follow fails here.

use std::path::Path;

fn read(path: &str) -> String {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(path);
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()))
}

/// The dependency lines of `Cargo.toml` as a crate outside the workspace writes them.
fn dependencies() -> Vec<String> {
    let manifest = read("Cargo.toml");
    let lines: Vec<String> = manifest
        .lines()
        .filter(|l| l.starts_with("model-"))
        .map(|l| {
            let (name, spec) = l.split_once(" = ").expect("a `name = spec` line");
            let (path, rest) = spec.strip_prefix("{ path = \"").and_then(|s| s.split_once('"')).expect("a path dependency");
            assert_eq!(name, Path::new(path).file_name().unwrap(), "{name} is the workspace's crate of that name");
            match rest.trim_end_matches(" }") {
                "" => format!("{name} = \"0.1\""),
                more => format!("{name} = {{ version = \"0.1\"{more} }}"),
            }
        })
        .collect();
    assert_eq!(lines.len(), 3, "model-runtime, model-gen and model-check: {lines:?}");
    lines
}

/// `src/lib.rs` without its `//!` header.
fn lib() -> String {
    read("src/lib.rs").lines().skip_while(|l| l.starts_with("//!") || l.is_empty()).map(|l| format!("{l}\n")).collect()
}

/// The conformance test of `tests/conformance.rs`, from `#[test]` to its closing brace.
fn conformance_test() -> String {
    let file = read("tests/conformance.rs");
    let start = file.find("#[test]\nfn every_kernel_against_the_reference()").expect("the conformance test");
    let len = file[start..].find("\n}\n").expect("its end") + 3;
    file[start..start + len].to_owned()
}

fn assert_shows(readme: &str, what: &str, text: &str) {
    let shown = read(readme);
    assert!(shown.contains(text), "{readme} does not show {what} as the example has it:\n{text}");
}

#[test]
fn the_readmes_show_this_crate() {
    for readme in ["../../README.md", "../../model-gen/README.md"] {
        for line in dependencies() {
            assert_shows(readme, "the dependency", &line);
        }
        assert_shows(readme, "build.rs", &read("build.rs"));
        assert_shows(readme, "src/lib.rs", &lib());
    }
    for readme in ["../../README.md", "../../model-check/README.md"] {
        assert_shows(readme, "the dev-dependency", "model-check = \"0.1\"");
        assert_shows(readme, "the test's import", "use spatial_arm::spatial_arm::Model;\n");
        assert_shows(readme, "the conformance test", &conformance_test());
    }
}
