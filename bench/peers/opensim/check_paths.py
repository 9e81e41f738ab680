"""OpenSim's muscle lengths and moment arms at many postures, as a fixture for the
generated kernels (tests/tests/opensim_peer.rs), with OpenSim's time per posture.

The postures: those of the peer input (the driver arm's thesis sweep, the hinge's
theta grid), then, for each of them, RANDOM postures q + U(-1, 1) rad per
coordinate (numpy's default_rng(SEED), drawn in order). At each: every muscle's
`getLength(state)` and `computeMomentArm(state, coordinate)` for every
coordinate, with the state at the posture (all coordinates set, none locked or
projected, speeds zero).

The sign: OpenSim's moment arm is checked against central differences of its
own lengths at every input posture (h = 1e-6 rad); the fixture records the
convention found and the largest |r - (-dl/dq)|.

The timing (wall clock, time.perf_counter, single thread; not part of the
comparison and not deterministic, so kept under the one key `timing`): at each
input posture, REPS repetitions of (a) all muscles x coordinates
computeMomentArm calls, (b) one length evaluation: setting q (which invalidates
the Position stage), realizing Position, and reading every muscle's length.
The per-posture time is the mean over the repetitions; the fixture gives the
median and the range over the postures.

    python check_paths.py TOPOLOGY.toml INPUT.json OUT.json [--random 2] [--seed 13] [--reps 10]
"""

from __future__ import annotations

import argparse
import platform
import statistics
import sys
import time

import numpy as np

import build_model as bm


def lengths(muscles, s) -> list[float]:
    return [muscles.get(i).getLength(s) for i in range(muscles.getSize())]


