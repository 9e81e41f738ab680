"""The Python package against the command line it stands for.

Every experiment is compared with the `driver-arm` command of its name, run as
a program on the same options: the columns must equal the CSV's bit for bit
(the same numbers, read back from the shortest text that round-trips), and an
error must carry the message the command prints. `DRIVER_ARM` names the
binary (default: the workspace's target/release/driver-arm, which
`cargo build --release -p arm-dynamics` makes).
"""

import csv
import io
import json
import math
import os
import pickle
import subprocess
import threading
import time
import warnings
from pathlib import Path

import numpy as np
import pytest

import driver_arm as da

ROOT = Path(__file__).resolve().parents[2]
BINARY = Path(os.environ.get("DRIVER_ARM", ROOT / "target" / "release" / "driver-arm"))


def cli(*args, ok=True):
    """Runs `driver-arm ARGS`; its standard output, or (status, message) when `ok` is False."""
    if not BINARY.exists():
        pytest.fail(f"no driver-arm binary at {BINARY}: build it with `cargo build --release -p arm-dynamics` or set DRIVER_ARM")
    run = subprocess.run([str(BINARY), *map(str, args)], capture_output=True, text=True)
    if ok:
        assert run.returncode == 0, run.stderr
        return run.stdout
    assert run.returncode != 0, f"driver-arm {' '.join(map(str, args))} succeeded"
    return run.returncode, run.stderr.strip().removeprefix("error: ")


def columns(text):
    """A CSV text as {name: float64 array}."""
    rows = list(csv.reader(io.StringIO(text)))
    header, body = rows[0], rows[1:]
    return {name: np.array([float(r[i]) for r in body]) for i, name in enumerate(header)}


def assert_same_table(got, text):
    """The package's columns are the CSV's: the same names in order, the same bits."""
    want = columns(text)
    assert list(got) == list(want)
    for name in want:
        assert got[name].dtype == np.float64
        np.testing.assert_array_equal(got[name], want[name], err_msg=name)


@pytest.fixture
def params_file(tmp_path):
    path = tmp_path / "params.json"
    path.write_text(json.dumps({"m2": 2.4, "l3": 0.36, "alpha1_deg": -10, "alpha4_deg": 10}))
    return path


# --- parameters -------------------------------------------------------------


def test_params_print_as_the_command_does():
    assert da.Params().to_json() + "\n" == cli("params")


def test_params_round_trip(params_file):
    p = da.Params.load(params_file)
    assert da.Params.from_json(p.to_json()) == p
    assert pickle.loads(pickle.dumps(p)) == p
    assert cli("params", "--params", params_file) == p.to_json() + "\n"
    assert p["m2"] == 2.4 and p.l3 == 0.36
    assert p.to_dict()["alpha1_deg"] == -10


def test_params_change_and_validate():
    p = da.Params(m2=2.5)
    assert p.m2 == 2.5 and p.replace(m3=1.9).m3 == 1.9 and p.replace(m3=1.9).m2 == 2.5
    assert da.Params(body_mass_kg=90.0) != da.Params()
    with pytest.raises(da.InputError, match="body_mass_kg rescales"):
        p.replace(body_mass_kg=90.0)
    with pytest.raises(da.InputError, match="mm2") as e:
        da.Params(mm2=1.0)
    assert "m2" in str(e.value)
    with pytest.raises(AttributeError):
        _ = p.no_such_parameter
    centre = [c + 0.01 for c in da.Params().c_sw]
    assert da.Params(c_sw=np.array(centre), m2=np.float64(2.5)).c_sw == centre
    with pytest.raises(da.InputError, match="m2.*a number"):
        da.Params(m2=object())


