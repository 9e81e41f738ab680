//! `driver-arm`: the command line of the driver-arm model. Each command
//! parses, calls the library and writes; the parser, the writer, the errors
//! and the reports are `arm_dynamics::cli`.

use std::process::ExitCode;
use std::time::Instant;

use arm_dynamics::cli::args::{self, Command, Joints, ModelName};
use arm_dynamics::cli::assist_args::{RackChoice, TargetChoice, TyreArg};
use arm_dynamics::cli::report::Failures;
use arm_dynamics::cli::{Cli, Error, Kind, Progress, Target, report, say_text};
use arm_dynamics::experiments::assist::{self as experiments_assist, AssistError};
use arm_dynamics::experiments::manoeuvre::{self, Manoeuvre};
use arm_dynamics::experiments::rig::Rig;
use arm_dynamics::experiments::stiffness::StiffnessRow;
use arm_dynamics::experiments::thesis_stiffness::ThesisRow;
use arm_dynamics::experiments::variant_rig::RigRun;
use arm_dynamics::experiments::variants::VariantSweep;
use arm_dynamics::experiments::{muscle_table, rig, stiffness, study, sweep, thesis_stiffness, variant_study};
use arm_dynamics::figures::bode;
use arm_dynamics::identify::log;
use arm_dynamics::model::{eval, posture::Arm};
use arm_dynamics::say;
use clap::Parser;
use solver::model::Described;
use solver::sweep::Values;

/// What a unit of each long run costs: the CPU seconds of one sample or
/// angle and the bytes of its CSV row, measured on a release build of this
/// 2-core machine (arm-dynamics/README.md, "Long runs"). They only decide
/// when a progress bar is worth drawing and when a run is absurd enough to
/// warn of, so rough figures do.
mod cost {
    /// `rig`, eight-hinge, one RK4 sample (200 001 in 1.8 s, 18 MB).
    pub const RIG: (f64, f64) = (9e-6, 91.0);
    /// `rig --model wrist`, one sample (20 001 in 0.32 s, 4.4 MB).
    pub const VARIANT_RIG: (f64, f64) = (1.6e-5, 222.0);
    /// `manoeuvre`, one sample (400 001 in 6.0 s, 247 MB).
    pub const MANOEUVRE: (f64, f64) = (1.5e-5, 617.0);
    /// `sweep`, one angle (10⁷ in 173 s, 8.3 GB).
    pub const SWEEP: (f64, f64) = (1.7e-5, 831.0);
    /// `stiffness`, one angle of one shoulder setting (5403 in 0.07 s, 0.8 MB).
    pub const STIFFNESS: (f64, f64) = (1.3e-5, 147.0);
    /// `thesis-stiffness`, one angle of one shoulder setting (1083 in 0.03 s, 0.66 MB).
    pub const THESIS: (f64, f64) = (2.8e-5, 609.0);
    /// `muscles`, one angle (61 in 0.06 s, 117 kB).
    pub const MUSCLES: (f64, f64) = (1e-3, 1922.0);
    /// `population`, one driver over the default 121 angles on one thread (200 in 0.35 s; bench/README.md,
    /// "Populations"); its files are the same size for any N.
    pub const POPULATION: (f64, f64) = (1.75e-3, 0.0);
}

/// Three values of `--stiffness` or `--damping`, already checked by `RigArgs::rig`.
fn exactly3(v: &[f64]) -> [f64; 3] {
    std::array::from_fn(|k| v.get(k).copied().unwrap_or(f64::NAN))
}

/// Says, before the work starts, what an absurd run would cost ([`report::long_run`]).
fn warn_if_long(count: usize, unit: &str, (seconds, bytes): (f64, f64), change: &str) {
    if let Some(w) = report::long_run(count as f64, unit, seconds, bytes, change) {
        say_text(&w);
    }
}

/// The samples of a time run of `duration` at `dt` (checked by [`args::timing`]).
fn samples(duration: f64, dt: f64) -> usize {
    (duration / dt).round() as usize + 1
}

