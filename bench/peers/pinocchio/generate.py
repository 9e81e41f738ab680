"""Pinocchio's answers on the robots of example-robot-data, for model-gen's tests.

For each URDF under example-robot-data's `robots` folder:

- skipped, with the reason in `index.json`, if Pinocchio cannot load it or
  if it has no joint;
- a URDF with mimic joints is skipped as it is (model-gen refuses them: a
  mimic joint is not an independent coordinate, and Pinocchio 4.1's
  `buildModelFromUrdf` would treat it as one), and taken with its mimic
  joints made fixed (`<robot>__no_mimic`: the Panda without its second
  finger's mimic, …);
- otherwise a copy of the URDF as `urdf/<robot>.urdf` and `<robot>.json` with, per seeded state (q, q̇, q̈):
  - `frames`: every link (Pinocchio's BODY frames) placed in the world,
    `translation` [3] and `rotation` [3×3 rows];
  - `jacobians`: the frame Jacobian of every leaf link (a link no joint
    hangs from), `world` (pin.WORLD: the spatial velocity of the world-fixed
    frame coinciding with the world origin, linear first) and `local`
    (pin.LOCAL: in the link's own frame), 6 rows;
  - `mass_matrix` (crba, made symmetric), `inverse_dynamics` (rnea),
    `gravity` (the generalised gravity, rnea at q̇ = q̈ = 0) and
    `forward_dynamics` (aba with τ = the state's `tau`).

Coordinates are by joint name (`coordinates`, in Pinocchio's order), one per
joint: the angle of a revolute or continuous joint (a continuous joint's q
in Pinocchio is (cos θ, sin θ); it is converted here), the displacement of a
prismatic one. Gravity is Pinocchio's default, (0, 0, −9.81). Numbers are
written with 17 significant digits, so they read back to the same double.
"""

import argparse
import glob
import tempfile
from xml.etree import ElementTree
import json
import math
import os
import shutil
import sys

import numpy as np
import pinocchio as pin

STATES = 2
SEED = 20261217


def robots_folder():
    for p in sys.path:
        c = os.path.join(p, "cmeel.prefix", "share", "example-robot-data", "robots")
        if os.path.isdir(c):
            return c
    sys.exit("example-robot-data's robots folder is not on sys.path")


def without_mimic(path, out):
    """The URDF at `path` with every mimic joint made fixed (at its zero),
    written to `out`: the robot model-gen can take, beside the original it
    refuses. Returns the mimic joints' names."""
    tree = ElementTree.parse(path)
    fixed = []
    for joint in tree.getroot().iter("joint"):
        mimic = joint.find("mimic")
        if mimic is None:
            continue
        joint.remove(mimic)
        for tag in ("axis", "limit", "dynamics", "safety_controller", "calibration"):
            for e in joint.findall(tag):
                joint.remove(e)
        joint.set("type", "fixed")
        fixed.append(joint.get("name"))
    tree.write(out, encoding="unicode")
    return fixed


def number(x):
    return float("%.17g" % x)


def rows(m):
    return [[number(v) for v in row] for row in np.asarray(m)]


def vec(v):
    return [number(x) for x in np.asarray(v).ravel()]


def coordinates(model):
    """(joint name, kind, q index, v index) of each joint with a coordinate."""
    out = []
    for j in range(1, model.njoints):
        joint = model.joints[j]
        if joint.nv == 0:
            continue
        kind = joint.shortname()
        out.append((model.names[j], kind, joint.idx_q, joint.idx_v))
    return out


def pin_q(model, coords, angles):
    q = pin.neutral(model)
    for (name, kind, iq, iv), a in zip(coords, angles):
        if kind.startswith("JointModelRUB"):
            q[iq], q[iq + 1] = math.cos(a), math.sin(a)
        else:
            q[iq] = a
    return q


def leaves(model):
    """The BODY frames no joint hangs from (the chains' tips)."""
    parents = {model.parents[j] for j in range(1, model.njoints)}
    bodies = [f for f in range(model.nframes) if model.frames[f].type == pin.FrameType.BODY]
    leaf = []
    for f in bodies:
        joint = model.frames[f].parentJoint
        # A body is a leaf if its joint has no child joint and no other body on the same joint lies further out.
        if joint not in parents:
            leaf.append(f)
    return leaf


def state(model, coords, rng):
    angles = []
    for name, kind, iq, iv in coords:
        j = model.getJointId(name)
        lo, hi = model.lowerPositionLimit[model.joints[j].idx_q], model.upperPositionLimit[model.joints[j].idx_q]
        if kind.startswith("JointModelRUB") or not (np.isfinite(lo) and np.isfinite(hi)) or hi <= lo or hi - lo > 2 * math.pi:
            lo, hi = -math.pi, math.pi
        angles.append(rng.uniform(lo, hi))
    nv = model.nv
    return angles, rng.standard_normal(nv), rng.standard_normal(nv), rng.standard_normal(nv)


