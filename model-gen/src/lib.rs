#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

pub mod builder;
pub mod diff;
pub mod emit;
pub mod error;
pub mod expr;
pub mod formula;
pub mod kernels;
pub mod kinematics;
pub mod schedule;
pub mod simplify;
pub mod topology;

pub use builder::Config;
pub use error::{Diagnostic, Error};
pub use topology::Topology;

/// Options of [`generate`].
#[derive(Clone, Debug)]
pub struct Options {
    /// The path of the crate that defines the model traits, `::solver` by default.
    pub runtime: String,
}

impl Default for Options {
    fn default() -> Self {
        Options { runtime: "::solver".to_owned() }
    }
}

/// Statistics of one generated kernel.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct KernelStats {
    /// The function's name.
    pub name: &'static str,
    /// Its arithmetic after common-subexpression elimination.
    pub ops: emit::Ops,
    /// Its `let` bindings.
    pub lets: usize,
    /// Its output entries that are not structurally zero, and all its output entries.
    pub nonzeros: (usize, usize),
}

/// The result of a generation: one Rust file.
#[derive(Clone, Debug)]
pub struct GeneratedFile {
    /// `<model name>.rs`.
    pub file_name: String,
    /// The formatted code with its `@generated` header.
    pub content: String,
    /// The model's name.
    pub model: String,
    /// Per-kernel statistics, in emission order.
    pub kernels: Vec<KernelStats>,
    /// Distinct expression nodes derived.
    pub nodes: usize,
}

/// Parses, validates, derives and emits: the whole pipeline, with no I/O.
///
/// `name` names the source in diagnostics and in the generated header.
pub fn generate(name: &str, source: &str, options: &Options) -> Result<GeneratedFile, Error> {
    let topo = Topology::parse(name, source)?;
    generate_topology(&topo, options)
}

/// Derives and emits the code of a validated topology.
pub fn generate_topology(topo: &Topology, options: &Options) -> Result<GeneratedFile, Error> {
    let derived = kinematics::derive(topo);
    let kernels = kernels::kernels(topo, &derived);
    check_finite(topo, &derived, &kernels)?;
    let (content, emitted) = emit::emit_file(topo, &derived, &kernels, &emit::EmitOptions { runtime: options.runtime.clone() })?;
    let stats = emitted
        .iter()
        .map(|k| {
            let all: usize = k.kernel.outputs.iter().map(|o| o.exprs.len()).sum();
            let nz: usize = k.kernel.outputs.iter().map(|o| o.exprs.iter().filter(|&&e| !derived.arena.is_zero(e)).count()).sum();
            KernelStats { name: k.kernel.name, ops: k.ops, lets: k.lets, nonzeros: (nz, all) }
        })
        .collect();
    Ok(GeneratedFile {
        file_name: format!("{}.rs", topo.name),
        content,
        model: topo.name.clone(),
        kernels: stats,
        nodes: derived.arena.len(),
    })
}

/// A literal division by zero (`"1/0"`) folds to a non-finite constant; refuse
/// to emit it rather than produce code that returns infinities.
fn check_finite(topo: &Topology, d: &kinematics::Derived, kernels: &[kernels::Kernel]) -> Result<(), Error> {
    let roots: Vec<expr::ExprId> = kernels.iter().flat_map(|k| k.outputs.iter().flat_map(|o| o.exprs.iter().copied())).collect();
    let mut seen = vec![false; d.arena.len()];
    let mut stack = roots;
    while let Some(e) = stack.pop() {
        if std::mem::replace(&mut seen[e.index()], true) {
            continue;
        }
        if let Some(v) = d.arena.as_const(e) {
            if !v.is_finite() {
                return Err(Error::NonFinite(format!(
                    "error: a formula of `{}` evaluates to {v} (a division by zero or an overflow in its constants)\n  = help: check the numbers in joint, com, at, mass, inertia, gravity and the targets",
                    topo.source_name
                )));
            }
        }
        stack.extend_from_slice(d.arena.node(e).children());
    }
    Ok(())
}
