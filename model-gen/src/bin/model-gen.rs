//! `model-gen`: the generator as a command, for writing the code of a topology
//! to a file, checking that a checked-in copy is current, and seeing the
//! kernels' sizes.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use clap::Parser;

/// `eprintln!` that ignores a failed write: with standard error closed
/// (`model-gen … 2>&-`) or a pipe whose reader is gone, `eprintln!` panics
/// and the exit status becomes 101 instead of the run's own.
macro_rules! say {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($arg)*);
    }};
}

/// Generate flat Rust kernels from a body topology (TOML) or a URDF.
#[derive(Parser)]
#[command(version, about)]
struct Cli {
    /// The topology file, or a URDF.
    topology: PathBuf,
    /// Print the topology file (TOML) a URDF is read as, instead of the code.
    #[arg(long = "topology", conflicts_with_all = ["check", "stats", "kernels"])]
    as_topology: bool,
    /// Write the generated code to this file (default: standard output).
    #[arg(short, long, conflicts_with = "check")]
    out: Option<PathBuf>,
    /// Do not write: exit with an error if this file differs from what would be generated.
    #[arg(long, value_name = "FILE")]
    check: Option<PathBuf>,
    /// How the header and diagnostics name the topology (default: the path as given).
    #[arg(long)]
    name: Option<String>,
    /// The crate that defines the model traits.
    #[arg(long, default_value = "::model_runtime")]
    runtime: String,
    /// Print the kernels' sizes and operation counts on standard error.
    #[arg(long)]
    stats: bool,
    /// Emit only these kernels, comma-separated (default: all); a trait is
    /// implemented only when all the kernels of its methods are emitted.
    #[arg(long, value_name = "NAMES", value_delimiter = ',')]
    kernels: Option<Vec<String>>,
}

/// `model-gen eval`: the model's mass matrix, inverse dynamics, gravity
/// torques and body frames at one state, by interpreting the expression
/// graph (no code is generated or compiled), as JSON on standard output.
#[derive(Parser)]
#[command(name = "model-gen eval", allow_negative_numbers = true)]
struct EvalCli {
    /// The topology file, or a URDF.
    topology: PathBuf,
    /// The coordinates q, comma-separated, in the order of the file's `coordinates`.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true, required = true)]
    q: Vec<f64>,
    /// The rates q̇ (default zeros).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    qdot: Vec<f64>,
    /// The accelerations q̈ (default zeros).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    qddot: Vec<f64>,
    /// The generalized forces τ of the forward dynamics (default zeros).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    tau: Vec<f64>,
    /// The inputs u (default zeros).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    u: Vec<f64>,
    /// A parameter's value, NAME=VALUE (repeatable; the others take the file's defaults).
    #[arg(long = "param", value_name = "NAME=VALUE")]
    params: Vec<String>,
}

