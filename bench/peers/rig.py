#!/usr/bin/env python3
"""The rig of `driver-arm rig` in CasADi: IDAS on the index-1 DAE and CVODES on the ODE, against the Rust integrators.

The same equations as the Rust (docs/spec.md §6; the arm derived by generate.py from the spec,
nothing read from the Rust that model-gen generates): state z = (beta1, beta2, beta3, beta4,
gamma2, gamma3, theta), alpha1 and alpha4 locked,

    [ M    C_z^T ] [ z'' ]   [ f(t, z, z') ]          M = diag(T^T M_com T over the arm, J_str)
    [ C_z  0     ] [ lam ] = [ -(d(C_z z')/dz) z' ]   f = (tau0 - K (q - q0) - B q' + Q_g - h,  M_dist(t) - b_str theta')

with tau0 = -Q_g(q0) (the statics without preload), K, B and the rig of `driver-arm rig`'s
defaults, and M_dist the thesis's 0.1-20 Hz chirp at 1 N m over 20 s. IDAS integrates it as a
semi-explicit index-1 DAE, differential (z, z'), algebraic (z'', lam).

CVODES integrates the same system as an ODE in x = (z, z') (14 states): the right-hand side is
(z', z''), with z'' and lam solved from the system above inside it, on SX (--cvodes-form): "schur"
(the default, the fastest of the three) solves M w = [f, C_z^T] symbolically (M is structurally
block diagonal up to a permutation), then the 6x6 (C_z M^-1 C_z^T) lam = C_z M^-1 f + conv,
z'' = M^-1 (f - C_z^T lam); "kkt" is CasADi's symbolic solve of the whole 13x13 system; "mx" the
13x13 system on MX with LAPACK's LU at each evaluation. Adams with Newton iteration by default
(--cvodes-lmm, --cvodes-iteration). The ODE keeps C'' = 0 only, so C and C_z z' drift with the
integration error; the sweep prints max |C|_2 and max |C_z z'|_2 over the 1 ms grid.
--baumgarte ALPHA,BETA puts C_z z'' = -conv - 2 alpha C_z z' - beta^2 C in the second row instead.
Both integrators evaluate CasADi's SX functions in its virtual machine, as CasADi does by default;
--jit compiles them and their Jacobians with the system's C compiler (CasADi's "shell" jit, -O3)
for every integrator of the sweep and of the timing (the IDAS cross-check at rtol 1e-11 stays
interpreted).

The Rust side is `rig-run` (bench/src/bin/rig-run.rs: `rig::run`, the code of `driver-arm rig
--swa 30`, timed in its own process around the run). What is read from it besides the runs: the
parameters and the posture q0 at the rig's angle, both inputs of the problem; q0 is checked on
the constraints here.

    rig.py --rust target/release/rig-run                  # the comparison, IDAS and CVODES
    rig.py --rust target/release/rig-run --casadi cvodes  # CVODES only (or idas only)
    rig.py --rust target/release/rig-run --fixture F.csv  # and write CasADi's (IDAS's) theta(t) at a few times
    rig.py --rust target/release/rig-run --rust-method adams8  # another Rust method matched and timed

Prints: the max |theta| and |m_driver| differences of each run against the reference (the Rust
partitioned RK4 at dt = 1/8 ms, and IDAS at rtol 1e-11 as a cross-check of the equations), for
each tolerance of each integrator, then the timing in interleaved rounds (each round: the Rust
run, then IDAS, then CVODES; one line per integrator, IDAS's as it was: "casadi integrator call",
"ratio casadi/rust"). CVODES is timed twice: the integrator call alone ("casadi cvodes", theta
and z' on the grid only), and with m_driver at every sample ("casadi cvodes+m_driver": lambda
from the right-hand side's solve at each of the 20 000 samples, then -C_theta^T lambda), which is
what the Rust run's time includes and so the like-for-like figure. Each integrator is timed at its first tolerance whose theta error is at or
below the Rust 1 ms error of --rust-method (partitioned by default; or --accept); with --casadi idas, none such is an error,
otherwise the most accurate is timed and labelled UNEQUAL ACCURACY.
"""

