"""The FMU under FMPy (issue 18): the model description validates, the torque
variant reproduces `driver-arm rig`, and a steering column written here in
Python drives both variants through FMPy's step-by-step interface.

Environment:
  DRIVER_ARM_FMU  the FMU `driver-arm fmu` wrote with its defaults (torque variant)
  DRIVER_ARM      the `driver-arm` executable (reference logs, other exports, c_arm)

`fmu/tests/run.sh PYTHON` builds both and runs this file.
"""

import csv
import ctypes
import os
import shutil
import subprocess
import tempfile
import time

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    calloc,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
    free,
)
from fmpy.logging import addLoggerProxy
from fmpy.validation import validate_fmu

FMU = os.environ.get("DRIVER_ARM_FMU", "")
DRIVER_ARM = os.environ.get("DRIVER_ARM", "")
OUTPUTS = ["m_driver", "theta", "omega"]

# Without the variables (a bare `pytest`) there is nothing to test; with them, a missing file is a failure.
pytestmark = pytest.mark.skipif(not (FMU and DRIVER_ARM), reason="set DRIVER_ARM_FMU and DRIVER_ARM (fmu/tests/run.sh does)")


def test_the_files_exist():
    assert os.path.isfile(FMU), FMU
    assert os.access(DRIVER_ARM, os.X_OK), DRIVER_ARM


@pytest.fixture(scope="module")
def scratch():
    d = tempfile.mkdtemp(prefix="driver-arm-fmu-")
    yield d
    shutil.rmtree(d, ignore_errors=True)


def driver_arm(*args):
    """Runs driver-arm; its standard output."""
    return subprocess.run([DRIVER_ARM, *args], check=True, capture_output=True, text=True).stdout


