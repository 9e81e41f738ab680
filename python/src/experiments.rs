//! The experiments: each function is the `driver-arm` command of its name
//! on the eight-hinge arm, its keywords the command's options ([`Argv`]),
//! its result the command's CSV as columns ([`Table`]) or its JSON as a
//! dict. What the command says on standard error about angles with no row
//! becomes one `driver_arm.DriverArmWarning`; a run with no row at all is a
//! `ComputationError`, as the command's status 3.

use std::ffi::CString;

use arm_dynamics::cli::Error;
use arm_dynamics::cli::args::{self, ArmArgs, Command};
use arm_dynamics::cli::report::{self, Failures};
use arm_dynamics::experiments::manoeuvre::{self as manoeuvre_run, Manoeuvre};
use arm_dynamics::experiments::{muscle_table, rig as rig_run, stiffness as table, sweep as sweep_run};
use arm_dynamics::identify::log::{self, Log};
use arm_dynamics::identify::{self, IdentifyError};
use arm_dynamics::model::params;
use arm_dynamics::model::posture::Arm;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use solver::sweep::Values;

use crate::command::Argv;
use crate::convert::{float_array, json_to_py};
use crate::errors::{OrRaise, input, raise};
use crate::params::Params;
use crate::table::Table;

pyo3::create_exception!(
    driver_arm,
    DriverArmWarning,
    pyo3::exceptions::PyUserWarning,
    "Angles or logs a run skipped, and why: what driver-arm says on standard error."
);

/// The parameters of a command with `--alpha1`/`--alpha4`: `given` (or the
/// defaults) with the shoulders the keywords set, validated as `--params`
/// with them is ([`ArmArgs::params`]).
fn arm_params(arm: &ArmArgs, given: Option<Params>) -> Result<params::Params, Error> {
    let Some(p) = given else { return arm.params() };
    let p = p.0.clone().with_shoulders(arm.alpha1.unwrap_or(p.0.alpha1_deg), arm.alpha4.unwrap_or(p.0.alpha4_deg));
    p.validate()?;
    Ok(p)
}

/// Says `text` (the failures of a run, as the command prints them) as one warning.
fn warn(py: Python<'_>, text: &str) -> PyResult<()> {
    if text.trim().is_empty() {
        return Ok(());
    }
    let message = CString::new(text.trim_end()).map_err(|e| input(e.to_string()))?;
    PyErr::warn(py, &py.get_type::<DriverArmWarning>(), &message, 2)
}

/// A table with its failures: no row is an error that says them (the
/// command's status 3), some are a warning, the columns are the result.
fn finish<'py>(py: Python<'py>, table: Table, failures: &Failures) -> PyResult<Bound<'py, PyDict>> {
    if table.rows() == 0 {
        return Err(raise(Error::NoResult(format!("no angle of the range has a row:\n{}", failures.text().trim_end()))));
    }
    warn(py, &failures.text())?;
    table.into_dict(py)
}

/// `driver-arm sweep` (spec §8): posture, joint torques and reactions over
/// SWA, as columns of the CSV's names.
#[pyfunction]
#[pyo3(signature = (from_deg = None, to_deg = None, step = None, alpha1 = None, alpha4 = None, params = None))]
pub fn sweep<'py>(
    py: Python<'py>,
    from_deg: Option<f64>,
    to_deg: Option<f64>,
    step: Option<f64>,
    alpha1: Option<f64>,
    alpha4: Option<f64>,
    params: Option<Params>,
) -> PyResult<Bound<'py, PyDict>> {
    let command = Argv::new("sweep").opt("from", from_deg).opt("to", to_deg).opt("step", step).opt("alpha1", alpha1).opt("alpha4", alpha4);
    let Command::Sweep { arm, from, to, step, .. } = command.parse()? else { unreachable!("parsed as sweep") };
    let (arm, grid) = (Arm::new(arm_params(&arm, params).or_raise()?), args::grid(from, to, step).or_raise()?);
    let (csv, report) = py
        .detach(|| {
            let mut csv = Vec::new();
            let report = sweep_run::stream_sweep(&arm, &grid, step, &mut csv, |_| ()).map_err(|e| Error::Value(e.to_string()))??;
            Ok::<_, Error>((csv, report))
        })
        .or_raise()?;
    if let Some((swa, e)) = report.unreachable.first.as_ref().filter(|_| report.summary.solved == 0) {
        return Err(raise(Error::NoResult(format!("the hands reach no angle of the sweep (SWA {swa}°: {e})"))));
    }
    warn(py, &report::sweep_unreachable(&report, grid.len()))?;
    Table::from_csv(&String::from_utf8_lossy(&csv)).into_dict(py)
}

