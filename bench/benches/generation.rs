//! The time `model_gen::generate` takes (parse, derive, emit, format; no I/O)
//! for the driver-arm topology, all its kernels and only the six that CasADi
//! derives in bench/peers, and for spatial chains of 2 to 32 links.

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, SamplingMode, criterion_group, criterion_main};

/// The Rust kernels of CasADi's six in bench/peers/README.md, (a) to (f).
const CASADI_KERNELS: [&str; 6] = [
    "com_positions_and_jacobian",
    "com_convective",
    "constraints_jacobian_and_convective",
    "mass_matrix",
    "tmt_terms",
    "constraints_and_jacobian",
];

/// Chain lengths measured.
const CHAINS: [usize; 5] = [2, 4, 8, 16, 32];

fn read(relative: &str) -> String {
    let path = format!("{}/../{relative}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("cannot read {path}: {e}"))
}

fn generation(c: &mut Criterion) {
    let options = model_gen::Options::default();
    let arm = read("arm-dynamics/models/driver_arm.toml");
    let template = read("tests/models/chain.toml.in");

    let mut group = c.benchmark_group("generation");
    // A generation takes milliseconds to over a second: flat sampling with the
    // minimum sample count keeps the run to about ten generations of the longest.
    group.sampling_mode(SamplingMode::Flat).sample_size(10);
    group.bench_function("arm", |b| {
        b.iter(|| model_gen::generate("models/driver_arm.toml", black_box(&arm), &options).expect("the arm topology generates"))
    });
    // Only the kernels CasADi derives in bench/peers (its (a) to (f)), for a like-for-like comparison.
    let six = model_gen::Options { kernels: Some(CASADI_KERNELS.map(str::to_owned).to_vec()), ..model_gen::Options::default() };
    group.bench_function("arm-six-kernels", |b| {
        b.iter(|| model_gen::generate("models/driver_arm.toml", black_box(&arm), &six).expect("the arm topology generates"))
    });
    for n in CHAINS {
        let source = tests::chain_source(&template, n);
        let name = format!("models/chain.toml.in (n = {n})");
        group.bench_with_input(BenchmarkId::new("chain", n), &source, |b, source| {
            b.iter(|| model_gen::generate(&name, black_box(source), &options).expect("the chain topology generates"))
        });
    }
    group.finish();
}

criterion_group!(benches, generation);
criterion_main!(benches);