fn main() -> ExitCode {
    // A usage error exits here, with clap's message and status 2.
    let cli = Cli::parse();
    arm_dynamics::cli::on_interrupt();
    match run(cli.command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) if e.kind() == Kind::ClosedPipe => ExitCode::from(Kind::ClosedPipe.code()),
        Err(e) => {
            say!("error: {e}");
            ExitCode::from(e.kind().code())
        }
    }
}

fn run(command: Command) -> Result<(), Error> {
    match command {
        Command::Summary => Target::Stdout.text(&arm_dynamics::model::generated::Model::DESCRIPTION.to_string()),
        Command::Params { params } => Target::Stdout.text(&(params.load()?.to_json() + "\n")),
        Command::Eval { q, qdot, swa, params } => {
            let (p, (q, qd)) = (params.load()?, args::state(&q, &qdot, swa)?);
            let value = eval::evaluate(&p, &q, &qd, swa);
            Target::Stdout.text(&(serde_json::to_string_pretty(&value).map_err(|e| Error::Stdout(e.into()))? + "\n"))
        }
        Command::Sweep { arm, from, to, step, model, out } if !matches!(model.model, ModelName::EightHinge | ModelName::FreeAbduction) => {
            let (p, target) = (arm.params()?, Target::new(out.as_deref()));
            // The redundant models solve their equilibria over the whole grid at once
            // (`Redundant::sweep`), so their grid is a vector, of at most 10⁶ angles.
            let grid = args::whole_grid(&args::grid(from, to, step)?, model.model.name())?;
            let variant = model.model.variant().expect("a redundant variant");
            let joints = model.new_joints()?;
            let found =
                variant.sweep(&p, &Rig::default(), &joints, &grid, model.posture_law.law()).map_err(|e| Error::Value(e.to_string()))??;
            let mut missing = Failures::default();
            found.missing.iter().for_each(|(swa, e)| missing.push(format_args!("SWA {swa}°: no equilibrium: {e}")));
            require_rows(found.rows.len(), &missing)?;
            target.csv(&found.header(), |w| {
                found.rows.iter().try_for_each(|r| writeln!(w, "{}", VariantSweep::line(r))).map(Ok::<(), Error>)
            })?;
            say_text(&missing.text());
            target.note_rows(found.rows.len());
            Ok(())
        }
        Command::Sweep { arm, from, to, step, model, out } if model.model == ModelName::FreeAbduction => {
            let (arm, target) = (Arm::new(arm.params()?), Target::new(out.as_deref()));
            let grid = args::whole_grid(&args::grid(from, to, step)?, model.model.name())?;
            let (rows, missing) = target.write_csv(|w| {
                let found = sweep::write_sweep_free_abduction(&arm, &grid, model.posture_law.law(), w)?;
                Ok(found.map_err(Error::from).and_then(|(rows, missing)| match missing.first() {
                    Some((swa, e)) if rows == 0 => {
                        Err(Error::NoResult(format!("no angle of the sweep has an equilibrium (SWA {swa}°: {e})")))
                    }
                    _ => Ok((rows, missing)),
                }))
            })?;
            let mut said = Failures::default();
            missing.iter().for_each(|(swa, e)| said.push(format_args!("SWA {swa}°: no equilibrium: {e}")));
            say_text(&said.text());
            target.note_rows(rows);
            Ok(())
        }
        Command::Sweep { arm, from, to, step, model: _, out } => {
            let (arm, grid) = (Arm::new(arm.params()?), args::grid(from, to, step)?);
            warn_if_long(grid.len(), "angles", cost::SWEEP, "use a larger --step or a shorter --from … --to");
            let (target, progress) = (Target::new(out.as_deref()), Progress::timed(grid.len(), cost::SWEEP.0));
            let report = target.write_csv(|w| {
                let report = sweep::stream_sweep(&arm, &grid, step, w, |_| progress.tick())?;
                Ok(report.map_err(Error::from).and_then(|r| match &r.unreachable.first {
                    Some((swa, e)) if r.summary.solved == 0 => {
                        Err(Error::NoResult(format!("the hands reach no angle of the sweep (SWA {swa}°: {e})")))
                    }
                    _ => Ok(r),
                }))
            })?;
            drop(progress);
            say_text(&report::sweep_unreachable(&report, grid.len()));
            target.note_rows(report.summary.solved);
            Ok(())
        }
        Command::Fmu { out, input, library, run, rig: rig_args, arm } => {
            use arm_dynamics::cli::fmu as export;
            use arm_dynamics::fmu::{InputMode, Method as FmuMethod, Settings};
            // The checks of `rig` on the same options, so that an FMU is never written with start values it refuses.
            let p = arm.params()?;
            let (rig, excitation) = run.rig(&rig_args)?;
            let args::RunArgs { swa, amplitude, f_start, f_end, duration, dt, method, order: _ } = run;
            // The posture at --swa: an FMU that cannot initialise is not written.
            rig.system(&Arm::new(p.clone()), excitation)?;
            let settings = Settings {
                params: p,
                stiffness: exactly3(&rig_args.stiffness),
                damping: exactly3(&rig_args.damping),
                j_str: rig.wheel_inertia,
                b_str: rig.wheel_damping,
                preload: rig.preload,
                swa_deg: swa,
                amplitude,
                f_start,
                f_end,
                duration,
                dt,
                method: match method {
                    args::Method::Rk4 => FmuMethod::Rk4,
                    args::Method::Midpoint => FmuMethod::Midpoint,
                    args::Method::Partitioned => FmuMethod::Partitioned,
                    args::Method::Adams | args::Method::AdamsBashforth => {
                        return Err(Error::Value(
                            "an FMU's input may jump at every communication step, which a multistep method's history straddles: use --method rk4, midpoint or partitioned".into(),
                        ));
                    }
                },
                input_mode: match input {
                    args::InputArg::Torque => InputMode::Torque,
                    args::InputArg::Angle => InputMode::Angle,
                },
            };
            settings.checked().map_err(|e| Error::Value(e.to_string()))?;
            let path = export::library_path(library.as_deref())?;
            let so = export::read_library(&path, library.is_some())?;
            let bytes = export::package(&settings, &so).map_err(|source| Error::Write { path: out.clone(), source })?;
            Target::new(Some(&out)).write(|w| w.write_all(&bytes).map(Ok::<(), Error>))?;
            say!(
                "wrote {} ({} bytes; FMI 2.0 co-simulation, input mode {input:?}, guid {}; library {})",
                out.display(),
                bytes.len(),
                arm_dynamics::fmu::guid(&settings),
                path.display()
            );
            Ok(())
        }
        Command::Manoeuvre { amplitude, frequency, duration, dt, arm, out } => {
            args::timing(duration, dt)?;
            args::resolved("--frequency", frequency, dt)?;
            let arm = Arm::new(arm.params()?);
            let m = Manoeuvre { amplitude_deg: amplitude, frequency_hz: frequency, duration_s: duration, dt };
            let n = samples(duration, dt);
            warn_if_long(n, "samples", cost::MANOEUVRE, "use a larger --dt or a shorter --duration");
            let (target, progress) = (Target::new(out.as_deref()), Progress::timed(n, cost::MANOEUVRE.0));
            let rows = target.csv(&manoeuvre::header(), |w| {
                m.run(&arm, |s| {
                    progress.tick();
                    writeln!(w, "{}", s.csv())
                })
            })?;
            drop(progress);
            target.note_rows(rows);
            Ok(())
        }
        Command::Rig { run, rig: rig_args, model, arm, out } if model.model.variant().is_some() => {
            let p = arm.params()?;
            let (rig, excitation) = run.rig(&rig_args)?;
            let variant = model.model.variant().expect("a redundant variant");
            let how = RigRun { excitation, duration: run.duration, integrator: run.integrator() };
            let (joints, law) = (model.new_joints()?, model.posture_law.law());
            let n = run.samples();
            warn_if_long(n, "samples", cost::VARIANT_RIG, "use a larger --dt or a shorter --duration");
            let (target, start, progress) = (Target::new(out.as_deref()), Instant::now(), Progress::timed(n, cost::VARIANT_RIG.0));
            let finished = target.csv(&variant.rig_header(), |w| {
                variant.rig(&p, &rig, &joints, law, &how, |s| {
                    progress.tick();
                    writeln!(w, "{}", s.csv())
                })
            })?;
            drop(progress);
            say_text(&report::rig_run(&finished, run.dt, start.elapsed()));
            target.note_rows(finished.steps + 1);
            Ok(())
        }
        Command::Rig { run, rig: rig_args, model: _, arm, out } => {
            let arm = Arm::new(arm.params()?);
            let (rig, excitation) = run.rig(&rig_args)?;
            let (sys, z0) = rig.system(&arm, excitation)?;
            let n = run.samples();
            warn_if_long(n, "samples", cost::RIG, "use a larger --dt or a shorter --duration");
            let (target, start, progress) = (Target::new(out.as_deref()), Instant::now(), Progress::timed(n, cost::RIG.0));
            let finished = target.csv(rig::HEADER, |w| {
                rig::run(&sys, &z0, run.duration, run.integrator(), |s| {
                    progress.tick();
                    writeln!(w, "{}", s.csv())
                })
            })?;
            drop(progress);
            say_text(&report::rig_run(&finished, run.dt, start.elapsed()));
            target.note_rows(finished.steps + 1);
            Ok(())
        }
        Command::Figures { out, only, from, to, step, arm, model } => {
            let (p, start) = (arm.params()?, Instant::now());
            let range = arm_dynamics::figures::SweepRange { from, to, step };
            let drawn = match model.model.variant() {
                None => arm_dynamics::figures::run(&p, &range, only.as_deref(), &out)?,
                Some(variant) => {
                    let chosen = variant_study::Model { variant, joints: model.new_joints()?, law: model.posture_law.law() };
                    arm_dynamics::figures::variants::run(&chosen, &p, &range, only.as_deref(), &out)?
                }
            };
            Target::Stdout.text(&report::figures(&drawn, start.elapsed()))?;
            say_text(&report::figures_unreachable(&drawn, step));
            Ok(())
        }
        Command::Frf { logs, frf, out } => {
            let (columns, welch, fit) = (frf.columns(), frf.welch()?, frf.fit()?);
            let logs = logs.iter().map(|p| log::read(p, &columns)).collect::<Result<Vec<_>, _>>()?;
            let (results, written) = bode::write_identification(&logs, &welch, &fit, frf.pooled, &out)?;
            eprint!("{}", report::frf_warnings(&results));
            Target::Stdout.text(&report::fits(&results, &written))
        }
        Command::Stiffness { range, rig: rig_args, model, joints, muscles, params, out } => {
            let (p, grid, rig) = (params.load()?, range.grid()?, rig_args.rig(0.0)?);
            let target = Target::new(out.as_deref());
            let Some(variant) = model.model.variant() else {
                let mut joints = args::joint_impedance(joints, &rig, &muscles)?;
                let n = 3 * grid.len();
                warn_if_long(n, "angles (three shoulder settings)", cost::STIFFNESS, "use a larger --step or a shorter --from … --to");
                let (progress, mut failures) = (Progress::timed(n, cost::STIFFNESS.0), Failures::default());
                let rows = target.csv(stiffness::HEADER, |w| {
                    let mut rows = 0;
                    let impedance = |arm: &_, swa, q0: &_, tau0: &_| joints.at(arm, swa, q0, tau0);
                    let sink = table_sink(w, &mut rows, &mut failures, &progress, StiffnessRow::csv, report::stiffness_failure);
                    stiffness::each_with(&p, &rig, &grid, impedance, sink)?;
                    Ok(require_rows(rows, &failures))
                })?;
                drop(progress);
                say_text(&failures.text());
                target.note_rows(rows);
                return Ok(());
            };
            // The redundant models solve their equilibria over the whole grid at once
            // (`Redundant::sweep`), so their grid is a vector, of at most 10⁶ angles,
            // and their table is collected.
            let grid = args::whole_grid(&grid, model.model.name())?;
            let (new_joints, law) = (model.new_joints()?, model.posture_law.law());
            let csv = match joints {
                Joints::Constant => variant.csv(&p, &rig, &new_joints, &grid, law),
                Joints::Muscles => variant.csv_with_muscles(&p, &rig, &new_joints, &grid, law, &muscles.options()?),
            }
            .map_err(|e| Error::Value(e.to_string()))?;
            let mut failures = Failures::default();
            csv.failures.iter().for_each(|f| failures.push(report::stiffness_failure(f)));
            require_rows(csv.lines.len(), &failures)?;
            target.csv(&csv.header, |w| csv.lines.iter().try_for_each(|l| writeln!(w, "{l}")).map(Ok::<(), Error>))?;
            say_text(&failures.text());
            target.note_rows(csv.lines.len());
            Ok(())
        }
        Command::Muscles { arm, range, swa, json, muscles, out } => {
            let (arm, options, target) = (Arm::new(arm.params()?), muscles.options()?, Target::new(out.as_deref()));
            match swa {
                Some(swa) => {
                    let at = muscle_table::at_angle(&arm, swa, &options, None)?;
                    if json {
                        target.text(&(serde_json::to_string_pretty(&muscle_table::json(&at)).map_err(|e| Error::Stdout(e.into()))? + "\n"))
                    } else {
                        target.csv(&muscle_table::header(), |w| writeln!(w, "{}", muscle_table::row(&at)).map(Ok::<(), Error>))
                    }
                }
                None => {
                    let grid = range.grid()?;
                    warn_if_long(grid.len(), "angles", cost::MUSCLES, "use a larger --step or a shorter --from … --to");
                    let (progress, mut failures) = (Progress::timed(grid.len(), cost::MUSCLES.0), Failures::default());
                    let rows = target.csv(&muscle_table::header(), |w| {
                        let mut rows = 0;
                        muscle_table::sweep_each(&arm, &grid, &options, |r| {
                            progress.tick();
                            match r {
                                Ok(at) => {
                                    rows += 1;
                                    writeln!(w, "{}", muscle_table::row(&at))
                                }
                                Err(e) => {
                                    failures.push(report::muscle_failure(&e));
                                    Ok(())
                                }
                            }
                        })?;
                        Ok(require_rows(rows, &failures))
                    })?;
                    drop(progress);
                    say_text(&failures.text());
                    target.note_rows(rows);
                    Ok(())
                }
            }
        }
        Command::Population { population: args, rig: rig_args, out } => {
            use arm_dynamics::experiments::population::{self, Timing, engine::PerDriver};
            let (options, rig, pool) = (args.options()?, rig_args.rig(0.0)?, args.pool()?);
            let threads = pool.current_num_threads();
            // The cost of a driver grows with its angles (cost::POPULATION is for 121).
            let each = cost::POPULATION.0 * options.grid_deg.len() as f64 / 121.0 / threads as f64;
            warn_if_long(options.n as usize, "drivers", (each, 0.0), "use a smaller --n or a larger --step");
            let progress = Progress::timed(options.n as usize, each);
            let start = Instant::now();
            let found = pool.install(|| population::run(&options, &PerDriver { rig }, &|| progress.tick()));
            let timing = Timing { threads, wall: start.elapsed() };
            drop(progress);
            say_text(&report::population_failures(&found));
            let files = population::write_all(&out.out, &found, timing)?;
            Target::Stdout.text(&report::population(&found, timing, &files))
        }
        Command::ThesisStiffness { range, params, out } => {
            let (p, grid, target) = (params.load()?, range.grid()?, Target::new(out.as_deref()));
            let n = 3 * grid.len();
            warn_if_long(n, "angles (three shoulder settings)", cost::THESIS, "use a larger --step or a shorter --from … --to");
            let (progress, mut failures) = (Progress::timed(n, cost::THESIS.0), Failures::default());
            let rows = target.csv(&thesis_stiffness::header(), |w| {
                let mut rows = 0;
                let sink = table_sink(w, &mut rows, &mut failures, &progress, ThesisRow::csv, report::thesis_stiffness_failure);
                thesis_stiffness::each(&p, &Rig::default(), &grid, sink)?;
                Ok(require_rows(rows, &failures))
            })?;
            drop(progress);
            say_text(&failures.text());
            target.note_rows(rows);
            Ok(())
        }
        Command::Emg { logs, emg, arm, muscles, out } => {
            let (map, arm, muscle_options) = (emg.map()?, Arm::new(arm.params()?), muscles.options()?);
            let (options, csv, steering) = (emg.options(&map)?, emg.csv(&map), emg.steering());
            let (analyses, model, files) =
                arm_dynamics::emg::run(&logs, &csv, &map, &steering, &options, &arm, (emg.model_step, &muscle_options), &out)?;
            let mut warned = Failures::default();
            analyses.iter().flat_map(|a| &a.warnings).for_each(|w| warned.push(format_args!("warning: {w}")));
            say_text(&warned.text());
            let mut unsolved = Failures::default();
            model.failed.iter().for_each(|(swa, e)| unsolved.push(format_args!("SWA {swa}°: {e}")));
            if unsolved.count() > 0 {
                say!(
                    "the model has no muscle forces at {} angles of the logs' range; samples there are not compared with it:",
                    unsolved.count()
                );
                say_text(&unsolved.text());
            }
            Target::Stdout.text(&report::emg(&analyses, &files))
        }
        Command::EmgSynth { synth, arm, out } => {
            let map = arm_dynamics::emg::ChannelMap::parse(&synth.channels).map_err(Error::Value)?;
            let (experiment, arm) = (synth.experiment()?, Arm::new(arm.params()?));
            let target = Target::new(out.as_deref());
            let rows = target.write_csv(|w| arm_dynamics::emg::synthetic::write(&arm, &map, &experiment, w))?;
            target.note_rows(rows);
            Ok(())
        }
        Command::Assist { assist: a, rig: rig_args, joints, model, muscles, arm } => {
            let (p, grid, speeds) = (arm.params()?, a.grid()?, a.speeds_mps()?);
            let (rack_choice, target_choice) = (a.rack_choice()?, a.target_choice()?);
            let vehicle = experiments_assist::vehicle(a.tyre == TyreArg::Linear, a.steering_ratio, a.pinion_radius)?;
            let rack: Box<dyn steering::RackForce> = match rack_choice {
                RackChoice::Linear => Box::new(steering::SingleTrackRack::new(vehicle).map_err(AssistError::from)?),
                RackChoice::Table(f) => Box::new(
                    steering::RackTable::from_csv(&experiments_assist::read_table(&f)?, &f.display().to_string(), vehicle.pinion_radius)
                        .map_err(AssistError::from)?,
                ),
            };
            let mut curve = None;
            let target = match target_choice {
                TargetChoice::Profile => steering::Target::Profile { m_max: p.m_max, theta_max: p.theta_max_deg.to_radians() },
                TargetChoice::Table(f) => steering::Target::Table(
                    steering::TargetTable::from_csv(&experiments_assist::read_table(&f)?, &f.display().to_string())
                        .map_err(AssistError::from)?,
                ),
                TargetChoice::ArmStiffness => {
                    let c = arm_stiffness(&p, &a, &rig_args, joints, &model, &muscles)?;
                    let target = c.target(p.m_max, p.theta_max_deg)?;
                    curve = Some(c);
                    target
                }
            };
            let swas: Vec<f64> = grid.iter().map(f64::to_radians).collect();
            let (rows, failed) = steering::assist_grid(&*rack, &target, &swas, &speeds);
            let mut failures = Failures::default();
            experiments_assist::failures_by_speed(&failed, a.step).into_iter().for_each(|f| failures.push(f));
            require_rows(rows.len(), &failures)?;
            let curves = steering::boost_curves(&rows).map_err(AssistError::from)?;
            let files = experiments_assist::write_all(&a.out, &rows, &curves, curve.as_ref().map(|c| (c, &target)))?;
            say_text(&failures.text());
            Target::Stdout.text(&report::assist(&rows, &curves, failed.len(), &files))
        }
        Command::Study { out, step, reach_step, model, params } if model.model != ModelName::EightHinge => {
            let p = params.load()?;
            args::grid(-60.0, 60.0, step)?;
            args::reach_step(reach_step)?;
            let variant = model.model.variant().expect("a redundant model");
            let chosen = variant_study::Model { variant, joints: model.new_joints()?, law: model.posture_law.law() };
            let findings = variant_study::run(&chosen, &p, &out, [-60.0, 60.0, step], reach_step)?;
            let table = out.join("findings.txt");
            Target::File(table.clone()).text(&variant_study::VariantTable(&findings).to_string())?;
            Target::Stdout.text(&report::variant_study(&findings, &table))?;
            say_text(&report::variant_study_unreachable(&findings, step));
            Ok(())
        }
        Command::Study { out, step, reach_step, model: _, params } => {
            let p = params.load()?;
            args::grid(-60.0, 60.0, step)?;
            args::reach_step(reach_step)?;
            let findings = study::run(&p, &out, [-60.0, 60.0, step], reach_step)?;
            let table = out.join("findings.txt");
            Target::File(table.clone()).text(&study::Table(&findings).to_string())?;
            Target::Stdout.text(&report::study(&findings, &table))?;
            say_text(&report::study_unreachable(&findings, step));
            Ok(())
        }
    }
}