def moment_arms(muscles, coords, s) -> list[list[float]]:
    return [[muscles.get(i).computeMomentArm(s, c) for c in coords] for i in range(muscles.getSize())]


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("topology")
    ap.add_argument("input")
    ap.add_argument("out")
    ap.add_argument("--random", type=int, default=2, help="random postures around each input posture")
    ap.add_argument("--seed", type=int, default=13)
    ap.add_argument("--reps", type=int, default=10, help="repetitions of each timed evaluation (0: no timing)")
    ap.add_argument("--topology-label", default=None, help="the topology's path as recorded in the fixture")
    args = ap.parse_args(argv[1:])
    try:
        model, data = bm.load(args.topology, args.input)
    except bm.TopologyError as e:
        print(f"check_paths.py: {e}", file=sys.stderr)
        return 1
    if not model.muscles:
        print(f"check_paths.py: {args.topology} has no [[muscles]]", file=sys.stderr)
        return 1

    m = bm.build(model)
    s = m.initSystem()
    muscles = m.getMuscles()
    names = [muscles.get(i).getName() for i in range(muscles.getSize())]
    assert names == [mu.name for mu in model.muscles], names
    cs = m.getCoordinateSet()
    coords = [cs.get(c) for c in model.coordinates]
    nq = len(coords)

    base = [np.array(p["q"], dtype=float) for p in data["postures"]]
    labels = [{k: p[k] for k in ("setting_deg", "swa_deg", "theta_deg", "grid_deg") if k in p} for p in data["postures"]]
    rng = np.random.default_rng(args.seed)
    postures = [("input", lab, q) for lab, q in zip(labels, base)]
    for lab, q in zip(labels, base):
        for _ in range(args.random):
            postures.append(("random", lab, q + rng.uniform(-1.0, 1.0, nq)))

    rows = []
    frames_diff = 0.0
    for kind, lab, q in postures:
        bm.set_posture(m, s, model, q)
        m.realizePosition(s)
        # The model is the topology's: every path point where model-gen's frames put it.
        for i, want in enumerate(bm.path_points_in_world(model, q)):
            pts = muscles.get(i).getGeometryPath().getPathPointSet()
            for k, w in enumerate(want):
                x = pts.get(k).getLocationInGround(s)
                frames_diff = max(frames_diff, max(abs(x.get(j) - w[j]) for j in range(3)))
        rows.append({"kind": kind, "near": lab, "q": [float(v) for v in q], "lengths": lengths(muscles, s), "moment_arms": moment_arms(muscles, coords, s)})

    # The sign of OpenSim's moment arm: central differences of its lengths.
    h = 1e-6
    worst_minus, worst_plus, scale = 0.0, 0.0, 0.0
    for row in rows[: len(base)]:
        q = np.array(row["q"])
        for j in range(nq):
            e = np.zeros(nq)
            e[j] = h
            bm.set_posture(m, s, model, q + e)
            m.realizePosition(s)
            lp = lengths(muscles, s)
            bm.set_posture(m, s, model, q - e)
            m.realizePosition(s)
            lm = lengths(muscles, s)
            for i in range(len(names)):
                dl = (lp[i] - lm[i]) / (2 * h)
                r = row["moment_arms"][i][j]
                worst_minus = max(worst_minus, abs(r + dl))
                worst_plus = max(worst_plus, abs(r - dl))
                scale = max(scale, abs(r))
    if worst_minus < 1e-6 * max(scale, 1e-3) <= worst_plus:
        convention = "r = -dl/dq, the generated kernels' convention (positive: the tension drives the coordinate positive)"
    elif worst_plus < 1e-6 * max(scale, 1e-3) <= worst_minus:
        convention = "r = +dl/dq, the opposite of the generated kernels' convention"
    else:
        print(f"check_paths.py: OpenSim's moment arms are neither -dl/dq nor dl/dq (max |r + dl/dq| {worst_minus}, |r - dl/dq| {worst_plus})", file=sys.stderr)
        return 1

    fixture = {
        "model": model.name,
        "topology": args.topology_label or args.topology,
        "generated_by": "bench/peers/opensim/check_paths.py (bench/peers/opensim/generate.sh)",
        "opensim_version": bm.opensim_version(),
        "coordinates": model.coordinates,
        "muscles": names,
        "parameters": data["parameters"],
        "postures_note": f"the {len(base)} postures of the peer input (kind input), then {args.random} random postures q + U(-1, 1) rad per coordinate around each (kind random, numpy default_rng({args.seed}))",
        "seed": args.seed,
        "moment_arm_convention": convention,
        "moment_arm_sign_check": {"h": h, "max_abs_r_plus_dl_dq": worst_minus, "max_abs_r_minus_dl_dq": worst_plus, "postures": len(base)},
        "path_points_check": {
            "note": "the largest |x_OpenSim - x| of any path point at any posture (m), x computed with numpy from the topology's frames as model-gen derives them",
            "max_abs": frames_diff,
        },
        "postures": rows,
    }
    if frames_diff > 1e-12:
        print(f"check_paths.py: OpenSim's path points are up to {frames_diff} m from the topology's", file=sys.stderr)
        return 1
    if args.reps > 0:
        t_arms, t_len = [], []
        for q in base:
            t0 = time.perf_counter()
            for _ in range(args.reps):
                moment_arms(muscles, coords, s)
            t1 = time.perf_counter()
            for _ in range(args.reps):
                bm.set_posture(m, s, model, q)
                m.realizePosition(s)
                lengths(muscles, s)
            t2 = time.perf_counter()
            t_arms.append((t1 - t0) / args.reps)
            t_len.append((t2 - t1) / args.reps)
        us = lambda v: round(v * 1e6, 1)  # noqa: E731
        fixture["timing"] = {
            "note": "wall clock per posture, time.perf_counter, mean of `reps` repetitions at each input posture; median and range over the postures; microseconds",
            "cpu": bm.cpu_model(),
            "python": platform.python_version(),
            "reps": args.reps,
            "postures": len(base),
            "moment_arms_all_us": {"median": us(statistics.median(t_arms)), "min": us(min(t_arms)), "max": us(max(t_arms)), "calls": len(names) * nq},
            "lengths_all_us": {"median": us(statistics.median(t_len)), "min": us(min(t_len)), "max": us(max(t_len)), "includes": "set q, realize Position, getLength of every muscle"},
        }
    bm.write_json(args.out, fixture, "postures")
    print(f"{args.out}: {len(rows)} postures, {len(names)} muscles; {convention.split(',')[0]}", file=sys.stderr)
    if "timing" in fixture:
        t = fixture["timing"]
        print(f"  OpenSim per posture: moment arms ({len(names)} x {nq} calls) {t['moment_arms_all_us']['median']} us, lengths {t['lengths_all_us']['median']} us (medians)", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
