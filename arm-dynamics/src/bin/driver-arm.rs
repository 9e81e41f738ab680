//! `driver-arm`: the command line of the driver-arm model (thin: the work is in the library).

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use arm_dynamics::generated::NQ;
use arm_dynamics::output::{AtomicFile, angle_ranges, write_sweep};
use arm_dynamics::params::Params;
use arm_dynamics::posture::Arm;
use arm_dynamics::study::{self, Table};
use clap::{Parser, Subcommand};
use solver::model::Described;

/// The driver's arms on the steering wheel (thesis ch. 4; spec driver-arm.md).
#[derive(Parser)]
#[command(version, about, allow_negative_numbers = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// The thesis's study: the three shoulder settings over SWA −60°…60°, as CSVs in a folder, with a table of what the model shows.
    Study {
        /// The folder for the CSVs and findings.txt.
        #[arg(long, default_value = "study")]
        out: PathBuf,
        /// Angle step [deg].
        #[arg(long, default_value_t = 1.0)]
        step: f64,
        /// A parameter file (JSON, the names of `driver-arm params`).
        #[arg(long)]
        params: Option<PathBuf>,
    },
    /// Posture, joint torques and reactions over a range of SWA, as the CSV of spec §8.
    Sweep {
        /// Locked right shoulder abduction α1 [deg] (default: the parameters', −20).
        #[arg(long, allow_negative_numbers = true)]
        alpha1: Option<f64>,
        /// Locked left shoulder abduction α4 [deg] (default: the parameters', 20).
        #[arg(long, allow_negative_numbers = true)]
        alpha4: Option<f64>,
        /// First SWA [deg].
        #[arg(long, default_value_t = -60.0, allow_negative_numbers = true)]
        from: f64,
        /// Last SWA [deg].
        #[arg(long, default_value_t = 60.0, allow_negative_numbers = true)]
        to: f64,
        /// SWA step [deg].
        #[arg(long, default_value_t = 1.0)]
        step: f64,
        /// A parameter file (JSON).
        #[arg(long)]
        params: Option<PathBuf>,
        /// Write the CSV here instead of standard output.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// The parameters in use, as JSON (the format `--params` reads back).
    Params {
        /// A parameter file (JSON).
        #[arg(long)]
        params: Option<PathBuf>,
    },
    /// The kernels at one state, as JSON: x, T, g_conv, hands, C, C_q, C_conv, Mbar, tau_static.
    Eval {
        /// The eight coordinates (α1, α4, β1, β2, β3, β4, γ2, γ3) [rad], comma-separated.
        #[arg(long, value_delimiter = ',', allow_hyphen_values = true, num_args = 1)]
        q: Vec<f64>,
        /// Their rates [rad/s], comma-separated (default: zero).
        #[arg(long, value_delimiter = ',', allow_hyphen_values = true, num_args = 1)]
        qdot: Vec<f64>,
        /// The steering wheel angle [deg].
        #[arg(long, allow_negative_numbers = true)]
        swa: f64,
        /// A parameter file (JSON).
        #[arg(long)]
        params: Option<PathBuf>,
    },
    /// The generated model: coordinates, bodies, points, constraints and kernels with their sizes.
    Summary,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli.command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("error: {message}");
            ExitCode::FAILURE
        }
    }
}

fn load_params(path: &Option<PathBuf>) -> Result<Params, String> {
    match path {
        Some(p) => Params::from_file(p).map_err(|e| e.to_string()),
        None => Ok(Params::default()),
    }
}