@pytest.mark.parametrize("content", ['{"m2": -1}', '{"mm2": 1}', '{"m2": "heavy"}', '{"m2": 1, "m2": 2}', "[1, 2]", "{"])
def test_params_errors_are_the_commands(tmp_path, content):
    path = tmp_path / "bad.json"
    path.write_text(content)
    status, message = cli("params", "--params", path, ok=False)
    assert status == 1
    with pytest.raises(da.InputError) as e:
        da.Params.load(path)
    assert str(e.value) == message
    assert isinstance(e.value, ValueError)


# --- experiments against the commands -----------------------------------------


def test_sweep_defaults():
    assert_same_table(da.sweep(), cli("sweep"))


def test_sweep_options(params_file):
    p = da.Params.load(params_file)
    got = da.sweep(-10, 12.5, 2.5, alpha1=-20, alpha4=20, params=p)
    assert_same_table(got, cli("sweep", "--from", -10, "--to", 12.5, "--step", 2.5, "--alpha1", -20, "--alpha4", 20, "--params", params_file))


def test_sweep_past_the_reach_warns_as_the_command_says():
    with pytest.warns(da.DriverArmWarning, match="unreachable"):
        got = da.sweep(90, 110, 5)
    text = cli("sweep", "--from", 90, "--to", 110, "--step", 5)
    assert_same_table(got, text)


def test_sweep_with_no_row_is_a_computation_error():
    status, message = cli("sweep", "--from", 190, "--to", 200, ok=False)
    assert status == 3
    with pytest.raises(da.ComputationError) as e:
        da.sweep(190, 200)
    assert str(e.value) == message


def test_stiffness_defaults():
    assert_same_table(da.stiffness(), cli("stiffness"))


def test_stiffness_options():
    got = da.stiffness(-20, 20, 10, stiffness=[30, 12, 18], damping=[2, 1, 1], j_str=0.05, preload="profile")
    want = cli("stiffness", "--from", -20, "--to", 20, "--step", 10, "--stiffness", "30,12,18", "--damping", "2,1,1", "--j-str", 0.05, "--preload", "profile")
    assert_same_table(got, want)


def test_stiffness_of_the_muscles():
    got = da.stiffness(-10, 10, 10, joints="muscles", cocontraction=0.05)
    assert_same_table(got, cli("stiffness", "--from", -10, "--to", 10, "--step", 10, "--joints", "muscles", "--cocontraction", 0.05))


def test_population_is_the_commands_bands(tmp_path):
    got = da.population(n=20, seed=3, step=20, threads=2)
    cli("population", "--n", 20, "--seed", 3, "--step", 20, "--threads", 2, "--out", tmp_path)
    assert_same_table(got, (tmp_path / "bands.csv").read_text())
    # Nothing varied: every percentile is the sweep's torque.
    none = da.population(n=2, vary=["none"], from_deg=-20, to_deg=20, step=20, percentiles=[5, 50])
    swept = da.sweep(-20, 20, 20)
    assert np.array_equal(none["tau_beta1_p5"], swept["tau_beta1"]) and np.array_equal(none["tau_beta1_p50"], swept["tau_beta1"])


def test_population_refuses_an_unknown_quantity():
    with pytest.raises(da.InputError, match="did you mean `stature`"):
        da.population(n=2, vary=["statue"])


def test_rig_defaults():
    assert_same_table(da.rig(), cli("rig"))


def test_rig_options(params_file):
    p = da.Params.load(params_file)
    got = da.rig(swa=15, amplitude=2, f_start=0.5, f_end=10, duration=2, dt=0.002, method="midpoint", params=p, alpha1=0, alpha4=0)
    want = cli("rig", "--swa", 15, "--amplitude", 2, "--f-start", 0.5, "--f-end", 10, "--duration", 2, "--dt", 0.002, "--method", "midpoint", "--params", params_file, "--alpha1", 0, "--alpha4", 0)
    assert_same_table(got, want)


