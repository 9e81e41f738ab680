"""OpenSim's StaticOptimization on the joint torques of the peer input, as a fixture
for a static optimiser (tests/fixtures/opensim/<model>_static_opt.json).

At each posture of the peer input (q and the Rust statics' tau), the model of
build_model.py gets the loads the Rust statics have: gravity at the bodies' CoMs
(the topology's masses) and, as PrescribedForces, the forces on named points
(the driver arm's wheel forces on the hands; world frame, at the point fixed in
its body). The coordinates the input lists as `locked` (the driver arm's shoulder
abductions alpha1, alpha4) are locked at the posture's values, so OpenSim's
static optimisation leaves them out as the Rust model does. No reserve actuators.

1. Inverse dynamics (InverseDynamicsSolver, the muscles switched off, udot = 0,
   constraints ignored) gives OpenSim's tau for every coordinate: the generalised
   forces the muscles must supply; compared with the Rust tau.
2. StaticOptimization (the analysis itself, on a states storage of the posture held
   constant over 11 samples, so that its spline derivatives, the target
   accelerations, are zero): activation exponent 2, bounds [0, 1] (the muscles'
   min_control/max_control), use_muscle_physiology true (a muscle's force is
   a * calcInextensibleTendonActiveFiberForce(s, 1), which for the
   DeGrooteFregly2016Muscle of OpenSim 4.6 is the active force along the fibre,
   F_max f_L(l_M) f_V(0), without the cos(alpha) of the base Muscle's version
   (opensim-core issue 4390; checked here at every posture and recorded);
   OpenSim's SO does not add the passive fibre force), the model's force set,
   convergence_criterion CONV (IPOPT's tol) and max_iterations 1000; then the same
   analysis at OpenSim's default criterion 1e-4 (each posture's
   `default_criterion`). Its constraints are the free coordinates' accelerations,
   so the torques it matches are those of the free coordinates.
3. The check: tau_achieved = sum_i F_i r_i (the forces SO reports, OpenSim's moment
   arms) against the Rust tau, for the free coordinates; a posture where the
   optimiser reports a failure (its log says OPTIMIZATION FAILED) is `converged:
   false` with the log.

Timing (under `timing`, not deterministic): the analysis's per-frame time is the
median of REPS calls of its step() at each posture (record(): the IPOPT problem from
a zero initial guess, as at every frame of an AnalyzeTool run), at both criteria,
and the one-time begin() (model copy, initSystem, first frame) separately.

    python static_opt.py TOPOLOGY.toml INPUT.json OUT.json [--conv 1e-10] [--reps 5]
"""

from __future__ import annotations

import argparse
import math
import platform
import statistics
import sys
import time

import build_model as bm

FAILED = "OPTIMIZATION FAILED"
# StaticOptimization's default convergence_criterion in OpenSim 4.6.
DEFAULT_CONV = 1e-4


def state_storage(osim, m, s, samples: int = 11):
    """The state s held constant at t = 0, 1, ..., samples - 1."""
    arr = m.getStateVariableNames()
    names = [arr.get(i) for i in range(arr.getSize())]
    labels = osim.ArrayStr()
    labels.append("time")
    for n in names:
        labels.append(n)
    store = osim.Storage()
    store.setColumnLabels(labels)
    values = [m.getStateVariableValue(s, n) for n in names]
    for k in range(samples):
        row = osim.Vector(len(names), 0.0)
        for j, v in enumerate(values):
            row.set(j, v)
        store.append(float(k), row)
    return store, (samples - 1) / 2


def last_row(storage) -> tuple[list[str], list[float]]:
    labels = storage.getColumnLabels()
    names = [labels.get(i) for i in range(1, labels.getSize())]
    data = storage.getLastStateVector().getData()
    return names, [data.get(i) for i in range(data.getSize())]


def finite(v, path: str, found: list[str]):
    """v with every non-finite number replaced by None (JSON null), their keys listed in found."""
    if isinstance(v, list):
        return [finite(x, path, found) for x in v]
    if isinstance(v, dict):
        return {key: finite(x, f"{path}.{key}", found) for key, x in v.items()}
    if isinstance(v, float) and not math.isfinite(v):
        if path not in found:
            found.append(path)
        return None
    return v


