//! Prints a markdown table of what `model_gen::generate` costs and produces, for
//! the driver-arm topology and for the spatial chain of N = 2..=32 links.
//!
//! Columns: the generation time (median of a few runs, wall clock), the
//! distinct expression nodes derived, the size of the generated file, and the
//! `let` bindings and floating-point operations of the combined `evaluate`
//! kernel (after common-subexpression elimination, as the generator counts them).
//!
//! Usage: `cargo run --release -p bench --bin codegen-report [-- RUNS]`
//! (RUNS: generations timed per model, 5 by default).

use std::time::{Duration, Instant};

use model_gen::{GeneratedFile, Options};

fn read(relative: &str) -> String {
    let path = format!("{}/../{relative}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("cannot read {path}: {e}"))
}

/// Generates `source` `runs` times; returns the last file and the median time.
fn measure(name: &str, source: &str, runs: usize) -> (GeneratedFile, Duration) {
    let options = Options::default();
    let mut times = Vec::with_capacity(runs);
    let mut file = None;
    for _ in 0..runs {
        let start = Instant::now();
        let generated = model_gen::generate(name, source, &options).unwrap_or_else(|e| panic!("{name}: {e}"));
        times.push(start.elapsed());
        file = Some(generated);
    }
    times.sort();
    (file.expect("at least one run"), times[times.len() / 2])
}

fn row(label: &str, file: &GeneratedFile, time: Duration) {
    let evaluate = file.kernels.iter().find(|k| k.name == "evaluate").unwrap_or_else(|| panic!("{label}: no `evaluate` kernel"));
    let ops = &evaluate.ops;
    println!(
        "| {label} | {:.2} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
        time.as_secs_f64() * 1e3,
        file.nodes,
        file.content.len(),
        file.content.lines().count(),
        evaluate.lets,
        ops.add,
        ops.mul,
        ops.div,
        ops.trig,
        ops.sqrt,
    );
}

fn main() {
    let runs = match std::env::args().nth(1) {
        None => 5,
        Some(a) => match a.parse::<usize>() {
            Ok(n) if n > 0 => n,
            _ => {
                eprintln!("usage: codegen-report [RUNS]   (RUNS: a positive number of timed generations per model)");
                std::process::exit(2);
            }
        },
    };
    let arm = read("arm-dynamics/models/driver_arm.toml");
    let template = read("tests/models/chain.toml.in");

    println!("Generation time: median of {runs} runs of `model_gen::generate` (parse, derive, emit, format; no I/O).");
    println!("`evaluate`: the combined kernel's `let` bindings and operations after CSE.");
    println!();
    println!("| model | generation (ms) | nodes | bytes | lines | evaluate lets | add | mul | div | trig | sqrt |");
    println!("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    let (file, time) = measure("models/driver_arm.toml", &arm, runs);
    row("driver arm (8 q)", &file, time);
    for n in 2..=32 {
        let source = tests::chain_source(&template, n);
        let (file, time) = measure(&format!("models/chain.toml.in (n = {n})"), &source, runs);
        row(&format!("chain N = {n}"), &file, time);
    }
}