import argparse
import csv
import io
import json
import math
import os
import statistics
import subprocess
import sys
import time

import casadi as ca

from generate import PARAMETERS, arm, masses

SWA = 30.0
J_STR, B_STR = 0.03, 0.065
# driver-arm rig's defaults: shoulder flexion beta1/beta4, humeral rotation gamma2/gamma3, elbow beta2/beta3.
K = {"beta1": 20.0, "beta4": 20.0, "gamma2": 10.0, "gamma3": 10.0, "beta2": 15.0, "beta3": 15.0}
B = {"beta1": 1.0, "beta4": 1.0, "gamma2": 0.5, "gamma3": 0.5, "beta2": 0.8, "beta3": 0.8}
NAMES = ["beta1", "beta2", "beta3", "beta4", "gamma2", "gamma3"]  # the Rust state's order (rig::DOFS)
COORD = ["alpha1", "alpha4", "beta1", "beta2", "beta3", "beta4", "gamma2", "gamma3"]
AMPLITUDE, F0, F1, DURATION, DT = 1.0, 0.1, 20.0, 20.0, 1e-3


def run(cmd):
    return subprocess.run(cmd, check=True, capture_output=True, text=True).stdout


def inputs(rust):
    """p[21] in the model file's order and q0 (8) at SWA 30."""
    js = json.loads(run([rust, "inputs"]))
    assert len(js["p"]) == len(PARAMETERS)
    return js["p"], js["q0"]


def rig_log(rust, method, dt, repeat=1):
    """rig::run at SWA 30: (t, theta, m_driver) every dt, and the in-process wall time of each run."""
    r = subprocess.run([rust, method, repr(dt), str(repeat)], check=True, capture_output=True, text=True)
    rows = list(csv.DictReader(io.StringIO(r.stdout)))
    seconds = [float(line.split()[1]) for line in r.stderr.splitlines() if line.startswith("seconds ")]
    return [(float(r["t"]), float(r["theta"]), float(r["m_driver"])) for r in rows], seconds


def equations(p_num, q0):
    """The rig's terms on SX: z, z', t, M, f, C, C_z, the convective term of C, and z0."""
    z, zd, t = ca.SX.sym("z", 7), ca.SX.sym("zd", 7), ca.SX.sym("t")
    q = [q0[0], q0[1]] + [None] * 6
    for k, name in enumerate(NAMES):
        q[COORD.index(name)] = z[k]
    p = [ca.SX(v) for v in p_num]
    x, hands, targets = arm(q, p, z[6], ca.sin, ca.cos, ca.sqrt)
    x = ca.vertcat(*x)
    c = ca.vertcat(*hands) - ca.vertcat(*targets)
    T = ca.jacobian(x, z)
    g_conv = ca.jtimes(ca.jtimes(x, z, zd), z, zd)
    m_com = ca.diag(ca.vertcat(*masses(p_num)))
    gravity = ca.vertcat(*[v for m in masses(p_num)[::3] for v in (0.0, 0.0, -m * p_num[PARAMETERS.index("g")])])
    mass = ca.mtimes([T.T, m_com, T]) + ca.diag(ca.vertcat(0, 0, 0, 0, 0, 0, J_STR))
    q_g = ca.mtimes(T.T, gravity)
    h = ca.mtimes([T.T, m_com, g_conv])
    # tau0 = -Q_g(q0), the static torque without preload.
    z0 = [q0[COORD.index(n)] for n in NAMES] + [math.radians(SWA)]
    tau0 = -ca.Function("qg", [z], [q_g])(z0)
    tau = [tau0[k] - K[n] * (z[k] - z0[k]) - B[n] * zd[k] for k, n in enumerate(NAMES)]
    phase = 2 * math.pi * (F0 * t + (F1 - F0) * t * t / (2 * DURATION))
    motor = ca.if_else(t <= DURATION, AMPLITUDE * ca.sin(phase), 0)
    f = ca.vertcat(*[tau[k] + q_g[k] - h[k] for k in range(6)], motor - B_STR * zd[6])
    c_z = ca.jacobian(c, z)
    conv = ca.jtimes(ca.jtimes(c, z, zd), z, zd)
    return {"z": z, "zd": zd, "t": t, "mass": mass, "f": f, "c": c, "c_z": c_z, "conv": conv, "z0": z0}


