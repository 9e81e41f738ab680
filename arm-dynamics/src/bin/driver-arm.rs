//! `driver-arm`: the command line of the driver-arm model (thin: the work is in the library).

use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use arm_dynamics::experiments::manoeuvre::Manoeuvre;
use arm_dynamics::experiments::rig::{self, B_STR, Excitation, J_STR, Preload, Rig};
use arm_dynamics::experiments::study::{self, Table};
use arm_dynamics::experiments::sweep::{angle_ranges, write_sweep};
use arm_dynamics::model::generated::NQ;
use arm_dynamics::model::impedance::{DEFAULT_DAMPING, DEFAULT_STIFFNESS, Impedance};
use arm_dynamics::model::params::Params;
use arm_dynamics::model::posture::Arm;
use arm_dynamics::output::AtomicFile;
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
    /// Inverse dynamics of a driver-applied sine of SWA (the thesis's second experiment), as CSV in time.
    Manoeuvre {
        /// Amplitude of the sine [deg].
        #[arg(long, default_value_t = 45.0)]
        amplitude: f64,
        /// Frequency [Hz].
        #[arg(long, default_value_t = 0.5)]
        frequency: f64,
        /// Duration [s].
        #[arg(long, default_value_t = 4.0)]
        duration: f64,
        /// Sampling step [s].
        #[arg(long, default_value_t = 0.01)]
        dt: f64,
        #[command(flatten)]
        arm: ArmArgs,
        /// Write the CSV here instead of standard output.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// The rig of the first experiment in time: arm and free wheel under a motor sweep, as the CSV of a rig log.
    Rig {
        /// The angle the driver holds [deg].
        #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
        swa: f64,
        /// Excitation amplitude [N·m].
        #[arg(long, default_value_t = 1.0)]
        amplitude: f64,
        /// Sweep start frequency [Hz].
        #[arg(long, default_value_t = 0.1)]
        f_start: f64,
        /// Sweep end frequency [Hz].
        #[arg(long, default_value_t = 20.0)]
        f_end: f64,
        /// Duration of the sweep and the log [s].
        #[arg(long, default_value_t = 20.0)]
        duration: f64,
        /// Sampling (and integration) step [s].
        #[arg(long, default_value_t = 0.001)]
        dt: f64,
        /// Integrator: rk4 (explicit) or midpoint (implicit, for a stiff impedance).
        #[arg(long, default_value = "rk4")]
        method: Method,
        #[command(flatten)]
        rig: RigArgs,
        #[command(flatten)]
        arm: ArmArgs,
        /// Write the CSV here instead of standard output.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Identify J_arm, b_arm, c_arm from rig logs: Welch H1 estimate of H_adm, Levenberg–Marquardt fit, CSV, JSON and Bode plots.
    Frf {
        /// The logs (CSV with a header; `driver-arm rig` writes them).
        #[arg(required = true)]
        logs: Vec<PathBuf>,
        #[command(flatten)]
        frf: FrfArgs,
        /// The folder for the results.
        #[arg(long, default_value = "frf")]
        out: PathBuf,
    },
    /// The thesis's figures and a picture of the arm, as PNG and SVG: joint angles, reactions, torques, the arm on the wheel, the rig, the stiffness, the Bode plots.
    Figures {
        /// The folder for the figures.
        #[arg(long, default_value = "figures")]
        out: PathBuf,
        /// Draw only this figure (one of the names `figures` prints).
        #[arg(long)]
        only: Option<String>,
        /// First SWA of the sweeps [deg].
        #[arg(long, default_value_t = -60.0, allow_negative_numbers = true)]
        from: f64,
        /// Last SWA [deg].
        #[arg(long, default_value_t = 60.0, allow_negative_numbers = true)]
        to: f64,
        /// SWA step [deg].
        #[arg(long, default_value_t = 1.0)]
        step: f64,
        #[command(flatten)]
        arm: ArmArgs,
    },
    /// The linearised arm at the wheel, J_arm, b_arm, c_arm and the eigenfrequency against SWA, for the three shoulder settings, as CSV.
    Stiffness {
        /// First SWA [deg].
        #[arg(long, default_value_t = -90.0, allow_negative_numbers = true)]
        from: f64,
        /// Last SWA [deg].
        #[arg(long, default_value_t = 90.0, allow_negative_numbers = true)]
        to: f64,
        /// SWA step [deg].
        #[arg(long, default_value_t = 5.0)]
        step: f64,
        #[command(flatten)]
        rig: RigArgs,
        /// A parameter file (JSON).
        #[arg(long)]
        params: Option<PathBuf>,
        /// Write the CSV here instead of standard output.
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

/// Options of the FRF identification.
#[derive(clap::Args)]
struct FrfArgs {
    /// The time column [s].
    #[arg(long, default_value = "t")]
    time: String,
    /// The excitation torque column, the torque the rig's motor applies [N·m].
    #[arg(long, default_value = "m_dist")]
    torque: String,
    /// The wheel angle column [rad] ("none" for none).
    #[arg(long, default_value = "theta")]
    angle: String,
    /// The angular velocity column [rad/s] ("none" for none: then H_adm is jω times torque → angle).
    #[arg(long, default_value = "omega")]
    velocity: String,
    /// Samples per Welch segment.
    #[arg(long, default_value_t = 8192)]
    segment: usize,
    /// Overlap of the segments, 0 ≤ overlap < 1.
    #[arg(long, default_value_t = 0.875)]
    overlap: f64,
    /// Do not extend the signals by half a segment at both ends with their edge values.
    #[arg(long)]
    no_pad: bool,
    /// The least coherence of a frequency the fit uses.
    #[arg(long, default_value_t = 0.8)]
    coherence: f64,
    /// The band the fit may use [Hz], LO,HI.
    #[arg(long, value_delimiter = ',', num_args = 1, default_values_t = [0.5, 20.0])]
    band: Vec<f64>,
    /// The rig's wheel inertia J_str [kg·m²].
    #[arg(long, default_value_t = J_STR)]
    j_str: f64,
    /// The rig's wheel damping b_str [N·m·s/rad].
    #[arg(long, default_value_t = B_STR)]
    b_str: f64,
}

/// The arm's parameters and shoulder setting.
#[derive(clap::Args)]
struct ArmArgs {
    /// Locked right shoulder abduction α1 [deg] (default: the parameters', −20).
    #[arg(long, allow_negative_numbers = true)]
    alpha1: Option<f64>,
    /// Locked left shoulder abduction α4 [deg] (default: the parameters', 20).
    #[arg(long, allow_negative_numbers = true)]
    alpha4: Option<f64>,
    /// A parameter file (JSON).
    #[arg(long)]
    params: Option<PathBuf>,
}

impl ArmArgs {
    fn params(&self) -> Result<Params, String> {
        let mut p = load_params(&self.params)?;
        p.alpha1_deg = self.alpha1.unwrap_or(p.alpha1_deg);
        p.alpha4_deg = self.alpha4.unwrap_or(p.alpha4_deg);
        p.validate().map_err(|e| e.to_string())?;
        Ok(p)
    }
}

/// The rig: wheel, joint impedance, preload.
#[derive(clap::Args)]
struct RigArgs {
    /// Joint stiffness [N·m/rad]: shoulder flexion β1/β4, humeral rotation γ2/γ3, elbow flexion β2/β3.
    #[arg(long, value_delimiter = ',', num_args = 1, default_values_t = DEFAULT_STIFFNESS)]
    stiffness: Vec<f64>,
    /// Joint damping [N·m·s/rad], in the same order.
    #[arg(long, value_delimiter = ',', num_args = 1, default_values_t = DEFAULT_DAMPING)]
    damping: Vec<f64>,
    /// Wheel inertia J_str [kg·m²].
    #[arg(long, default_value_t = J_STR)]
    j_str: f64,
    /// Wheel damping b_str [N·m·s/rad].
    #[arg(long, default_value_t = B_STR)]
    b_str: f64,
    /// The driver torque held at equilibrium: none, or the steering-torque profile of spec §5 (held by the motor).
    #[arg(long, default_value = "none")]
    preload: PreloadArg,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum PreloadArg {
    None,
    Profile,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum Method {
    Rk4,
    Midpoint,
}

impl RigArgs {
    fn rig(&self, swa_deg: f64) -> Result<Rig, String> {
        let three = |name: &str, v: &[f64]| -> Result<[f64; 3], String> {
            v.try_into().map_err(|_| format!("--{name} takes three values (shoulder, humeral rotation, elbow), found {}", v.len()))
        };
        let impedance = Impedance::symmetric(three("stiffness", &self.stiffness)?, three("damping", &self.damping)?);
        let preload = match self.preload {
            PreloadArg::None => Preload::None,
            PreloadArg::Profile => Preload::Profile,
        };
        Ok(Rig { swa_deg, wheel_inertia: self.j_str, wheel_damping: self.b_str, impedance, preload })
    }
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
            print!("{}", arm_dynamics::model::generated::Model::DESCRIPTION);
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
            let value = arm_dynamics::model::eval::evaluate(&p, &q, &qd, swa);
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
        Command::Manoeuvre { amplitude, frequency, duration, dt, arm, out } => {
            let arm = Arm::new(arm.params()?);
            let m = Manoeuvre { amplitude_deg: amplitude, frequency_hz: frequency, duration_s: duration, dt };
            let rows = write_csv(out.as_deref(), &arm_dynamics::experiments::manoeuvre::header(), |w| {
                m.run(&arm, |s| writeln!(w, "{}", s.csv()))
            })?;
            if let Some(path) = out {
                eprintln!("wrote {rows} rows to {}", path.display());
            }
            Ok(())
        }
        Command::Rig { swa, amplitude, f_start, f_end, duration, dt, method, rig: rig_args, arm, out } => {
            let arm = Arm::new(arm.params()?);
            let rig = rig_args.rig(swa)?;
            for (name, v) in [("--amplitude", amplitude), ("--f-start", f_start), ("--f-end", f_end)] {
                if !(v.is_finite() && v >= 0.0) {
                    return Err(format!("{name} is {v}: give a finite value ≥ 0"));
                }
            }
            let excitation = Excitation::Chirp { amplitude, f_start, f_end, duration };
            let (sys, z0) = rig.system(&arm, excitation).map_err(|e| e.to_string())?;
            let integrator = match method {
                Method::Rk4 => solver::dynamics::Integrator::Rk4 { h: dt },
                Method::Midpoint => solver::dynamics::Integrator::ImplicitMidpoint { h: dt },
            };
            let start = std::time::Instant::now();
            let report =
                write_csv(out.as_deref(), rig::HEADER, |w| rig::run(&sys, &z0, duration, integrator, |s| writeln!(w, "{}", s.csv())))?;
            let wall = start.elapsed().as_secs_f64();
            eprintln!(
                "{} steps of {dt} s: {:.1} s simulated in {:.3} s ({:.0}× real time); largest constraint residual {:.1e} m",
                report.steps,
                report.t_end,
                wall,
                report.t_end / wall,
                report.max_residual
            );
            if let Some(path) = out {
                eprintln!("wrote {} rows to {}", report.steps + 1, path.display());
            }
            Ok(())
        }
        Command::Figures { out, only, from, to, step, arm } => {
            let p = arm.params()?;
            let start = std::time::Instant::now();
            let range = arm_dynamics::figures::SweepRange { from, to, step };
            let drawn = arm_dynamics::figures::run(&p, &range, only.as_deref(), &out).map_err(|e| e.to_string())?;
            println!("wrote {} files in {:.2} s:", drawn.files.len(), start.elapsed().as_secs_f64());
            for f in &drawn.files {
                println!("  {}", f.display());
            }
            for (setting, angles) in &drawn.unreachable {
                eprintln!(
                    "shoulders ({}°, {}°): unreachable, left out of the curves: {}",
                    setting.0,
                    setting.1,
                    angle_ranges(angles, step)
                );
            }
            Ok(())
        }
        Command::Frf { logs, frf, out } => {
            use arm_dynamics::identify::{self, fit::FitOptions, log, welch::WelchOptions};
            let optional = |s: &str| (s != "none").then(|| s.to_owned());
            let columns = log::Columns {
                time: frf.time.clone(),
                torque: frf.torque.clone(),
                angle: optional(&frf.angle),
                velocity: optional(&frf.velocity),
            };
            let band: [f64; 2] =
                frf.band.as_slice().try_into().map_err(|_| format!("--band takes LO,HI in Hz, found {} values", frf.band.len()))?;
            let options = FitOptions { j_str: frf.j_str, b_str: frf.b_str, band: (band[0], band[1]), coherence: frf.coherence };
            let welch = WelchOptions { segment: frf.segment, overlap: frf.overlap, pad: !frf.no_pad };
            let logs = logs.iter().map(|p| log::read(p, &columns)).collect::<Result<Vec<_>, _>>().map_err(|e| e.to_string())?;
            let (results, written) = identify::run(&logs, &welch, &options, &out).map_err(|e| e.to_string())?;
            println!(
                "{:<28} {:>8} {:>20} {:>20} {:>20} {:>14} {:>6} {:>16}",
                "log", "SWA °", "J_arm kg·m²", "b_arm N·m·s/rad", "c_arm N·m/rad", "f_n Hz", "ζ", "RMS dB / °"
            );
            for id in &results {
                let f = &id.fit;
                println!(
                    "{:<28} {:>8} {:>9.5} ± {:<8.5} {:>9.4} ± {:<8.4} {:>9.3} ± {:<8.3} {:>6.3} ± {:<5.3} {:>6.3} {:>7.2} / {:<6.2}",
                    id.source,
                    id.swa_deg.map_or("-".into(), |a| format!("{a:.1}")),
                    f.j_arm,
                    f.sigma[0],
                    f.b_arm,
                    f.sigma[1],
                    f.c_arm,
                    f.sigma[2],
                    f.f_n,
                    f.sigma_f_n,
                    f.zeta,
                    f.rms_gain_db,
                    f.rms_phase_deg
                );
            }
            println!("wrote:");
            for p in written {
                println!("  {}", p.display());
            }
            Ok(())
        }
        Command::Stiffness { from, to, step, rig: rig_args, params, out } => {
            let p = load_params(&params)?;
            check_grid(from, to, step)?;
            let rig = rig_args.rig(0.0)?;
            let grid = solver::sweep::grid(from, to, step);
            let rows = arm_dynamics::experiments::stiffness::table(&p, &rig, &grid);
            let mut failed = Vec::new();
            let n = write_csv(out.as_deref(), arm_dynamics::experiments::stiffness::HEADER, |w| {
                let mut n = 0;
                for r in &rows {
                    match r {
                        Ok(row) => {
                            writeln!(w, "{}", row.csv())?;
                            n += 1;
                        }
                        Err(e) => failed.push(e),
                    }
                }
                Ok::<_, std::io::Error>(Ok::<_, String>(n))
            })?;
            for (setting, swa, e) in &failed {
                eprintln!("shoulders ({}°, {}°), SWA {swa}°: no row: {e}", setting.0, setting.1);
            }
            if let Some(path) = out {
                eprintln!("wrote {n} rows to {}", path.display());
            }
            Ok(())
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

/// Writes a CSV (header, then what `body` writes) to a file atomically or to
/// standard output. `body` returns `Err` for an I/O error and `Ok(Err(e))` for
/// a model error, which leaves no file behind.
fn write_csv<T, E: std::fmt::Display>(
    out: Option<&Path>,
    header: &str,
    body: impl FnOnce(&mut dyn Write) -> std::io::Result<Result<T, E>>,
) -> Result<T, String> {
    match out {
        Some(path) => {
            let io = |e: std::io::Error| format!("cannot write `{}`: {e}", path.display());
            let mut f = AtomicFile::create(path).map_err(io)?;
            writeln!(f, "{header}").map_err(io)?;
            let r = body(&mut f).map_err(io)?.map_err(|e| e.to_string())?;
            f.commit().map_err(io)?;
            Ok(r)
        }
        None => {
            let io = |e: std::io::Error| format!("cannot write to standard output: {e}");
            let stdout = std::io::stdout();
            let mut lock = std::io::BufWriter::new(stdout.lock());
            writeln!(lock, "{header}").map_err(io)?;
            let r = body(&mut lock);
            lock.flush().map_err(io)?;
            r.map_err(io)?.map_err(|e| e.to_string())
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
    let tick = |_: &arm_dynamics::experiments::sweep::Row| {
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