/// `driver-arm stiffness`: the linearised arm at the wheel (J_arm, b_arm,
/// c_arm, f_n, ζ) against SWA for the thesis's three shoulder settings.
#[pyfunction]
#[pyo3(signature = (
    from_deg = None, to_deg = None, step = None, joints = None, stiffness = None, damping = None, j_str = None,
    b_str = None, preload = None, cocontraction = None, exponent = None, abduction = false, tendon = false, params = None
))]
#[allow(clippy::too_many_arguments)]
pub fn stiffness<'py>(
    py: Python<'py>,
    from_deg: Option<f64>,
    to_deg: Option<f64>,
    step: Option<f64>,
    joints: Option<String>,
    stiffness: Option<Vec<f64>>,
    damping: Option<Vec<f64>>,
    j_str: Option<f64>,
    b_str: Option<f64>,
    preload: Option<String>,
    cocontraction: Option<f64>,
    exponent: Option<f64>,
    abduction: bool,
    tendon: bool,
    params: Option<Params>,
) -> PyResult<Bound<'py, PyDict>> {
    let command = Argv::new("stiffness")
        .opt("from", from_deg)
        .opt("to", to_deg)
        .opt("step", step)
        .opt("joints", joints)
        .list("stiffness", stiffness)
        .list("damping", damping)
        .opt("j-str", j_str)
        .opt("b-str", b_str)
        .opt("preload", preload)
        .opt("cocontraction", cocontraction)
        .opt("exponent", exponent)
        .flag("abduction", abduction)
        .flag("tendon", tendon);
    let Command::Stiffness { range, rig, joints, muscles, .. } = command.parse()? else { unreachable!("parsed as stiffness") };
    let p = params.map_or_else(Default::default, |p| p.0);
    let (grid, rig) = (range.grid().or_raise()?, rig.rig(0.0).or_raise()?);
    let (table, failures) = py
        .detach(|| {
            let mut impedance = args::joint_impedance(joints, &rig, &muscles)?;
            let (mut table, mut failures) = (Table::new(table::HEADER), Failures::default());
            table::each_with(
                &p,
                &rig,
                &grid,
                |arm: &_, swa, q0: &_, tau0: &_| impedance.at(arm, swa, q0, tau0),
                |r| {
                    match r {
                        Ok(row) => table.push_line(&row.csv()),
                        Err(f) => failures.push(report::stiffness_failure(&f)),
                    }
                    Ok::<(), Error>(())
                },
            )?;
            Ok::<_, Error>((table, failures))
        })
        .or_raise()?;
    finish(py, table, &failures)
}

/// `driver-arm population`: the sweep's τ and the linearised c_arm of `n`
/// drivers drawn from ANSUR II's statures and masses, as the columns of its
/// `bands.csv` (`swa_deg`, `n_tau`, `n_c_arm`, `tau_<coordinate>_p<P>`,
/// `c_arm_p<P>`); the drivers that failed somewhere are one warning, as the
/// command says them. The drivers run on `threads` threads with the GIL
/// released; the bands are the same for any number of them.
#[pyfunction]
#[pyo3(signature = (
    n = None, seed = None, vary = None, women = None, from_deg = None, to_deg = None, step = None, percentiles = None,
    bins = None, threads = None, alpha1 = None, alpha4 = None, stiffness = None, damping = None, j_str = None, b_str = None,
    preload = None
))]
#[allow(clippy::too_many_arguments)]
pub fn population<'py>(
    py: Python<'py>,
    n: Option<u64>,
    seed: Option<u64>,
    vary: Option<Vec<String>>,
    women: Option<f64>,
    from_deg: Option<f64>,
    to_deg: Option<f64>,
    step: Option<f64>,
    percentiles: Option<Vec<f64>>,
    bins: Option<usize>,
    threads: Option<usize>,
    alpha1: Option<f64>,
    alpha4: Option<f64>,
    stiffness: Option<Vec<f64>>,
    damping: Option<Vec<f64>>,
    j_str: Option<f64>,
    b_str: Option<f64>,
    preload: Option<String>,
) -> PyResult<Bound<'py, PyDict>> {
    use arm_dynamics::experiments::population::{self as run, engine::PerDriver};
    let command = Argv::new("population")
        .opt("n", n)
        .opt("seed", seed)
        .opt("vary", vary.map(|v| v.join(",")))
        .opt("women", women)
        .opt("from", from_deg)
        .opt("to", to_deg)
        .opt("step", step)
        .list("percentiles", percentiles)
        .opt("bins", bins)
        .opt("threads", threads)
        .opt("alpha1", alpha1)
        .opt("alpha4", alpha4)
        .list("stiffness", stiffness)
        .list("damping", damping)
        .opt("j-str", j_str)
        .opt("b-str", b_str)
        .opt("preload", preload);
    let Command::Population { population: a, rig, .. } = command.parse()? else { unreachable!("parsed as population") };
    let (options, rig, pool) = (a.options().or_raise()?, rig.rig(0.0).or_raise()?, a.pool().or_raise()?);
    let found = py.detach(|| pool.install(|| run::run(&options, &PerDriver { rig }, &|| ())));
    run::require_rows(&found).map_err(Error::from).or_raise()?;
    warn(py, &report::population_failures(&found))?;
    Table::from_csv(&run::bands_csv(&found).0).into_dict(py)
}