def read_csv(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    header, body = rows[0], np.array(rows[1:], dtype=float)
    return {name: body[:, k] for k, name in enumerate(header)}


def relative_difference(a, b):
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


class Slave:
    """An FMU2Slave with a logger that keeps every message (through FMPy's
    native proxy, which formats the variadic arguments of fmi2CallbackLogger)."""

    def __init__(self, fmu, name="slave"):
        self.md = read_model_description(fmu)
        self.dir = extract(fmu)
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.messages = []

        def logger(env, instance, status, category, message):
            self.messages.append((status, message.decode()))

        self.callbacks = fmi2CallbackFunctions()
        self._logger = fmi2CallbackLoggerTYPE(logger)
        self.callbacks.logger = self._logger
        self.callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self.callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        addLoggerProxy(ctypes.byref(self.callbacks))
        self.fmu = FMU2Slave(
            guid=self.md.guid,
            unzipDirectory=self.dir,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        self.fmu.instantiate(callbacks=self.callbacks)

    def real(self, *names):
        return self.fmu.getReal([self.vr[n] for n in names])

    def set(self, **values):
        for name, value in values.items():
            if name in ("input_mode", "preload", "method"):
                self.fmu.setInteger([self.vr[name]], [value])
            else:
                self.fmu.setReal([self.vr[name]], [value])

    def start(self, **values):
        self.fmu.setupExperiment(startTime=0.0)
        self.set(**values)
        self.fmu.enterInitializationMode()
        self.fmu.exitInitializationMode()

    def close(self):
        self.fmu.terminate()
        self.fmu.freeInstance()
        shutil.rmtree(self.dir, ignore_errors=True)


def test_the_model_description_validates():
    """fmpy.validation finds no problem, and the description is what the brief
    asks: FMI 2.0, co-simulation, outputs and initial unknowns."""
    assert validate_fmu(FMU) == []
    md = read_model_description(FMU)
    assert md.fmiVersion == "2.0" and md.coSimulation.modelIdentifier == "driver_arm"
    assert md.modelExchange is None
    names = {v.name for v in md.modelVariables}
    joints = ["alpha1", "alpha4", "beta1", "beta2", "beta3", "beta4", "gamma2", "gamma3"]
    assert set(joints + ["tau_" + j for j in joints] + OUTPUTS) <= names
    assert {"m2", "c_sw.x", "g", "j_str", "dt", "input_mode"} <= names
    outputs = [v for v in md.modelVariables if v.causality == "output"]
    assert len(md.outputs) == len(outputs) == len(md.initialUnknowns) == 21
    m_driver = next(u for u in md.outputs if u.variable.name == "m_driver")
    assert {d.name for d in m_driver.dependencies} == {"m_ext", "theta_in", "omega_in", "alpha_in"}


def test_an_angle_export_validates_with_its_start_values(scratch):
    """`driver-arm fmu --input angle --swa 20`: the same variables, the options as start values."""
    fmu = os.path.join(scratch, "angle.fmu")
    driver_arm("fmu", "--out", fmu, "--input", "angle", "--swa", "20", "--j-str", "0.05")
    assert validate_fmu(fmu) == []
    start = {v.name: v.start for v in read_model_description(fmu).modelVariables}
    assert start["input_mode"] == "2" and float(start["swa"]) == 20.0 and float(start["j_str"]) == 0.05
    assert abs(float(start["theta_in"]) - np.radians(20.0)) < 1e-15
    s = Slave(fmu, name="angle-export")
    s.start()
    theta, m_driver = s.real("theta", "m_driver")
    assert abs(theta - np.radians(20.0)) < 1e-15 and abs(m_driver) < 1e-9, "at rest at swa the hands hold no torque (no preload)"
    s.close()


def test_the_torque_variant_reproduces_the_rig(scratch):
    """simulate_fmu under the thesis's sweep (0.1–20 Hz at 1 N·m over 20 s, dt
    1 ms: the defaults of both commands) against `driver-arm rig`, to 1e-6 of
    each column's largest value; and with other options, exported with them."""
    cases = [
        [],
        ["--swa", "30", "--amplitude", "0.5", "--f-start", "0.5", "--f-end", "8", "--duration", "4", "--dt", "0.002",
         "--stiffness", "30,10,12", "--preload", "profile", "--method", "midpoint"],
    ]
    for k, options in enumerate(cases):
        fmu = FMU if not options else os.path.join(scratch, f"options{k}.fmu")
        if options:
            driver_arm("fmu", "--out", fmu, *options)
        log = os.path.join(scratch, f"rig{k}.csv")
        driver_arm("rig", "--out", log, *options)
        ref = read_csv(log)
        md = read_model_description(fmu)
        stop, dt = float(md.defaultExperiment.stopTime), float(md.defaultExperiment.stepSize)
        wall = time.perf_counter()
        res = simulate_fmu(fmu, stop_time=stop, output_interval=dt, output=OUTPUTS)
        wall = time.perf_counter() - wall
        assert len(res) == len(ref["t"])
        assert np.max(np.abs(res["time"] - ref["t"])) < 1e-9 * stop
        for name in OUTPUTS:
            worst = relative_difference(res[name], ref[name])
            identical = bool(np.all(res[name] == ref[name]))
            print(f"rig {options or 'defaults'}: {name} max relative difference {worst:.3e} (bit-identical: {identical})")
            assert worst <= 1e-6, name
        assert np.max(np.abs(ref["m_driver"])) > 0.1, "the sweep moves the wheel"
        print(f"simulate_fmu of {stop} s at {dt} s: {wall:.2f} s wall, real-time factor {wall / stop:.3f} (wall/simulated)")


def test_real_time_factor():
    """The FMU stepped by FMU2Slave at 1 ms for 20 s, reading m_driver, θ, θ̇ after
    every step (what a co-simulation master does), against the simulated time."""
    s = Slave(FMU)
    s.start()
    h, n = 1e-3, 20000
    vrs = [s.vr[n] for n in OUTPUTS]
    wall = time.perf_counter()
    for k in range(n):
        s.fmu.doStep(currentCommunicationPoint=k * h, communicationStepSize=h)
        s.fmu.getReal(vrs)
    wall = time.perf_counter() - wall
    s.close()
    print(f"FMU2Slave, {n} steps of {h} s: {wall:.2f} s wall, real-time factor {wall / (n * h):.3f}, {wall / n * 1e6:.1f} µs per doStep+getReal")
    assert wall < n * h, "faster than real time"


def column_run(fmu, mode, torque, k_t=100.0, j_c=0.005, b_c=0.05, h=1e-3, t_end=20.0):
    """A steering column under the wheel: a torsion bar k_t [N·m/rad] from the
    wheel θ to the pinion φ (inertia J_c [kg·m²], damping b_c [N·m·s/rad]),
    and a torque on the pinion (the rack's, through the pinion) ramped to
    `torque` [N·m] over 1 s. Values of the order of a passenger car's column
    (a torsion bar of about 1.7 N·m/deg); the checks below hold for any.

    torque mode: the FMU holds the wheel; m_ext = k_t (φ − θ).
    angle mode: the wheel is here too, J_str θ̈ = k_t (φ − θ) − b_str θ̇ + m_driver;
      m_driver = m_driver(θ̈ = 0) − j_arm θ̈ is affine in θ̈ (the FMU gives j_arm), so
      the wheel's equation is solved for θ̈ with the arm's inertia on the left:
      no algebraic loop, (J_str + j_arm) θ̈ = k_t (φ − θ) − b_str θ̇ + m_driver(θ̈ = 0).
    Semi-implicit Euler for what Python integrates, the FMU's inputs held over a step.
    Returns the final θ, φ, m_driver, θ̇.
    """
    s = Slave(fmu, name=f"column-{mode}")
    s.start(input_mode=1 if mode == "torque" else 2, amplitude=0.0)
    j_str, b_str = s.real("j_str", "b_str")
    theta = s.real("theta")[0]
    phi, dphi, omega = theta, 0.0, 0.0
    for k in range(int(round(t_end / h))):
        t = k * h
        m_in = torque * min(t / 1.0, 1.0)
        if mode == "torque":
            s.set(m_ext=k_t * (phi - theta))
            s.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
            theta, omega = s.real("theta", "omega")
        else:
            s.set(theta_in=theta, omega_in=omega, alpha_in=0.0)
            m_static, j_arm = s.real("m_driver", "j_arm")
            alpha = (k_t * (phi - theta) - b_str * omega + m_static) / (j_str + j_arm)
            omega += h * alpha
            theta += h * omega
            s.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
        ddphi = (m_in - b_c * dphi - k_t * (phi - theta)) / j_c
        dphi += h * ddphi
        phi += h * dphi
    if mode == "angle":
        s.set(theta_in=theta, omega_in=omega, alpha_in=0.0)
    m_driver = s.real("m_driver")[0]
    s.close()
    return theta, phi, m_driver, omega


def c_arm_at_zero():
    """c_arm of `driver-arm stiffness` at SWA 0 for the default shoulders (−20°, 20°)."""
    rows = list(csv.DictReader(driver_arm("stiffness", "--from", "0", "--to", "0").splitlines()))
    row = next(r for r in rows if float(r["alpha1_deg"]) == -20.0 and float(r["alpha4_deg"]) == 20.0)
    return float(row["c_arm"])


@pytest.mark.parametrize("mode", ["torque", "angle"])
def test_a_column_coupled_step_by_step_settles_at_the_static_balance(mode):
    """The column of `column_run` coupled to either variant with FMPy's
    step-by-step interface. At rest the torsion bar carries the pinion's torque
    (k_t (φ − θ) = M), the hands hold it (m_driver = −M), and the wheel has
    turned by M / c_arm, c_arm the linearised stiffness of `driver-arm
    stiffness`: the symmetric difference of ±M cancels the quadratic term, the
    cubic one is O(Δθ²) ≈ 1e-4 relative at Δθ ≈ 0.014 rad, within 1e-3."""
    k_t, m = 100.0, 0.1
    runs = {sign: column_run(FMU, mode, sign * m, k_t=k_t) for sign in (1.0, -1.0)}
    for sign, (theta, phi, m_driver, omega) in runs.items():
        assert abs(omega) < 1e-8, f"at rest: θ̇ = {omega}"
        assert abs(k_t * (phi - theta) - sign * m) < 1e-6, "the torsion bar carries the pinion's torque"
        assert abs(m_driver + sign * m) < 1e-6, f"the hands hold it: m_driver = {m_driver}"
    compliance = (runs[1.0][0] - runs[-1.0][0]) / (2 * m)
    c_arm = c_arm_at_zero()
    print(f"column + {mode} variant: dθ/dM = {compliance:.6f} rad/(N·m), 1/c_arm = {1 / c_arm:.6f}")
    assert abs(compliance * c_arm - 1.0) < 1e-3


def test_the_two_variants_coupled_to_the_column_agree():
    """The same column on the torque variant (the FMU integrates the wheel) and
    on the angle variant (Python integrates it with the arm's j_arm): the same
    physics, so the same trajectory up to each scheme's error: the coupling
    (inputs held over a step) and the semi-implicit Euler of Python's side,
    both at least first order in the step. Halving the step must then at
    least halve their difference (a different model under either variant
    would leave a difference that does not shrink)."""
    def difference(h):
        a = column_run(FMU, "torque", 0.1, h=h, t_end=2.0)
        b = column_run(FMU, "angle", 0.1, h=h, t_end=2.0)
        return abs(a[0] - b[0])

    d1, d2 = difference(2e-3), difference(1e-3)
    order = np.log2(d1 / d2)
    print(f"torque against angle variant on the column: |Δθ(2 s)| = {d1:.3e} at 2 ms, {d2:.3e} at 1 ms (order {order:.2f})")
    assert order >= 1.0


def test_errors_reach_the_logger():
    """A step that is not whole dt and a bad parameter: fmi2Error, and the
    logger gets the message that says what to change."""
    s = Slave(FMU, name="errors")
    s.start()
    with pytest.raises(FMICallException):
        s.fmu.doStep(currentCommunicationPoint=0.0, communicationStepSize=0.0015)
    assert any("not a whole multiple of dt = 0.001 s" in m for _, m in s.messages), s.messages
    assert any(status == 3 for status, _ in s.messages)
    s.close()
    s = Slave(FMU, name="bad-parameter")
    s.fmu.setupExperiment(startTime=0.0)
    s.set(j_str=-1.0)
    s.fmu.enterInitializationMode()
    with pytest.raises(FMICallException):
        s.fmu.exitInitializationMode()
    assert any("the wheel inertia J_str is -1" in m for _, m in s.messages), s.messages
    s.fmu.freeInstance()
    shutil.rmtree(s.dir, ignore_errors=True)
