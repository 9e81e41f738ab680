//! The markdown table of the last `peers` bench run (criterion's estimates),
//! with the median of each side and the ratios CasADi/Rust and SymPy/Rust:
//!
//!     cargo bench -p bench --features peers --bench peers
//!     cargo run --release -p bench --features peers --bin peers-report
//!
//! The estimates are read from `$CRITERION_HOME`, `$CARGO_TARGET_DIR/criterion`
//! or the `criterion` directory of the target directory this binary is in; a
//! directory given as the first argument wins.

fn main() {
    let dir = std::env::args_os().nth(1).map_or_else(bench::peers::criterion_dir, std::path::PathBuf::from);
    println!("criterion estimates: {}", dir.display());
    println!("C compiled with {}", bench::peers::C_COMPILER);
    println!("Rust built with RUSTFLAGS = {:?}", bench::peers::RUSTFLAGS);
    println!();
    print!("{}", bench::peers::report(&dir, None));
}
