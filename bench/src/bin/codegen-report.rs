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

use std::time::Duration;

use bench::report::{read, time_generation};
use model_gen::{GeneratedFile, Options};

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
    let (file, time) = time_generation("models/driver_arm.toml", &arm, &Options::default(), runs);
    row("driver arm (8 q)", &file, time);
    for n in 2..=32 {
        let source = tests::chain_source(&template, n);
        let (file, time) = time_generation(&format!("models/chain.toml.in (n = {n})"), &source, &Options::default(), runs);
        row(&format!("chain N = {n}"), &file, time);
    }
}