def dae(p_num, q0):
    e = equations(p_num, q0)
    z, zd, t, mass, f, c, c_z, conv, z0 = (e[k] for k in ("z", "zd", "t", "mass", "f", "c", "c_z", "conv", "z0"))
    zdd, lam = ca.SX.sym("zdd", 7), ca.SX.sym("lam", 6)
    alg = ca.vertcat(ca.mtimes(mass, zdd) + ca.mtimes(c_z.T, lam) - f, ca.mtimes(c_z, zdd) + conv)
    residual = ca.Function("c", [z], [c])(z0)
    m_driver = ca.Function("m_driver", [z, lam], [-ca.mtimes(c_z[:, 6].T, lam)])
    return {"x": ca.vertcat(z, zd), "z": ca.vertcat(zdd, lam), "t": t, "ode": ca.vertcat(zd, zdd), "alg": alg}, z0, residual, m_driver


def ode(p_num, q0, form="kkt", baumgarte=None):
    """The same equations as an ODE in x = (z, z') for CVODES: z'' and lam solved inside the right-hand side.

    form "kkt": CasADi's symbolic solve of the 13x13 system on SX; "schur": on SX, M^-1 [f, C_z^T] by
    the symbolic solve of M, then the 6x6 S = C_z M^-1 C_z^T; "mx": the 13x13 system on MX with a
    numeric LU (linsol "lapacklu") at every evaluation. baumgarte (alpha, beta): the acceleration
    constraint C_z z'' = -conv - 2 alpha C_z z' - beta^2 C instead of C_z z'' = -conv.
    Returns the problem, a Function (t, z, z') -> lam, and a Function z, z' -> (C, C_z z')."""
    e = equations(p_num, q0)
    z, zd, t, mass, f, c, c_z, conv = (e[k] for k in ("z", "zd", "t", "mass", "f", "c", "c_z", "conv"))
    rhs = -conv
    if baumgarte is not None:
        a, b = baumgarte
        rhs = rhs - 2 * a * ca.mtimes(c_z, zd) - b * b * c
    if form == "kkt":
        sol = ca.solve(ca.blockcat([[mass, c_z.T], [c_z, ca.SX(6, 6)]]), ca.vertcat(f, rhs))
        zdd, lam = sol[:7], sol[7:]
    elif form == "schur":
        w = ca.solve(mass, ca.horzcat(f, c_z.T))
        lam = ca.solve(ca.mtimes(c_z, w[:, 1:]), ca.mtimes(c_z, w[:, 0]) - rhs)
        zdd = w[:, 0] - ca.mtimes(w[:, 1:], lam)
    elif form == "mx":
        terms = ca.Function("terms", [t, z, zd], [mass, c_z, f, rhs])
        tm, zm, zdm = ca.MX.sym("t"), ca.MX.sym("z", 7), ca.MX.sym("zd", 7)
        mm, cm, fm, rm = terms(tm, zm, zdm)
        sol = ca.solve(ca.blockcat([[mm, cm.T], [cm, ca.MX(6, 6)]]), ca.vertcat(fm, rm), "lapacklu")
        lam_f = ca.Function("lam", [tm, zm, zdm], [sol[7:]])
        drift = ca.Function("drift", [z, zd], [c, ca.mtimes(c_z, zd)])
        return {"x": ca.vertcat(zm, zdm), "t": tm, "ode": ca.vertcat(zdm, sol[:7])}, lam_f, drift
    else:
        raise ValueError(form)
    lam_f = ca.Function("lam", [t, z, zd], [lam])
    drift = ca.Function("drift", [z, zd], [c, ca.mtimes(c_z, zd)])
    return {"x": ca.vertcat(z, zd), "t": t, "ode": ca.vertcat(zd, zdd)}, lam_f, drift


JIT = {"jit": True, "compiler": "shell", "jit_options": {"flags": ["-O3"]}}  # --jit: the system's C compiler