def one_robot(path, rng):
    model = pin.buildModelFromUrdf(path)
    data = model.createData()
    coords = coordinates(model)
    if not coords:
        return None, "no joint with a coordinate"
    order = [iv for (_, _, _, iv) in coords]
    states = []
    for _ in range(STATES):
        angles, v, a, tau = state(model, coords, rng)
        q = pin_q(model, coords, angles)
        pin.forwardKinematics(model, data, q, v)
        pin.updateFramePlacements(model, data)
        pin.computeJointJacobians(model, data, q)
        frames = {}
        for f in range(model.nframes):
            fr = model.frames[f]
            if fr.type != pin.FrameType.BODY:
                continue
            m = data.oMf[f]
            frames[fr.name] = {"translation": vec(m.translation), "rotation": rows(m.rotation)}
        jac = {}
        for f in leaves(model):
            name = model.frames[f].name
            jw = pin.getFrameJacobian(model, data, f, pin.WORLD)[:, order]
            jl = pin.getFrameJacobian(model, data, f, pin.LOCAL)[:, order]
            jac[name] = {"world": rows(jw), "local": rows(jl)}
        mass = pin.crba(model, data, q)
        mass = np.triu(mass) + np.triu(mass, 1).T
        rnea = pin.rnea(model, data, q, v, a)
        grav = pin.computeGeneralizedGravity(model, data, q)
        aba = pin.aba(model, data, q, v, tau)
        states.append({
            "q": [number(x) for x in angles],
            "qdot": vec(v[order]),
            "qddot": vec(a[order]),
            "tau": vec(tau[order]),
            "frames": frames,
            "jacobians": jac,
            "mass_matrix": rows(mass[np.ix_(order, order)]),
            "inverse_dynamics": vec(rnea[order]),
            "gravity": vec(grav[order]),
            # A robot with massless moving links has a singular mass matrix, and
            # aba gives NaN: null then, with the reason beside it.
            **({"forward_dynamics": vec(aba[order])} if np.all(np.isfinite(aba)) else {
                "forward_dynamics": None,
                "forward_dynamics_note": "aba is not finite: the mass matrix is singular (massless moving links)",
            }),
        })
    return {
        "pinocchio": pin.__version__,
        "coordinates": [name for (name, _, _, _) in coords],
        "joint_kinds": [kind for (_, kind, _, _) in coords],
        "gravity": vec(model.gravity.linear),
        "states": states,
    }, None


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", required=True)
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    base = robots_folder()
    rng = np.random.default_rng(SEED)
    index = {"pinocchio": pin.__version__, "robots_folder": "example-robot-data 6.0.0: share/example-robot-data/robots", "passed": [], "skipped": []}
    scratch = tempfile.mkdtemp()
    for path in sorted(glob.glob(os.path.join(base, "**", "*.urdf"), recursive=True)):
        rel = os.path.relpath(path, base)
        stem = os.path.dirname(rel).split(os.sep)[0] + "__" + os.path.splitext(os.path.basename(rel))[0]
        text = open(path, encoding="utf-8", errors="replace").read()
        variants = [(path, stem, None)]
        if "<mimic" in text:
            index["skipped"].append({"urdf": rel, "why": "mimic joints (model-gen refuses them); the fixture __no_mimic has them fixed"})
            derived = os.path.join(scratch, stem + "__no_mimic.urdf")
            fixed = without_mimic(path, derived)
            variants = [(derived, stem + "__no_mimic", fixed)]
        for source, name, fixed in variants:
            try:
                result, why = one_robot(source, rng)
            except Exception as e:  # Pinocchio refused the file
                result, why = None, "Pinocchio cannot load it: " + str(e).splitlines()[0].replace(source, rel)
            if why is not None:
                index["skipped"].append({"urdf": rel, "why": why})
                continue
            # The URDF itself, for the Rust tests (which read no Python package).
            os.makedirs(os.path.join(args.out, "urdf"), exist_ok=True)
            shutil.copyfile(source, os.path.join(args.out, "urdf", name + ".urdf"))
            extra = {"mimic_joints_fixed": fixed} if fixed else {}
            with open(os.path.join(args.out, name + ".json"), "w") as f:
                json.dump({"urdf": rel, **extra, **result}, f, separators=(",", ":"))
                f.write("\n")
            index["passed"].append({"urdf": rel, "fixture": name + ".json", "coordinates": len(result["coordinates"]), **extra})
    shutil.rmtree(scratch)
    with open(os.path.join(args.out, "index.json"), "w") as f:
        json.dump(index, f, indent=1)
        f.write("\n")


if __name__ == "__main__":
    main()