def test_rig_adams():
    # The multistep methods and their order, as the command line runs them.
    got = da.rig(duration=0.5, method="adams-bashforth", order=6)
    assert_same_table(got, cli("rig", "--duration", 0.5, "--method", "adams-bashforth", "--order", 6))
    with pytest.raises(da.InputError, match="--order is 9: give an order from 1 to 8"):
        da.rig(duration=0.5, method="adams", order=9)


def test_manoeuvre():
    assert_same_table(da.manoeuvre(), cli("manoeuvre"))
    assert_same_table(da.manoeuvre(amplitude=30, frequency=1, duration=1, dt=0.005), cli("manoeuvre", "--amplitude", 30, "--frequency", 1, "--duration", 1, "--dt", 0.005))


def test_muscles():
    assert_same_table(da.muscles(-20, 20, 10, exponent=3), cli("muscles", "--from", -20, "--to", 20, "--step", 10, "--exponent", 3))
    assert da.muscles(swa=10, cocontraction=0.1) == json.loads(cli("muscles", "--swa", 10, "--cocontraction", 0.1, "--json"))


def test_frf_of_a_rig_log_in_memory_and_on_disk(tmp_path):
    log = tmp_path / "log.csv"
    log.write_text(cli("rig", "--duration", 10))
    cli("frf", log, "--out", tmp_path / "frf")
    want = json.loads((tmp_path / "frf" / "log_fit.json").read_text())
    for logs in ([log], [da.rig(duration=10)]):
        [got] = da.frf(logs)
        table = got.pop("frf")
        assert_same_table(table, (tmp_path / "frf" / "log_frf.csv").read_text())
        got.pop("log"), want.pop("log", None)
        assert got == want


def test_frf_pooled_needs_two_logs(tmp_path):
    log = tmp_path / "log.csv"
    log.write_text(cli("rig", "--duration", 2))
    status, message = cli("frf", log, "--pooled", "--out", tmp_path / "frf", ok=False)
    assert status == 1
    with pytest.raises(da.InputError) as e:
        da.frf([log], pooled=True)
    assert str(e.value) == message


# --- the kernels -----------------------------------------------------------


STATE = [-0.3490658503988659, 0.3490658503988659, -0.6, 0.9, 1.1, -0.55, 0.2, -0.1]
RATES = [0.1, -0.2, 0.3, 0.05, -0.4, 0.25, 0.15, -0.05]


def test_evaluate_is_the_commands_eval():
    want = json.loads(cli("eval", "--q", ",".join(map(str, STATE)), "--qdot", ",".join(map(str, RATES)), "--swa", 12))
    got = da.Arm().evaluate(np.array(STATE), RATES, theta=math.radians(12))
    for key in ["x", "T", "g_conv", "C", "C_q", "C_conv", "Mbar"]:
        np.testing.assert_array_equal(got[key].ravel(), np.array(want[key]), err_msg=key)
    assert got["T"].shape == (15, 8) and got["C_q"].shape == (6, 8) and got["Mbar"].shape == (8, 8)
    np.testing.assert_array_equal(got["Mbar"], got["Mbar"].T)


def test_statics_are_the_sweeps_row():
    row = {k: v[0] for k, v in da.sweep(20, 20).items()}
    s = da.statics(20)
    np.testing.assert_array_equal(s["q"], [row[c] for c in da.COORDINATES])
    np.testing.assert_array_equal(s["tau"], [row["tau_" + c] for c in da.COORDINATES])
    np.testing.assert_array_equal(s["reactions"][0], [row["shoulder_r_" + k] for k in ["Fx", "Fy", "Fz", "Mx", "My", "Mz"]])
    assert s["m_str"] == row["m_str"] and da.Arm.reaction_joints[0] == "shoulder_r"
    np.testing.assert_array_equal(da.posture(20), s["q"])