def casadi_run(problem, z0, m_driver, rtol, atol, jit=False):
    grid = [k * DT for k in range(1, int(round(DURATION / DT)) + 1)]
    opts = {"reltol": rtol, "abstol": atol, "max_num_steps": 1000000, "suppress_algebraic": True}
    F = ca.integrator("F", "idas", problem, 0.0, grid, {**opts, **JIT} if jit else opts)
    x0 = z0 + [0.0] * 7

    def once():
        return F(x0=x0, z0=[0.0] * 13)

    r = once()
    xf, zf = r["xf"].full(), r["zf"].full()
    theta = [z0[6]] + list(xf[6, :])
    md = [0.0] + [float(m_driver(xf[:7, k], zf[7:, k])) for k in range(len(grid))]
    return theta, md, once


def cvodes_run(problem, z0, m_driver, lam_f, drift, rtol, atol, lmm="bdf", iteration="newton", jit=False):
    """CVODES on the ODE: theta, m_driver on the 1 ms grid, max |C|_2 and max |C_z z'|_2 over it, (steps, rhs evaluations), the call."""
    grid = [k * DT for k in range(1, int(round(DURATION / DT)) + 1)]
    opts = {"reltol": rtol, "abstol": atol, "max_num_steps": 1000000,
            "linear_multistep_method": lmm, "nonlinear_solver_iteration": iteration}
    F = ca.integrator("F", "cvodes", problem, 0.0, grid, {**opts, **JIT} if jit else opts)
    x0 = z0 + [0.0] * 7

    def once():
        return F(x0=x0)

    n = len(grid)
    # m_driver at every sample, as the Rust run gives it (its lambda from the
    # stage solve): lambda from the right-hand side's solve, then -C_theta^T lambda;
    # mapped over the grid, one function, compiled with --jit as the integrator is.
    xs = ca.MX.sym("xs", 14, n)
    lam_all = lam_f.map(n)(ca.DM(grid).T, xs[:7, :], xs[7:, :])
    outputs = ca.Function("outputs", [xs], [m_driver.map(n)(xs[:7, :], lam_all)], JIT if jit else {})

    def with_outputs():
        xf = once()["xf"]
        return xf, outputs(xf)

    xf, md_all = with_outputs()
    stats = F.stats()
    steps = (stats.get("nsteps"), stats.get("nfevals"))
    md = [0.0] + list(md_all.full().ravel())
    c, cd = drift.map(n)(xf[:7, :], xf[7:, :])
    c_max = float(ca.mmax(ca.sqrt(ca.sum1(c * c))))
    cd_max = float(ca.mmax(ca.sqrt(ca.sum1(cd * cd))))
    theta = [z0[6]] + list(xf[6, :].full().ravel())
    return theta, md, c_max, cd_max, steps, once, with_outputs


def pick(runs, target):
    """(rtol, call, errors) of the first run whose theta error is at or below target, and True;
    else the most accurate run and False. runs: (rtol, call, (dtheta, dm_driver)), loosest first."""
    for run in runs:
        if run[2][0] <= target:
            return run, True
    return min(runs, key=lambda run: run[2][0]), False


def max_diff(a, b):
    return max(abs(x - y) for x, y in zip(a, b))