def optimise(osim, so, s, names: list[str], reps: int, k: int):
    """One frame of the analysis at s: (activations, tendon forces, its log, the time of
    begin(), the median time of `reps` further step()s or None)."""
    sink = osim.StringLogSink()
    osim.Logger.addSink(sink)
    t0 = time.perf_counter()
    so.begin(s)
    t_begin = time.perf_counter() - t0
    log = sink.getString()
    osim.Logger.removeSink(sink)
    act_names, activations = last_row(so.getActivationStorage())
    force_names, forces = last_row(so.getForceStorage())
    if act_names != names:
        raise RuntimeError(f"the activations' columns {act_names} are not the muscles {names}")
    force = dict(zip(force_names, forces))
    tension = [force[n] for n in names]
    t_step = None
    if reps > 0:
        times = []
        sink = osim.StringLogSink()
        osim.Logger.addSink(sink)
        for rep in range(reps):
            t0 = time.perf_counter()
            so.step(s, rep + 1)
            times.append(time.perf_counter() - t0)
            again = last_row(so.getActivationStorage())[1]
            if again != activations:
                raise RuntimeError(f"posture {k}: a repeated frame gave other activations: {again} vs {activations}")
        osim.Logger.removeSink(sink)
        t_step = statistics.median(times)
    return activations, tension, log, t_begin, t_step


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("topology")
    ap.add_argument("input")
    ap.add_argument("out")
    ap.add_argument("--conv", type=float, default=1e-10, help="StaticOptimization's convergence_criterion")
    ap.add_argument("--reps", type=int, default=5, help="timed repetitions of the analysis step (0: no timing)")
    ap.add_argument("--topology-label", default=None)
    args = ap.parse_args(argv[1:])
    try:
        model, data = bm.load(args.topology, args.input)
    except bm.TopologyError as e:
        print(f"static_opt.py: {e}", file=sys.stderr)
        return 1
    if not model.muscles:
        print(f"static_opt.py: {args.topology} has no [[muscles]]", file=sys.stderr)
        return 1
    if not all(mu.has_hill for mu in model.muscles):
        print(f"static_opt.py: the muscles of {args.topology} give no Hill parameters", file=sys.stderr)
        return 1
    osim = bm.opensim()
    locked_names = list(data.get("locked", []))
    free = [c for c in model.coordinates if c not in locked_names]
    names = [mu.name for mu in model.muscles]

    # The muscles and moment arms at each posture: an unlocked model without loads.
    paths = bm.build(model)
    ps = paths.initSystem()
    pmus = paths.getMuscles()
    pcoords = [paths.getCoordinateSet().get(c) for c in model.coordinates]

    rows, step_times, begin_times, id_diff, failed, failed_default = [], [], [], 0.0, [], []
    default_step_times = []
    along_fibre, along_tendon = 0.0, 0.0
    for k, p in enumerate(data["postures"]):
        q = dict(zip(model.coordinates, p["q"], strict=True))
        m = bm.build(model, locked={c: q[c] for c in locked_names})
        bm.add_point_forces(m, model, p.get("point_forces", {}))
        analyses = []
        for name, conv in (("static_optimization", args.conv), ("static_optimization_default", DEFAULT_CONV)):
            so = osim.StaticOptimization(m)
            so.setName(name)
            so.setActivationExponent(2.0)
            so.setUseModelForceSet(True)
            so.setUseMusclePhysiology(True)
            so.setConvergenceCriterion(conv)
            so.setMaxIterations(1000)
            m.addAnalysis(so)
            analyses.append(so)
        s = m.initSystem()
        cs = m.getCoordinateSet()
        for c in free:
            cs.get(c).setValue(s, q[c], False)
        for c in locked_names:
            if cs.get(c).getValue(s) != q[c] or not cs.get(c).getLocked(s):
                raise RuntimeError(f"posture {k}: {c} is not locked at {q[c]}")
        m.realizeVelocity(s)

        # 1. Inverse dynamics with the muscles off.
        mus = m.getMuscles()
        for i in range(mus.getSize()):
            mus.get(i).setAppliesForce(s, False)
        u = bm.speed_indices(m, s, model)
        m.realizeVelocity(s)
        residual = osim.InverseDynamicsSolver(m).solve(s, osim.Vector(s.getNU(), 0.0))
        tau_id = [residual.get(i) for i in u]
        for i in range(mus.getSize()):
            mus.get(i).setAppliesForce(s, True)
        m.realizeVelocity(s)
        id_diff = max(id_diff, max(abs(a - b) for a, b in zip(tau_id, p["tau"], strict=True)))

        # 2. Static optimisation, its log captured: at the criterion asked for, then at OpenSim's default.
        store, t = state_storage(osim, m, s)
        s.setTime(t)
        runs = []
        for so in analyses:
            so.setStatesStore(store)
            runs.append(optimise(osim, so, s, names, args.reps, k))
        (activations, tension, log, t_begin, t_step), default = runs[0], runs[1]
        begin_times.append(t_begin)
        if t_step is not None:
            step_times.append(t_step)
            default_step_times.append(default[4])

        # 3. The torques the activations achieve, and the muscle state SO used.
        bm.set_posture(paths, ps, model, p["q"])
        paths.realizeVelocity(ps)
        arms = [[pmus.get(i).computeMomentArm(ps, c) for c in pcoords] for i in range(pmus.getSize())]
        achieved = [sum(tension[i] * arms[i][j] for i in range(len(names))) for j in range(len(pcoords))]
        paths.realizeDynamics(ps)
        dg = [osim.DeGrooteFregly2016Muscle.safeDownCast(pmus.get(i)) for i in range(pmus.getSize())]
        f_max = [mu.max_isometric_force for mu in model.muscles]
        for i, d in enumerate(dg):
            f_act, f_l, cos_a = d.calcInextensibleTendonActiveFiberForce(ps, 1.0), d.getActiveForceLengthMultiplier(ps), d.getCosPennationAngle(ps)
            if math.isfinite(f_act):
                along_fibre = max(along_fibre, abs(f_act - f_max[i] * f_l) / f_max[i])
                along_tendon = max(along_tendon, abs(f_act - f_max[i] * f_l * cos_a) / f_max[i])
        converged = FAILED not in log
        residual_free = max(abs(achieved[j] - p["tau"][j]) for j, c in enumerate(model.coordinates) if c in free)
        d_act, d_tension, d_log = default[0], default[1], default[2]
        d_achieved = [sum(d_tension[i] * arms[i][j] for i in range(len(names))) for j in range(len(pcoords))]
        d_converged = FAILED not in d_log
        label = {key: p[key] for key in ("setting_deg", "swa_deg", "theta_deg", "grid_deg") if key in p}
        row = {
            "posture": label,
            "q": p["q"],
            "tau": p["tau"],
            "tau_opensim_id": tau_id,
            "activations": activations,
            "tendon_forces": tension,
            "tau_achieved": achieved,
            "max_abs_tau_error_free": residual_free,
            "converged": converged,
            "active_force_at_full_activation": [d.calcInextensibleTendonActiveFiberForce(ps, 1.0) for d in dg],
            "fiber_length": [d.getFiberLength(ps) for d in dg],
            "normalized_fiber_length": [d.getNormalizedFiberLength(ps) for d in dg],
            "pennation_angle": [d.getPennationAngle(ps) for d in dg],
            "active_force_length_multiplier": [d.getActiveForceLengthMultiplier(ps) for d in dg],
            "passive_force_multiplier": [d.getPassiveForceMultiplier(ps) for d in dg],
            "force_velocity_multiplier": [d.getForceVelocityMultiplier(ps) for d in dg],
            "moment_arms": arms,
            "default_criterion": {
                "activations": d_act,
                "tendon_forces": d_tension,
                "max_abs_tau_error_free": max(abs(d_achieved[j] - p["tau"][j]) for j, c in enumerate(model.coordinates) if c in free),
                "converged": d_converged,
            },
        }
        nonfinite: list[str] = []
        row = {key: finite(v, key, nonfinite) for key, v in row.items()}
        if nonfinite:
            row["non_finite"] = nonfinite
        if not converged:
            row["log"] = [line for line in log.splitlines() if line.strip()]
            failed.append(label)
        if not d_converged:
            row["default_criterion"]["log"] = [line for line in d_log.splitlines() if line.strip()]
            failed_default.append(label)
        rows.append(row)
        status = lambda ok: "converged" if ok else "FAILED"  # noqa: E731
        d_residual = row["default_criterion"]["max_abs_tau_error_free"]
        print(
            f"  {k + 1}/{len(data['postures'])} {label}: {status(converged)}, max |tau_achieved - tau| {residual_free:.3g}; "
            f"at the default criterion {status(d_converged)}, {d_residual if d_residual is None else format(d_residual, '.3g')}",
            file=sys.stderr,
        )

    fixture = {
        "model": model.name,
        "topology": args.topology_label or args.topology,
        "generated_by": "bench/peers/opensim/static_opt.py (bench/peers/opensim/generate.sh)",
        "opensim_version": bm.opensim_version(),
        "coordinates": model.coordinates,
        "locked": locked_names,
        "free_coordinates": free,
        "muscles": names,
        "parameters": data["parameters"],
        "loads": data.get("loads", ""),
        "settings": {
            "analysis": "StaticOptimization on a constant states storage (target accelerations zero)",
            "activation_exponent": 2.0,
            "bounds": [0.0, 1.0],
            "use_muscle_physiology": True,
            "use_model_force_set": True,
            "convergence_criterion": args.conv,
            "default_criterion": f"each posture's default_criterion: the same analysis at OpenSim's default convergence_criterion {DEFAULT_CONV}",
            "max_iterations": 1000,
            "reserve_actuators": "none",
            "muscle": "DeGrooteFregly2016Muscle, ignore_tendon_compliance, ignore_activation_dynamics, fiber_damping 0, passive_fiber_strain_at_one_norm_force 0.6, max_contraction_velocity 10, active_force_width_scale 1",
            "muscle_force": "tendon_forces = activation * active_force_at_full_activation, which OpenSim 4.6's DeGrooteFregly2016Muscle computes as F_max f_L f_V(0) along the fibre, without cos(alpha) (see active_force_check; opensim-core issue 4390); no passive fibre force in OpenSim's SO",
        },
        "active_force_check": {
            "note": "the largest |active_force_at_full_activation - F_max f_L| / F_max and |... - F_max f_L cos(alpha)| / F_max over the postures (f_L: getActiveForceLengthMultiplier, alpha: getPennationAngle)",
            "max_rel_vs_f_max_f_l": along_fibre,
            "max_rel_vs_f_max_f_l_cos_alpha": along_tendon,
        },
        "max_abs_tau_id_minus_tau": id_diff,
        "null": "a number OpenSim gave as NaN (listed per posture in non_finite), e.g. the pennation angle of a fibre of length zero",
        "failed": failed,
        "failed_default_criterion": failed_default,
        "postures": rows,
    }
    if args.reps > 0:
        ms = lambda v: round(v * 1e3, 2)  # noqa: E731
        fixture["timing"] = {
            "note": "wall clock per posture, time.perf_counter; frame: median of `reps` StaticOptimization.step() calls (one IPOPT solve from a zero guess); begin: the analysis's one-time setup and first frame; median and range over the postures; milliseconds",
            "cpu": bm.cpu_model(),
            "python": platform.python_version(),
            "reps": args.reps,
            "frame_ms": {"median": ms(statistics.median(step_times)), "min": ms(min(step_times)), "max": ms(max(step_times))},
            "frame_ms_default_criterion": {"median": ms(statistics.median(default_step_times)), "min": ms(min(default_step_times)), "max": ms(max(default_step_times))},
            "begin_ms": {"median": ms(statistics.median(begin_times)), "min": ms(min(begin_times)), "max": ms(max(begin_times))},
        }
    bm.write_json(args.out, fixture, "postures")
    print(f"{args.out}: {len(rows)} postures, {len(failed)} failed ({len(failed_default)} at the default criterion); max |tau_ID - tau| {id_diff:.3g}", file=sys.stderr)
    if "timing" in fixture:
        t = fixture["timing"]
        print(f"  OpenSim static optimisation per frame: {t['frame_ms']['median']} ms at criterion {args.conv}, {t['frame_ms_default_criterion']['median']} ms at {DEFAULT_CONV} (medians)", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