/// `driver-arm rig`: the arm and the free wheel under the rig motor's sweep,
/// in time, as the rig log's columns `t, m_dist, m_driver, theta, omega`.
#[pyfunction]
#[pyo3(signature = (
    swa = None, amplitude = None, f_start = None, f_end = None, duration = None, dt = None, method = None,
    stiffness = None, damping = None, j_str = None, b_str = None, preload = None, alpha1 = None, alpha4 = None, params = None,
    order = None
))]
#[allow(clippy::too_many_arguments)]
pub fn rig<'py>(
    py: Python<'py>,
    swa: Option<f64>,
    amplitude: Option<f64>,
    f_start: Option<f64>,
    f_end: Option<f64>,
    duration: Option<f64>,
    dt: Option<f64>,
    method: Option<String>,
    stiffness: Option<Vec<f64>>,
    damping: Option<Vec<f64>>,
    j_str: Option<f64>,
    b_str: Option<f64>,
    preload: Option<String>,
    alpha1: Option<f64>,
    alpha4: Option<f64>,
    params: Option<Params>,
    order: Option<usize>,
) -> PyResult<Bound<'py, PyDict>> {
    let command = Argv::new("rig")
        .opt("swa", swa)
        .opt("amplitude", amplitude)
        .opt("f-start", f_start)
        .opt("f-end", f_end)
        .opt("duration", duration)
        .opt("dt", dt)
        .opt("method", method)
        .opt("order", order)
        .list("stiffness", stiffness)
        .list("damping", damping)
        .opt("j-str", j_str)
        .opt("b-str", b_str)
        .opt("preload", preload)
        .opt("alpha1", alpha1)
        .opt("alpha4", alpha4);
    let Command::Rig { run, rig, arm, .. } = command.parse()? else { unreachable!("parsed as rig") };
    let arm = Arm::new(arm_params(&arm, params).or_raise()?);
    let (rig, excitation) = run.rig(&rig).or_raise()?;
    let table = py
        .detach(|| {
            let (sys, z0) = rig.system(&arm, excitation)?;
            let mut table = Table::new(rig_run::HEADER);
            rig_run::run(&sys, &z0, run.duration, run.integrator(), |s| {
                table.push_line(&s.csv());
                Ok::<(), Error>(())
            })??;
            Ok::<_, Error>(table)
        })
        .or_raise()?;
    table.into_dict(py)
}