/// c_arm(θ) of the chosen arm model at the parameters' shoulders over the
/// angles the arm-stiffness target needs ([`experiments_assist::arm_stiffness_span`]):
/// the eight-hinge arm's linearisation, or a redundant model's stiffness table.
fn arm_stiffness(
    p: &arm_dynamics::model::params::Params,
    a: &arm_dynamics::cli::assist_args::AssistArgs,
    rig_args: &args::RigArgs,
    joints: Joints,
    model: &args::ModelArgs,
    muscles: &args::MuscleArgs,
) -> Result<experiments_assist::StiffnessCurve, Error> {
    let (from, to, step) = experiments_assist::arm_stiffness_span(a.from, a.to, a.step, p.theta_max_deg);
    let rig = rig_args.rig(0.0)?;
    let Some(variant) = model.model.variant() else {
        let mut impedance = args::joint_impedance(joints, &rig, muscles)?;
        let arm = Arm::new(p.clone());
        return Ok(experiments_assist::arm_stiffness(&arm, &rig, (from, to, step), &mut |arm: &Arm, swa, q0: &_, tau0: &_| {
            impedance.at(arm, swa, q0, tau0)
        }));
    };
    let setting = (p.alpha1_deg, p.alpha4_deg);
    if !study::SETTINGS.contains(&setting) {
        return Err(Error::Value(format!(
            "--model {} tabulates the thesis's three shoulder settings (0°/0°, −10°/10°, −20°/20°), and the parameters' are {}°/{}°: give --alpha1 and --alpha4 of one of them",
            variant.name(),
            setting.0,
            setting.1
        )));
    }
    let grid = args::whole_grid(&args::grid(from, to, step)?, variant.name())?;
    let (new_joints, law) = (model.new_joints()?, model.posture_law.law());
    let table = match joints {
        Joints::Constant => variant.csv(p, &rig, &new_joints, &grid, law),
        Joints::Muscles => variant.csv_with_muscles(p, &rig, &new_joints, &grid, law, &muscles.options()?),
    }
    .map_err(|e| Error::Value(e.to_string()))?;
    Ok(experiments_assist::from_variant_table(&table, setting, (from, to)))
}

