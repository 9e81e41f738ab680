//! How generation and the kernels grow with the bodies (issue 17): a markdown
//! table for spatial chains and binary trees of N = 2..=64 bodies.
//!
//! Per model: the time `model_gen::generate` takes for the robot kernels
//! (`body_frames`, `frame_jacobians`, `mass_matrix`, `inverse_dynamics`,
//! `forward_dynamics`; median of a few runs, wall clock), the operations of
//! each of those kernels after common-subexpression elimination (as the
//! generator counts them), and which expressions the cost model took for the
//! mass matrix (TMT or recursive; `model_gen::kinematics::Choice`).
//!
//! The chain is `tests/models/chain.toml.in` (link k hangs from link k − 1);
//! the tree is the same links with link k hanging from link ⌊k/2⌋, a complete
//! binary tree of depth log₂ N.
//!
//! Usage: `cargo run --release -p bench --bin scaling-report [-- RUNS]`
//! (RUNS: generations timed per model, 3 by default).

use bench::report::{read, time_generation};
use model_gen::Options;

/// The kernels a robotics user calls.
const ROBOT_KERNELS: [&str; 5] = ["body_frames", "frame_jacobians", "mass_matrix", "inverse_dynamics", "forward_dynamics"];

/// The body counts measured.
const SIZES: [usize; 6] = [2, 4, 8, 16, 32, 64];

/// The chain template with link k hanging from link ⌊k/2⌋ instead of k − 1.
fn tree_source(chain: &str, n: usize) -> String {
    let mut out = chain.to_owned();
    for k in (2..=n).rev() {
        let (from, to) =
            (format!("name = \"link_{k}\"\nparent = \"link_{}\"", k - 1), format!("name = \"link_{k}\"\nparent = \"link_{}\"", k / 2));
        out = out.replacen(&from, &to, 1);
    }
    out.replace(&format!("name = \"chain_{n}\""), &format!("name = \"tree_{n}\""))
}

fn main() {
    let runs = std::env::args().nth(1).map_or(3, |a| a.parse().unwrap_or_else(|_| panic!("RUNS is a count, not `{a}`")));
    let template = read("tests/models/chain.toml.in");
    println!("| model | N | generation (s) | frames | frame Jacobians | M̄ | M̄ from | inverse dynamics | forward dynamics |");
    println!("|---|---|---|---|---|---|---|---|---|");
    for shape in ["chain", "tree"] {
        for n in SIZES {
            let chain = tests::chain_source(&template, n);
            let source = if shape == "chain" { chain } else { tree_source(&chain, n) };
            let name = format!("{shape} (n = {n})");
            let topo = model_gen::Topology::parse(&name, &source).unwrap_or_else(|e| panic!("{name}: {e}"));
            let derived = model_gen::kinematics::derive(&topo);
            let from =
                derived.choices.iter().find(|c| c.quantity == "mass_matrix").map_or("?", |c| if c.tmt { "TMT" } else { c.recursive });
            let robot = Options { kernels: Some(ROBOT_KERNELS.map(str::to_owned).to_vec()), ..Options::default() };
            let (file, time) = time_generation(&name, &source, &robot, runs);
            let ops = |k: &str| file.kernels.iter().find(|s| s.name == k).map_or(0, |s| s.ops.total());
            println!(
                "| {shape} | {n} | {:.3} | {} | {} | {} | {from} | {} | {} |",
                time.as_secs_f64(),
                ops("body_frames"),
                ops("frame_jacobians"),
                ops("mass_matrix"),
                ops("inverse_dynamics"),
                ops("forward_dynamics")
            );
        }
    }
}