/// `driver-arm manoeuvre`: the inverse dynamics of the driver's sine of SWA
/// (the thesis's second experiment), as columns of its CSV.
#[pyfunction]
#[pyo3(signature = (amplitude = None, frequency = None, duration = None, dt = None, alpha1 = None, alpha4 = None, params = None))]
#[allow(clippy::too_many_arguments)]
pub fn manoeuvre<'py>(
    py: Python<'py>,
    amplitude: Option<f64>,
    frequency: Option<f64>,
    duration: Option<f64>,
    dt: Option<f64>,
    alpha1: Option<f64>,
    alpha4: Option<f64>,
    params: Option<Params>,
) -> PyResult<Bound<'py, PyDict>> {
    let command = Argv::new("manoeuvre")
        .opt("amplitude", amplitude)
        .opt("frequency", frequency)
        .opt("duration", duration)
        .opt("dt", dt)
        .opt("alpha1", alpha1)
        .opt("alpha4", alpha4);
    let Command::Manoeuvre { amplitude, frequency, duration, dt, arm, .. } = command.parse()? else { unreachable!("parsed as manoeuvre") };
    args::timing(duration, dt).or_raise()?;
    args::resolved("--frequency", frequency, dt).or_raise()?;
    let arm = Arm::new(arm_params(&arm, params).or_raise()?);
    let m = Manoeuvre { amplitude_deg: amplitude, frequency_hz: frequency, duration_s: duration, dt };
    let table = py
        .detach(|| {
            let mut table = Table::new(&manoeuvre_run::header());
            m.run(&arm, |s| {
                table.push_line(&s.csv());
                Ok::<(), Error>(())
            })??;
            Ok::<_, Error>(table)
        })
        .or_raise()?;
    table.into_dict(py)
}

/// `driver-arm muscles`: every muscle's activation, force and length over
/// SWA from static optimisation, as columns; or, with `swa`, that angle in
/// full (the JSON of `--swa … --json`) as a dict.
#[pyfunction]
#[pyo3(signature = (
    from_deg = None, to_deg = None, step = None, swa = None, cocontraction = None, exponent = None, abduction = false,
    tendon = false, alpha1 = None, alpha4 = None, params = None
))]
#[allow(clippy::too_many_arguments)]
pub fn muscles<'py>(
    py: Python<'py>,
    from_deg: Option<f64>,
    to_deg: Option<f64>,
    step: Option<f64>,
    swa: Option<f64>,
    cocontraction: Option<f64>,
    exponent: Option<f64>,
    abduction: bool,
    tendon: bool,
    alpha1: Option<f64>,
    alpha4: Option<f64>,
    params: Option<Params>,
) -> PyResult<Bound<'py, PyAny>> {
    let command = Argv::new("muscles")
        .opt("from", from_deg)
        .opt("to", to_deg)
        .opt("step", step)
        .opt("swa", swa)
        .opt("cocontraction", cocontraction)
        .opt("exponent", exponent)
        .flag("abduction", abduction)
        .flag("tendon", tendon)
        .opt("alpha1", alpha1)
        .opt("alpha4", alpha4);
    let Command::Muscles { arm, range, swa, muscles, .. } = command.parse()? else { unreachable!("parsed as muscles") };
    let (arm, options) = (Arm::new(arm_params(&arm, params).or_raise()?), muscles.options().or_raise()?);
    if let Some(swa) = swa {
        let at = py.detach(|| muscle_table::at_angle(&arm, swa, &options, None)).or_raise()?;
        return json_to_py(py, &muscle_table::json(&at));
    }
    let grid = range.grid().or_raise()?;
    let (table, failures) = py.detach(|| {
        let (mut table, mut failures) = (Table::new(&muscle_table::header()), Failures::default());
        muscle_table::sweep_each(&arm, &grid, &options, |r| {
            match r {
                Ok(at) => table.push_line(&muscle_table::row(&at)),
                Err(e) => failures.push(report::muscle_failure(&e)),
            }
            Ok::<(), std::convert::Infallible>(())
        })
        .unwrap_or_else(|never| match never {});
        (table, failures)
    });
    Ok(finish(py, table, &failures)?.into_any())
}