/// The sink of a table streamed to `w`: each row written as it comes and
/// counted in `rows`, each failure said through `say` into `failures`, the
/// bar ticked per angle (what `stiffness` and `thesis-stiffness` give their
/// experiment's `each`).
fn table_sink<'a, R, F>(
    w: &'a mut dyn std::io::Write,
    rows: &'a mut usize,
    failures: &'a mut Failures,
    progress: &'a Progress,
    line: impl Fn(&R) -> String + 'a,
    say: impl Fn(&F) -> String + 'a,
) -> impl FnMut(Result<R, F>) -> std::io::Result<()> + 'a {
    move |r| {
        progress.tick();
        match r {
            Ok(row) => {
                *rows += 1;
                writeln!(w, "{}", line(&row))
            }
            Err(f) => {
                failures.push(say(&f));
                Ok(())
            }
        }
    }
}

/// A table with no row is no result: what failed is said (`failures`, the
/// command's failures as it reports them), and the run ends with
/// [`Error::NoResult`]. Called when the table is done and before the file is
/// committed, so that no file is written (on standard output the header
/// stays, as it must be written before the first row is known).
fn require_rows(rows: usize, failures: &Failures) -> Result<usize, Error> {
    if rows > 0 {
        return Ok(rows);
    }
    say_text(&failures.text());
    Err(Error::NoResult("no angle of the range has a row (the failures are said above)".into()))
}