def test_the_batch_is_the_single_call_bit_for_bit():
    arm = da.Arm(da.Params(m2=2.2))
    rng = np.random.default_rng(7)
    n = 2500  # more than one chunk of the batch
    q = np.array(STATE) + 0.1 * rng.standard_normal((n, 8))
    qd = rng.standard_normal((n, 8))
    theta, theta_dot = rng.uniform(-1, 1, n), rng.standard_normal(n)
    batch = arm.evaluate_batch(q, theta, qd, theta_dot)
    for i in [0, 1, 1023, 1024, n - 1]:
        one = arm.evaluate(q[i], qd[i], theta[i], theta_dot[i])
        for key, value in one.items():
            assert batch[key].shape == (n, *value.shape)
            np.testing.assert_array_equal(batch[key][i], value, err_msg=f"{key} of state {i}")
    zero = arm.evaluate_batch(q[:3], theta[:3])
    np.testing.assert_array_equal(zero["x"][2], arm.evaluate(q[2], None, theta[2])["x"])


def test_keys_and_out_give_the_same_numbers():
    arm = da.Arm()
    rng = np.random.default_rng(3)
    q, theta = np.array(STATE) + 0.1 * rng.standard_normal((300, 8)), rng.uniform(-1, 1, 300)
    full = arm.evaluate_batch(q, theta)
    some = arm.evaluate_batch(q, theta, keys=["C_q", "T"])
    assert list(some) == ["T", "C_q"]
    out = {k: np.full_like(v, np.nan) for k, v in full.items()}
    filled = arm.evaluate_batch(q, theta, out=out)
    assert filled is out and all(filled[k] is out[k] for k in out)
    for k in full:
        np.testing.assert_array_equal(filled[k], full[k], err_msg=k)
    np.testing.assert_array_equal(some["T"], full["T"])
    assert list(arm.evaluate(q[0], keys=["Mbar"])) == ["Mbar"]
    with pytest.raises(da.InputError, match='no output named "M": the keys are x, T'):
        arm.evaluate(q[0], keys=["M"])
    with pytest.raises(da.InputError, match=r'out\["T"\] must be a C-contiguous float64 array of shape \(300, 15, 8\), found shape \(300, 8, 15\)'):
        arm.evaluate_batch(q, theta, keys=["T"], out={"T": np.zeros((300, 8, 15))})
    with pytest.raises(da.InputError, match=r'out\["x"\] must be .*: out has none'):
        arm.evaluate_batch(q, theta, keys=["x"], out={})
    same = np.zeros((300, 15))
    with pytest.raises(da.InputError, match=r'out\["g_conv"\] cannot be written'):
        arm.evaluate_batch(q, theta, keys=["x", "g_conv"], out={"x": same, "g_conv": same})
    frozen = np.zeros((300, 15))
    frozen.flags.writeable = False
    with pytest.raises(da.InputError, match=r'out\["x"\] cannot be written'):
        arm.evaluate_batch(q, theta, keys=["x"], out={"x": frozen})


def test_inputs_of_other_types_are_converted():
    arm = da.Arm()
    want = arm.evaluate(np.array(STATE))["x"]
    np.testing.assert_array_equal(arm.evaluate(STATE)["x"], want)
    single = np.array(STATE, dtype=np.float32)
    np.testing.assert_array_equal(arm.evaluate(single)["x"], arm.evaluate(single.astype(np.float64))["x"])
    np.testing.assert_array_equal(arm.evaluate(np.zeros(8, dtype=np.int64))["x"], arm.evaluate(np.zeros(8))["x"])
    strided = np.repeat(np.array(STATE), 2)[::2]
    np.testing.assert_array_equal(arm.evaluate(strided)["x"], want)


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda a: a.evaluate(np.zeros(7)), r"q must have shape \(8,\), found \(7,\)"),
        (lambda a: a.evaluate(np.zeros((2, 8))), r"q must have shape \(8,\), found \(2, 8\)"),
        (lambda a: a.evaluate(np.zeros(8), np.zeros(3)), r"qdot must have shape \(8,\), found \(3,\)"),
        (lambda a: a.evaluate(np.zeros(8, dtype=complex)), "q must be real numbers .* found dtype complex128"),
        (lambda a: a.evaluate(["a"] * 8), "q must be real numbers .* found dtype <U1"),
        (lambda a: a.evaluate(np.full(8, np.nan)), "the state must be finite numbers, found NaN"),
        (lambda a: a.evaluate(np.zeros(8), theta_dot=math.inf), "the state must be finite numbers, found inf"),
        (lambda a: a.evaluate_batch(np.zeros((4, 7)), np.zeros(4)), r"q must have shape \(n, 8\), found \(4, 7\)"),
        (lambda a: a.evaluate_batch(np.zeros((4, 8)), np.zeros(3)), "theta has 3 rows and q has 4"),
        (lambda a: a.evaluate_batch(np.zeros((4, 8)), np.array([0, 0, np.nan, 0])), "found NaN in theta of state 2"),
    ],
)
def test_bad_arrays_are_input_errors(call, message):
    with pytest.raises(da.InputError, match=message):
        call(da.Arm())