/// A log of `frf`: a path of a CSV log (as `driver-arm frf` reads), or a
/// mapping of columns (what `rig()` returns), read as its CSV would be.
fn read_log(index: usize, value: &Bound<'_, PyAny>, columns: &log::Columns) -> PyResult<Log> {
    if let Ok(path) = value.extract::<std::path::PathBuf>() {
        return log::read(&path, columns).or_raise();
    }
    let Ok(mapping) = value.cast::<pyo3::types::PyMapping>() else {
        return Err(input(format!(
            "logs[{index}] must be the path of a CSV log or a dict of columns (as rig() returns), found {}",
            value.get_type().name()?
        )));
    };
    let names: Vec<String> = mapping.keys()?.iter().map(|k| k.str().map(|s| s.to_string())).collect::<PyResult<_>>()?;
    let mut data = Vec::with_capacity(names.len());
    for name in &names {
        let a = float_array(&format!("logs[{index}][{name:?}]"), &mapping.get_item(name)?)?;
        data.push(numpy::PyArrayMethods::to_vec(&a).map_err(|e| input(e.to_string()))?);
    }
    let rows = data.first().map_or(0, Vec::len);
    if let Some((name, d)) = names.iter().zip(&data).find(|(_, d)| d.len() != rows) {
        return Err(input(format!(
            "logs[{index}]: column {name:?} has {} samples and {:?} has {rows}: give columns of one length",
            d.len(),
            names[0]
        )));
    }
    let mut text = names.join(",") + "\n";
    for r in 0..rows {
        text.push_str(&data.iter().map(|d| d[r].to_string()).collect::<Vec<_>>().join(","));
        text.push('\n');
    }
    log::parse(&format!("logs[{index}]"), &text, columns).or_raise()
}

/// `driver-arm frf`: J_arm, b_arm, c_arm identified from rig logs (Welch H1
/// and the Levenberg–Marquardt fit). One dict per log (and one named
/// `pooled` last with `pooled=True`): the keys of the command's `*_fit.json`,
/// and `frf`, the columns of its `*_frf.csv`. Nothing is written.
#[pyfunction]
#[pyo3(signature = (
    logs, time = None, torque = None, angle = None, velocity = None, segment = None, overlap = None, no_pad = false,
    coherence = None, band = None, pooled = false, j_str = None, b_str = None
))]
#[allow(clippy::too_many_arguments)]
pub fn frf<'py>(
    py: Python<'py>,
    logs: &Bound<'py, PyAny>,
    time: Option<String>,
    torque: Option<String>,
    angle: Option<String>,
    velocity: Option<String>,
    segment: Option<usize>,
    overlap: Option<f64>,
    no_pad: bool,
    coherence: Option<f64>,
    band: Option<Vec<f64>>,
    pooled: bool,
    j_str: Option<f64>,
    b_str: Option<f64>,
) -> PyResult<Bound<'py, PyList>> {
    let items: Vec<Bound<'py, PyAny>> =
        logs.try_iter().map_err(|_| input("logs must be a list of paths or of dicts of columns"))?.collect::<PyResult<_>>()?;
    if items.is_empty() {
        return Err(input("logs is empty: give one or more rig logs"));
    }
    // A placeholder log name for the parser, which needs one; the logs are read below.
    let command = Argv::new("frf")
        .args(["log.csv".to_owned()])
        .opt("time", time)
        .opt("torque", torque)
        .opt("angle", angle)
        .opt("velocity", velocity)
        .opt("segment", segment)
        .opt("overlap", overlap)
        .flag("no-pad", no_pad)
        .opt("coherence", coherence)
        .list("band", band)
        .flag("pooled", pooled)
        .opt("j-str", j_str)
        .opt("b-str", b_str);
    let Command::Frf { frf, .. } = command.parse()? else { unreachable!("parsed as frf") };
    let (columns, welch, fit) = (frf.columns(), frf.welch().or_raise()?, frf.fit().or_raise()?);
    let logs: Vec<Log> = items.iter().enumerate().map(|(i, v)| read_log(i, v, &columns)).collect::<PyResult<_>>()?;
    if pooled && logs.len() < 2 {
        let message = format!("--pooled fits several logs of one setting together, but {} log was given: give two or more", logs.len());
        return Err(raise(IdentifyError::Pool { source_name: identify::POOLED.into(), message }.into()));
    }
    let results = py
        .detach(|| {
            let mut results = logs.iter().map(|l| identify::identify(l, &welch, &fit)).collect::<Result<Vec<_>, _>>()?;
            if pooled {
                results.push(identify::identify_pooled(&logs, &welch, &fit)?);
            }
            Ok::<_, IdentifyError>(results)
        })
        .map_err(|e| raise(e.into()))?;
    let out = PyList::empty(py);
    for id in &results {
        let fit = json_to_py(py, &id.json())?;
        fit.set_item("frf", Table::from_csv(&id.frf_csv()).into_dict(py)?)?;
        warn(py, &id.warnings.join("\n"))?;
        out.append(fit)?;
    }
    Ok(out)
}

/// The module's warning class.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("DriverArmWarning", m.py().get_type::<DriverArmWarning>())
}