def rounds_line(rounds, rust, casadi, name):
    """The timing line; name "" is IDAS's line as it was before CVODES ("casadi integrator call", "ratio casadi/rust")."""
    ratios = [c / w for c, w in zip(casadi, rust)]
    who = f"casadi {name}" if name else "casadi"
    return (f"rounds {rounds}: rust rig::run (20 000 steps) median {statistics.median(rust) * 1e3:.1f} ms "
            f"[{min(rust) * 1e3:.1f}, {max(rust) * 1e3:.1f}]; {who} integrator call median {statistics.median(casadi) * 1e3:.1f} ms "
            f"[{min(casadi) * 1e3:.1f}, {max(casadi) * 1e3:.1f}]; ratio {who}/rust median {statistics.median(ratios):.1f} "
            f"[{min(ratios):.1f}, {max(ratios):.1f}]")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--rust", required=True)
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--fixture")
    ap.add_argument("--accept", type=float, help="time CasADi at the first tolerance whose theta error is below this, not the Rust error")
    ap.add_argument("--rtols", default="1e-6,1e-7,1e-8,1e-9,1e-10,1e-11", help="CasADi's relative tolerances to try, loosest first")
    ap.add_argument("--casadi", choices=("idas", "cvodes", "both"), default="both", help="which CasADi integrator(s): IDAS on the DAE, CVODES on the ODE")
    ap.add_argument("--cvodes-rtols", default="1e-8,3e-9,1e-9,3e-10,1e-10,3e-11,1e-11,3e-12,1e-12,3e-13,1e-13", help="CVODES's relative tolerances to try, loosest first (atol = rtol/100)")
    ap.add_argument("--cvodes-form", choices=("kkt", "schur", "mx"), default="schur", help="how the ODE's right-hand side solves for z'' and lam (see ode())")
    ap.add_argument("--cvodes-lmm", choices=("bdf", "adams"), default="adams", help="CVODES's linear multistep method")
    ap.add_argument("--cvodes-iteration", choices=("newton", "functional"), default="newton", help="CVODES's nonlinear solver iteration")
    ap.add_argument("--jit", action="store_true", help="both integrators with CasADi's jit: the DAE/ODE functions and their Jacobians compiled (gcc -O3) instead of interpreted")
    ap.add_argument("--rust-method", default="partitioned",
                    help="the Rust method matched and timed, by rig-run's names: partitioned, rk4, adamsK (Adams-Bashforth-Moulton of order K), abK (Adams-Bashforth)")
    ap.add_argument("--baumgarte", help="ALPHA,BETA: stabilise the ODE's constraint drift (-2 alpha C' - beta^2 C); none by default")
    args = ap.parse_args()
    if args.fixture and args.casadi == "cvodes":
        sys.exit("--fixture writes IDAS's run: not with --casadi cvodes")
    # generate.check_model_file() is stale against the model file (its coordinates are tables now): not called.
    p, q0 = inputs(args.rust)
    problem, z0, residual, m_driver = dae(p, q0)
    print(f"|C(q0)| = {float(ca.norm_inf(residual)):.2e}")
    ref_log, _ = rig_log(args.rust, "partitioned", 1.25e-4)
    ref = ref_log[::8]
    ref_theta, ref_md = [r[1] for r in ref], [r[2] for r in ref]
    assert len(ref) == 20001 and abs(ref[-1][0] - 20.0) < 1e-9
    results = {}
    ours = args.rust_method
    for method in dict.fromkeys((ours, "partitioned", "rk4")):
        log, _ = rig_log(args.rust, method, DT)
        results[method] = (max_diff([r[1] for r in log], ref_theta), max_diff([r[2] for r in log], ref_md))
        print(f"rust {method:12s} dt 1 ms: max|dtheta| {results[method][0]:.3e} rad, max|dm_driver| {results[method][1]:.3e} N m")
    target = args.accept if args.accept else results[ours][0]
    timed = []  # (name for the rounds line, the call)
    if args.casadi in ("idas", "both"):
        tight = casadi_run(problem, z0, m_driver, 1e-11, 1e-13)
        print(f"casadi idas rtol 1e-11 against the Rust reference: max|dtheta| {max_diff(tight[0], ref_theta):.3e}, "
              f"max|dm_driver| {max_diff(tight[1], ref_md):.3e}")
        runs = []
        for rtol in [float(x) for x in args.rtols.split(",")]:
            th, md, once = casadi_run(problem, z0, m_driver, rtol, rtol * 1e-2, args.jit)
            e = (max_diff(th, ref_theta), max_diff(md, ref_md))
            print(f"casadi idas rtol {rtol:.0e} atol {rtol * 1e-2:.0e}: max|dtheta| {e[0]:.3e}, max|dm_driver| {e[1]:.3e}")
            runs.append((rtol, once, e))
        (rtol, once, e), reached = pick(runs, target)
        if not reached:
            if args.casadi == "idas":
                sys.exit("no CasADi tolerance reached the Rust error")
            # With CVODES to come, time IDAS's most accurate run instead, labelled.
            print(f"no CasADi idas tolerance reached the Rust error: timed the most accurate, "
                  f"CasADi rtol {rtol:.0e} (max|dtheta| {e[0]:.3e}) against Rust {ours} "
                  f"(max|dtheta| {results[ours][0]:.3e}), UNEQUAL ACCURACY")
        else:
            print(f"timed: CasADi rtol {rtol:.0e} (max|dtheta| {e[0]:.3e}) against Rust {ours} (max|dtheta| {results[ours][0]:.3e})")
        timed.append(("", once))
    if args.casadi in ("cvodes", "both"):
        baumgarte = tuple(float(v) for v in args.baumgarte.split(",")) if args.baumgarte else None
        t0 = time.perf_counter()
        ode_problem, lam_f, drift = ode(p, q0, args.cvodes_form, baumgarte)
        how = (f"form {args.cvodes_form}, {args.cvodes_lmm}/{args.cvodes_iteration}, {'jit' if args.jit else 'interpreted'}, "
               + (f"Baumgarte alpha {baumgarte[0]:g} beta {baumgarte[1]:g}" if baumgarte else "no drift stabilisation"))
        print(f"casadi cvodes on the ODE ({how}; built in {time.perf_counter() - t0:.1f} s)")
        runs = []
        for rtol in [float(x) for x in args.cvodes_rtols.split(",")]:
            th, md, c_max, cd_max, steps, once, with_outputs = cvodes_run(
                ode_problem, z0, m_driver, lam_f, drift, rtol, rtol * 1e-2, args.cvodes_lmm, args.cvodes_iteration, args.jit)
            e = (max_diff(th, ref_theta), max_diff(md, ref_md))
            print(f"casadi cvodes rtol {rtol:.0e} atol {rtol * 1e-2:.0e}: max|dtheta| {e[0]:.3e}, max|dm_driver| {e[1]:.3e}, "
                  f"max|C| {c_max:.1e} m, max|C_z zd| {cd_max:.1e} m/s, {steps[0]} steps, {steps[1]} rhs evaluations")
            runs.append((rtol, (once, with_outputs), e))
        (rtol, (once, with_outputs), e), reached = pick(runs, target)
        if not reached:
            print(f"no CasADi cvodes tolerance reached the Rust error: timed the most accurate, "
                  f"CasADi cvodes rtol {rtol:.0e} (max|dtheta| {e[0]:.3e}) against Rust {ours} "
                  f"(max|dtheta| {results[ours][0]:.3e}), UNEQUAL ACCURACY")
        else:
            print(f"timed: CasADi cvodes rtol {rtol:.0e} (max|dtheta| {e[0]:.3e}) against Rust {ours} "
                  f"(max|dtheta| {results[ours][0]:.3e})")
        # The integrator call alone (theta on the grid), and with m_driver at
        # every sample as the Rust run has it (the fair comparison of the two).
        timed += [("cvodes", once), ("cvodes+m_driver", with_outputs)]
    print("load average before the rounds: " + ", ".join(f"{v:.2f}" for v in os.getloadavg()))
    rust, casadi = [], [[] for _ in timed]
    for _ in range(args.rounds):
        # One round: the Rust run (the median of 3 in its process), then each CasADi call (IDAS, then CVODES).
        _, w = rig_log(args.rust, ours, DT, 3)
        rust.append(statistics.median(w))
        for k, (_, once) in enumerate(timed):
            t0 = time.perf_counter()
            once()
            casadi[k].append(time.perf_counter() - t0)
    print("load average after the rounds: " + ", ".join(f"{v:.2f}" for v in os.getloadavg()))
    for (name, _), c in zip(timed, casadi):
        print(rounds_line(args.rounds, rust, c, name))
    if args.fixture:
        with open(args.fixture, "w") as f:
            f.write(f"# CasADi {ca.__version__} IDAS, rtol 1e-11, atol 1e-13, algebraic variables out of the error test: driver-arm rig --swa 30 (defaults), written by bench/peers/rig.py\n")
            f.write("t,theta,m_driver\n")
            for k in range(0, 20001, 500):
                f.write(f"{k * DT!r},{float(tight[0][k])!r},{float(tight[1][k])!r}\n")


if __name__ == "__main__":
    main()