fn eval(cli: EvalCli) -> ExitCode {
    let name = cli.topology.to_string_lossy().replace('\\', "/");
    let source = match whole_file::read_input(&cli.topology, model_gen::builder::TOPOLOGY_LIMIT) {
        Ok(s) => s,
        Err(e) => {
            say!("error: cannot read `{}`: {e}", cli.topology.display());
            return ExitCode::FAILURE;
        }
    };
    let topo = match model_gen::Topology::parse(&name, &source) {
        Ok(t) => t,
        Err(e) => {
            say!("{e}");
            return ExitCode::FAILURE;
        }
    };
    let mut params = Vec::new();
    for p in &cli.params {
        let parsed = p.split_once('=').and_then(|(n, v)| Some((n.trim().to_owned(), v.trim().parse::<f64>().ok()?)));
        match parsed {
            Some(pair) => params.push(pair),
            None => {
                say!("error: --param `{p}`: write NAME=VALUE with VALUE a number (e.g. --param l1=0.3)");
                return ExitCode::FAILURE;
            }
        }
    }
    let state = model_gen::eval::State { q: cli.q, qdot: cli.qdot, qddot: cli.qddot, tau: cli.tau, inputs: cli.u, params };
    match model_gen::eval::evaluate(&topo, &state) {
        Ok(e) => {
            use std::io::Write;
            match std::io::stdout().lock().write_all(e.to_json().as_bytes()) {
                Ok(()) => ExitCode::SUCCESS,
                Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => ExitCode::from(141),
                Err(e) => {
                    say!("error: cannot write to standard output: {e}");
                    ExitCode::FAILURE
                }
            }
        }
        Err(e) => {
            say!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

/// `model-gen robot.urdf --topology`: the TOML a URDF is read as, written as the code would be.
fn as_topology(cli: &Cli, name: &str, source: &str) -> ExitCode {
    if !source.trim_start().starts_with('<') {
        say!("error: `{}` is a topology file already: --topology prints the topology a URDF is read as", cli.topology.display());
        return ExitCode::FAILURE;
    }
    let text = match model_gen::urdf::parse(source, name) {
        Ok(robot) => model_gen::urdf::convert(&robot),
        Err(e) => {
            say!("error: {e}");
            return ExitCode::FAILURE;
        }
    };
    write_out(cli.out.as_deref(), text.as_bytes())
}

/// Writes `bytes` to `path` (whole or not at all), or to standard output.
fn write_out(path: Option<&std::path::Path>, bytes: &[u8]) -> ExitCode {
    match path {
        Some(path) => match model_gen::builder::write_file_if_changed(path, bytes) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                say!("{e}");
                ExitCode::FAILURE
            }
        },
        None => {
            use std::io::Write;
            let mut out = std::io::stdout().lock();
            match out.write_all(bytes).and_then(|()| out.flush()) {
                Ok(()) => ExitCode::SUCCESS,
                // A closed pipe (`model-gen arm.toml | head`): end quietly, as `cat` does.
                Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => ExitCode::from(141),
                Err(e) => {
                    say!("error: cannot write to standard output: {e}");
                    ExitCode::FAILURE
                }
            }
        }
    }
}

fn main() -> ExitCode {
    // `model-gen eval FILE …`: a subcommand beside the generator's own
    // arguments (a topology file named `eval` is written `./eval`).
    if std::env::args_os().nth(1).is_some_and(|a| a == "eval") {
        let args = std::env::args_os().enumerate().filter(|(k, _)| *k != 1).map(|(_, a)| a);
        return eval(EvalCli::parse_from(args));
    }
    let cli = Cli::parse();
    let name = cli.name.clone().unwrap_or_else(|| cli.topology.to_string_lossy().replace('\\', "/"));
    let source = match whole_file::read_input(&cli.topology, model_gen::builder::TOPOLOGY_LIMIT) {
        Ok(s) => s,
        Err(e) => {
            say!("error: cannot read `{}`: {e}", cli.topology.display());
            return ExitCode::FAILURE;
        }
    };
    if cli.as_topology {
        return as_topology(&cli, &name, &source);
    }
    let start = Instant::now();
    let file = match model_gen::generate(&name, &source, &model_gen::Options { runtime: cli.runtime.clone(), kernels: cli.kernels.clone() })
    {
        Ok(f) => f,
        Err(e) => {
            say!("{e}");
            return ExitCode::FAILURE;
        }
    };
    let elapsed = start.elapsed();
    if cli.stats {
        say!(
            "model `{}`: {} expression nodes, {} bytes of Rust, generated in {:.1} ms",
            file.model,
            file.nodes,
            file.content.len(),
            elapsed.as_secs_f64() * 1e3
        );
        say!("{:<27} {:>9} {:>6} {:>6} {:>6} {:>5} {:>5}", "kernel", "nonzeros", "lets", "add", "mul", "div", "trig");
        for k in &file.kernels {
            say!(
                "{:<27} {:>9} {:>6} {:>6} {:>6} {:>5} {:>5}",
                k.name,
                format!("{}/{}", k.nonzeros.0, k.nonzeros.1),
                k.lets,
                k.ops.add,
                k.ops.mul,
                k.ops.div,
                k.ops.trig
            );
        }
        for c in &file.choices {
            let mut weighed: Vec<String> = c.tmt_ops.iter().map(|t| format!("TMT {t}")).collect();
            weighed.extend(c.candidates.iter().map(|(name, ops)| format!("{name} {ops}")));
            let taken = if c.tmt { "TMT" } else { c.recursive };
            say!("{}: {} operations; taken: {taken}", c.quantity, weighed.join(", "));
        }
    }
    if let Some(target) = &cli.check {
        return match std::fs::read_to_string(target) {
            Ok(existing) if existing == file.content => ExitCode::SUCCESS,
            Ok(_) => {
                say!(
                    "error: `{}` is not the code of `{}`: regenerate it with `model-gen {} --name {} -o {}`",
                    target.display(),
                    cli.topology.display(),
                    cli.topology.display(),
                    name,
                    target.display()
                );
                ExitCode::FAILURE
            }
            Err(e) => {
                say!("error: cannot read `{}`: {e}", target.display());
                ExitCode::FAILURE
            }
        };
    }
    write_out(cli.out.as_deref(), file.content.as_bytes())
}
