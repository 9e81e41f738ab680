//! `driver-arm`: the command line of the driver-arm model. Each command
//! parses, calls the library and writes; the parser, the writer, the errors
//! and the reports are `arm_dynamics::cli`.

use std::process::ExitCode;
use std::time::Instant;

use arm_dynamics::cli::args::{self, Command, Joints, ModelName};
use arm_dynamics::cli::{Cli, Error, Kind, Progress, Target, report};
use arm_dynamics::experiments::manoeuvre::{self, Manoeuvre};
use arm_dynamics::experiments::rig::Rig;
use arm_dynamics::experiments::variant_rig::RigRun;
use arm_dynamics::experiments::variants::VariantSweep;
use arm_dynamics::experiments::{muscle_table, rig, stiffness, study, sweep, thesis_stiffness, variant_study};
use arm_dynamics::figures::bode;
use arm_dynamics::identify::log;
use arm_dynamics::model::{eval, posture::Arm};
use clap::Parser;
use solver::model::Described;

fn main() -> ExitCode {
    // A usage error exits here, with clap's message and status 2.
    let cli = Cli::parse();
    match run(cli.command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) if e.kind() == Kind::ClosedPipe => ExitCode::from(Kind::ClosedPipe.code()),
        Err(e) => {
            eprintln!("error: {e}");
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
            let (p, grid, target) = (arm.params()?, args::grid(from, to, step)?, Target::new(out.as_deref()));
            let variant = model.model.variant().expect("a redundant variant");
            let joints = model.new_joints()?;
            let found =
                variant.sweep(&p, &Rig::default(), &joints, &grid, model.posture_law.law()).map_err(|e| Error::Value(e.to_string()))??;
            let missing: String = found.missing.iter().map(|(swa, e)| format!("SWA {swa}°: no equilibrium: {e}\n")).collect();
            require_rows(found.rows.len(), &missing)?;
            target.csv(&found.header(), |w| {
                found.rows.iter().try_for_each(|r| writeln!(w, "{}", VariantSweep::line(r))).map(Ok::<(), Error>)
            })?;
            eprint!("{missing}");
            target.note_rows(found.rows.len());
            Ok(())
        }
        Command::Sweep { arm, from, to, step, model, out } if model.model == ModelName::FreeAbduction => {
            let (arm, grid, target) = (Arm::new(arm.params()?), args::grid(from, to, step)?, Target::new(out.as_deref()));
            let (rows, missing) = target.write_csv(|w| {
                let found = sweep::write_sweep_free_abduction(&arm, &grid, model.posture_law.law(), w)?;
                Ok(found.map_err(Error::from).and_then(|(rows, missing)| match missing.first() {
                    Some((swa, e)) if rows == 0 => {
                        Err(Error::NoResult(format!("no angle of the sweep has an equilibrium (SWA {swa}°: {e})")))
                    }
                    _ => Ok((rows, missing)),
                }))
            })?;
            for (swa, e) in &missing {
                eprintln!("SWA {swa}°: no equilibrium: {e}");
            }
            target.note_rows(rows);
            Ok(())
        }
        Command::Sweep { arm, from, to, step, model: _, out } => {
            let (arm, grid) = (Arm::new(arm.params()?), args::grid(from, to, step)?);
            let (target, progress) = (Target::new(out.as_deref()), Progress::new(grid.len(), 20_000));
            let report = target.write_csv(|w| {
                let report = sweep::write_sweep(&arm, &grid, w, |_| progress.tick())?;
                Ok(report.map_err(Error::from).and_then(|r| match r.unreachable.first() {
                    Some((swa, e)) if r.summary.solved == 0 => {
                        Err(Error::NoResult(format!("the hands reach no angle of the sweep (SWA {swa}°: {e})")))
                    }
                    _ => Ok(r),
                }))
            })?;
            drop(progress);
            eprint!("{}", report::sweep_unreachable(&report, grid.len(), step));
            target.note_rows(report.summary.solved);
            Ok(())
        }
        Command::Manoeuvre { amplitude, frequency, duration, dt, arm, out } => {
            args::timing(duration, dt)?;
            args::resolved("--frequency", frequency, dt)?;
            let arm = Arm::new(arm.params()?);
            let m = Manoeuvre { amplitude_deg: amplitude, frequency_hz: frequency, duration_s: duration, dt };
            let target = Target::new(out.as_deref());
            let rows = target.csv(&manoeuvre::header(), |w| m.run(&arm, |s| writeln!(w, "{}", s.csv())))?;
            target.note_rows(rows);
            Ok(())
        }
        Command::Rig { swa, amplitude, f_start, f_end, duration, dt, method, rig: rig_args, model, arm, out }
            if model.model.variant().is_some() =>
        {
            let (p, rig) = (arm.params()?, rig_args.rig(swa)?);
            let variant = model.model.variant().expect("a redundant variant");
            args::timing(duration, dt)?;
            args::resolved("--f-end", f_end.max(f_start), dt)?;
            let how = RigRun { excitation: args::chirp(amplitude, f_start, f_end, duration)?, duration, integrator: method.integrator(dt) };
            let (joints, law) = (model.new_joints()?, model.posture_law.law());
            let (target, start) = (Target::new(out.as_deref()), Instant::now());
            let run = target.csv(&variant.rig_header(), |w| variant.rig(&p, &rig, &joints, law, &how, |s| writeln!(w, "{}", s.csv())))?;
            eprint!("{}", report::rig_run(&run, dt, start.elapsed()));
            target.note_rows(run.steps + 1);
            Ok(())
        }
        Command::Rig { swa, amplitude, f_start, f_end, duration, dt, method, rig: rig_args, model: _, arm, out } => {
            let arm = Arm::new(arm.params()?);
            let rig = rig_args.rig(swa)?;
            args::timing(duration, dt)?;
            args::resolved("--f-end", f_end.max(f_start), dt)?;
            let (sys, z0) = rig.system(&arm, args::chirp(amplitude, f_start, f_end, duration)?)?;
            let (target, start) = (Target::new(out.as_deref()), Instant::now());
            let run = target.csv(rig::HEADER, |w| rig::run(&sys, &z0, duration, method.integrator(dt), |s| writeln!(w, "{}", s.csv())))?;
            eprint!("{}", report::rig_run(&run, dt, start.elapsed()));
            target.note_rows(run.steps + 1);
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
            eprint!("{}", report::figures_unreachable(&drawn, step));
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
                let rows = stiffness::table_with(&p, &rig, &grid, |arm: &_, swa, q0: &_, tau0: &_| joints.at(arm, swa, q0, tau0));
                let failed: Vec<_> = rows.iter().filter_map(|r| r.as_ref().err()).collect();
                let said = report::stiffness_failures(&failed);
                require_rows(rows.len() - failed.len(), &said)?;
                target.csv(stiffness::HEADER, |w| {
                    rows.iter().flatten().try_for_each(|row| writeln!(w, "{}", row.csv())).map(Ok::<(), Error>)
                })?;
                eprint!("{said}");
                target.note_rows(rows.len() - failed.len());
                return Ok(());
            };
            let (new_joints, law) = (model.new_joints()?, model.posture_law.law());
            let csv = match joints {
                Joints::Constant => variant.csv(&p, &rig, &new_joints, &grid, law),
                Joints::Muscles => variant.csv_with_muscles(&p, &rig, &new_joints, &grid, law, &muscles.options()?),
            }
            .map_err(|e| Error::Value(e.to_string()))?;
            let said = report::stiffness_failures(&csv.failures.iter().collect::<Vec<_>>());
            require_rows(csv.lines.len(), &said)?;
            target.csv(&csv.header, |w| csv.lines.iter().try_for_each(|l| writeln!(w, "{l}")).map(Ok::<(), Error>))?;
            eprint!("{said}");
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
                    let rows = muscle_table::sweep(&arm, &range.grid()?, &options);
                    let failed: Vec<_> = rows.iter().filter_map(|r| r.as_ref().err()).collect();
                    let said = report::muscle_failures(&failed);
                    require_rows(rows.len() - failed.len(), &said)?;
                    target.csv(&muscle_table::header(), |w| {
                        rows.iter().flatten().try_for_each(|at| writeln!(w, "{}", muscle_table::row(at))).map(Ok::<(), Error>)
                    })?;
                    eprint!("{said}");
                    target.note_rows(rows.len() - failed.len());
                    Ok(())
                }
            }
        }
        Command::ThesisStiffness { range, params, out } => {
            let (p, grid) = (params.load()?, range.grid()?);
            let rows = thesis_stiffness::table(&p, &Rig::default(), &grid);
            let target = Target::new(out.as_deref());
            let failed: Vec<_> = rows.iter().filter_map(|r| r.as_ref().err()).collect();
            let said = report::thesis_stiffness_failures(&failed);
            require_rows(rows.len() - failed.len(), &said)?;
            target.csv(&thesis_stiffness::header(), |w| {
                rows.iter().flatten().try_for_each(|row| writeln!(w, "{}", row.csv())).map(Ok::<(), Error>)
            })?;
            eprint!("{said}");
            target.note_rows(rows.len() - failed.len());
            Ok(())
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
            eprint!("{}", report::variant_study_unreachable(&findings, step));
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
            eprint!("{}", report::study_unreachable(&findings, step));
            Ok(())
        }
    }
}

/// A table with no row is no result: what failed is said (`said`, the
/// command's report of its failures), and the run ends with
/// [`Error::NoResult`] before anything is written.
fn require_rows(rows: usize, said: &str) -> Result<(), Error> {
    if rows > 0 {
        return Ok(());
    }
    eprint!("{said}");
    Err(Error::NoResult("no angle of the range has a row (every failure is said above)".into()))
}