@pytest.mark.parametrize(
    "call, args",
    [
        (lambda: da.rig(dt=0), ["rig", "--dt", 0]),
        (lambda: da.rig(stiffness=[1, 2]), ["rig", "--stiffness", "1,2"]),
        (lambda: da.rig(f_end=900), ["rig", "--f-end", 900]),
        (lambda: da.sweep(step=0), ["sweep", "--step", 0]),
        (lambda: da.stiffness(preload="profile", damping=[-1, 1, 1]), ["stiffness", "--preload", "profile", "--damping", "-1,1,1"]),
        (lambda: da.muscles(swa=0, cocontraction=1.5), ["muscles", "--swa", 0, "--cocontraction", 1.5]),
        (lambda: da.frf([da.rig(duration=2)], band=[5, 1]), ["frf", "log.csv", "--band", "5,1"]),
    ],
)
def test_refused_values_say_what_the_command_says(call, args):
    status, message = cli(*args, ok=False)
    assert status == 1
    with pytest.raises(da.InputError) as e:
        call()
    assert str(e.value) == message


def test_a_bad_choice_names_the_choices():
    with pytest.raises(da.InputError, match="(?s)invalid value 'leapfrog' for '--method <METHOD>'.*rk4, midpoint"):
        da.rig(method="leapfrog")


@pytest.mark.parametrize("swa", [math.nan, -math.inf])
def test_an_angle_that_is_not_a_number_is_an_input_error(swa):
    with pytest.raises(da.InputError, match="swa_deg must be a finite number of degrees, found"):
        da.Arm().posture(swa)
    with pytest.raises(da.InputError, match="swa_deg must be a finite number"):
        da.statics(swa)


def test_no_posture_is_a_computation_error():
    with pytest.raises(da.ComputationError, match="SWA 200.000° is unreachable: the natural branch ends at"):
        da.Arm().posture(200)


def test_the_gil_is_released_while_rust_computes():
    """Another Python thread runs while `rig()` computes: with the GIL held it could not count."""
    counted, done = [0], threading.Event()

    def count():
        while not done.is_set():
            counted[0] += 1

    counter = threading.Thread(target=count)
    counter.start()
    time.sleep(0.05)
    before = counted[0]
    start = time.perf_counter()
    da.rig(duration=20)
    took = time.perf_counter() - start
    during = counted[0] - before
    done.set()
    counter.join()
    # Python switches threads every 5 ms while both need the GIL; the counting
    # thread counts far more than one switch's worth when it has the GIL alone.
    assert took > 0.02 and during > 1000, (took, during)


def test_warnings_are_one_per_run():
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        da.stiffness(80, 120, 20)
    said = [w for w in caught if issubclass(w.category, da.DriverArmWarning)]
    assert len(said) == 1 and "no row" in str(said[0].message)