fn run(command: Command) -> Result<(), String> {
    match command {
        Command::Summary => {
            print!("{}", arm_dynamics::generated::Model::DESCRIPTION);
            Ok(())
        }
        Command::Params { params } => {
            println!("{}", load_params(&params)?.to_json());
            Ok(())
        }
        Command::Eval { q, qdot, swa, params } => {
            let p = load_params(&params)?;
            let q: [f64; NQ] = q.try_into().map_err(|v: Vec<f64>| format!("--q needs the {NQ} coordinates, found {}", v.len()))?;
            let qd: [f64; NQ] = if qdot.is_empty() {
                [0.0; NQ]
            } else {
                qdot.try_into().map_err(|v: Vec<f64>| format!("--qdot needs {NQ} rates, found {}", v.len()))?
            };
            if let Some(bad) = q.iter().chain(&qd).chain(std::iter::once(&swa)).find(|v| !v.is_finite()) {
                return Err(format!("the state must be finite numbers, found {bad}"));
            }
            let value = arm_dynamics::eval::evaluate(&p, &q, &qd, swa);
            println!("{}", serde_json::to_string_pretty(&value).map_err(|e| e.to_string())?);
            Ok(())
        }
        Command::Sweep { alpha1, alpha4, from, to, step, params, out } => {
            let mut p = load_params(&params)?;
            p.alpha1_deg = alpha1.unwrap_or(p.alpha1_deg);
            p.alpha4_deg = alpha4.unwrap_or(p.alpha4_deg);
            p.validate().map_err(|e| e.to_string())?;
            sweep(p, from, to, step, out.as_deref())
        }
        Command::Study { out, step, params } => {
            let p = load_params(&params)?;
            check_grid(-60.0, 60.0, step)?;
            let findings = study::run(&p, &out, -60.0, 60.0, step).map_err(|e| e.to_string())?;
            let table = Table(&findings).to_string();
            let summary = out.join("findings.txt");
            let mut f = AtomicFile::create(&summary).map_err(|e| format!("cannot write `{}`: {e}", summary.display()))?;
            f.write_all(table.as_bytes()).and_then(|()| f.commit()).map_err(|e| format!("cannot write `{}`: {e}", summary.display()))?;
            print!("{table}");
            println!("wrote:");
            for s in &findings {
                println!("  {} ({} rows)", s.file.display(), s.rows);
                if !s.unreachable.is_empty() {
                    let angles: Vec<f64> = s.unreachable.iter().map(|(a, _)| *a).collect();
                    eprintln!(
                        "shoulders ({}°, {}°): unreachable at {}: {}",
                        s.setting.0,
                        s.setting.1,
                        angle_ranges(&angles, step),
                        s.unreachable[0].1
                    );
                }
            }
            println!("  {}", summary.display());
            Ok(())
        }
    }
}

fn check_grid(from: f64, to: f64, step: f64) -> Result<(), String> {
    if !(step.is_finite() && step > 0.0) {
        return Err(format!("--step must be a positive number of degrees, found {step}"));
    }
    if !(from.is_finite() && to.is_finite()) || to < from {
        return Err(format!("--from {from} --to {to}: the range must be finite with --from ≤ --to"));
    }
    if (to - from) / step > 1e8 {
        return Err(format!("--from {from} --to {to} --step {step} is more than 10⁸ angles; use a larger step"));
    }
    Ok(())
}

fn sweep(p: Params, from: f64, to: f64, step: f64, out: Option<&Path>) -> Result<(), String> {
    check_grid(from, to, step)?;
    let grid = solver::sweep::grid(from, to, step);
    let arm = Arm::new(p);
    let bar = (grid.len() > 20_000 && std::io::stderr().is_terminal()).then(|| indicatif::ProgressBar::new(grid.len() as u64));
    let tick = |_: &arm_dynamics::row::Row| {
        if let Some(b) = &bar {
            b.inc(1);
        }
    };
    let report = match out {
        Some(path) => {
            let mut f = AtomicFile::create(path).map_err(|e| format!("cannot write `{}`: {e}", path.display()))?;
            let r = write_sweep(&arm, &grid, &mut f, tick).map_err(|e| format!("cannot write `{}`: {e}", path.display()))?;
            let r = r.map_err(|e| e.to_string())?;
            f.commit().map_err(|e| format!("cannot write `{}`: {e}", path.display()))?;
            r
        }
        None => {
            let stdout = std::io::stdout();
            let mut lock = std::io::BufWriter::new(stdout.lock());
            let r = write_sweep(&arm, &grid, &mut lock, tick).map_err(|e| format!("cannot write to standard output: {e}"))?;
            lock.flush().map_err(|e| format!("cannot write to standard output: {e}"))?;
            r.map_err(|e| e.to_string())?
        }
    };
    if let Some(b) = bar {
        b.finish_and_clear();
    }
    if !report.unreachable.is_empty() {
        let angles: Vec<f64> = report.unreachable.iter().map(|(a, _)| *a).collect();
        eprintln!("unreachable ({} of {} angles, no row): {}", angles.len(), grid.len(), angle_ranges(&angles, step));
        eprintln!("  first: {}", report.unreachable[0].1);
    }
    if let Some(path) = out {
        eprintln!("wrote {} rows to {}", report.summary.solved, path.display());
    }
    Ok(())
}
