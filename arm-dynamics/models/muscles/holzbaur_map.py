#!/usr/bin/env python3
"""Maps the muscles of Holzbaur et al. (2005) onto the driver arm's segments.

Source model: Holzbaur KRS, Murray WM, Delp SL (2005), "A model of the upper
extremity for simulating musculoskeletal surgery and analyzing neuromuscular
control", Ann. Biomed. Eng. 33(6):829-840, as its OpenSim file
`Stanford_VA_Upper_Limb_original.osim` (BSD 3-Clause, Stanford University and
VA Palo Alto Health Care System), mirrored at
https://github.com/mitkof6/OpenSimDatabase, commit
091168791bf007adb792c0c62488b57fff91de1a, folder
upper_limb/complex/Stanford_VA_upper_limb/.

    python3 holzbaur_map.py Stanford_VA_Upper_Limb_original.osim > driver_arm_muscles.toml.in

needs `opensim` (pip install opensim==4.6) and writes the `[[muscles]]` tables
of both arms (the left arm mirrored) and, with --compare FILE, the moment-arm
comparison of docs/muscles.md. See docs/muscles.md for the mapping.
"""
import argparse
import json
import math
import sys

import numpy as np
import opensim as osim

# The muscles kept, per arm: the four whose EMG the thesis measured (table B-1:
# biceps brachii, flexor carpi radialis, deltoideus anterior and posterior) and
# the agonists and antagonists of shoulder flexion, humeral rotation and elbow
# flexion; DELT2 and SUPSP act on the (locked) abduction.
MUSCLES = [
    ("DELT1", "deltoid, anterior (clavicular) part", "delt_ant"),
    ("DELT2", "deltoid, middle (acromial) part", "delt_mid"),
    ("DELT3", "deltoid, posterior (scapular) part", "delt_post"),
    ("SUPSP", "supraspinatus", "supsp"),
    ("INFSP", "infraspinatus", "infsp"),
    ("SUBSC", "subscapularis", "subsc"),
    ("TMIN", "teres minor", "tmin"),
    ("TMAJ", "teres major", "tmaj"),
    ("PECM1", "pectoralis major, clavicular part", "pecm_clav"),
    ("LAT2", "latissimus dorsi, middle (thoracic) part", "lat"),
    ("CORB", "coracobrachialis", "corb"),
    ("TRIlong", "triceps brachii, long head", "tri_long"),
    ("TRIlat", "triceps brachii, lateral head", "tri_lat"),
    ("TRImed", "triceps brachii, medial head", "tri_med"),
    ("BIClong", "biceps brachii, long head", "bic_long"),
    ("BICshort", "biceps brachii, short head", "bic_short"),
    ("BRA", "brachialis", "bra"),
    ("BRD", "brachioradialis", "brd"),
    ("FCR", "flexor carpi radialis", "fcr"),
]

# Which segment of the driver arm carries a point of a Holzbaur body: the
# shoulder girdle (thorax, clavicle, scapula: the thesis's body 1, fixed), the
# humerus (turned by humeral rotation gamma, which the thesis writes at the
# elbow: the forearm's frame after gamma), the forearm and hand (welded wrist).
GIRDLE = {"thorax", "clavicle", "clavphant", "scapula", "scapphant"}
HUMERUS = {"humphant", "humphant1", "humerus"}
FOREARM = {"ulna", "radius", "lunate", "scaphoid", "pisiform", "triquetrum", "capitate", "trapezium", "trapezoid", "hamate",
           "secondmc", "thirdmc", "fourthmc", "fifthmc", "3proxph"}


def segment(frame):
    """The driver-arm segment of a Holzbaur frame, through moving-point bodies to their base."""
    name = frame.findBaseFrame().getName()
    for seg, names in (("girdle", GIRDLE), ("humerus", HUMERUS), ("forearm", FOREARM)):
        if name in names:
            return seg
    raise SystemExit(f"no segment for Holzbaur body {name}")


def base_of(model, body_name):
    """A moving-point body (bicpt, PEC1pt2, …) is carried by its joint's parent."""
    if body_name in GIRDLE | HUMERUS | FOREARM:
        return body_name
    for i in range(model.getJointSet().getSize()):
        j = model.getJointSet().get(i)
        if j.getChildFrame().findBaseFrame().getName() == body_name:
            parent = j.getParentFrame().findBaseFrame().getName()
            if parent in GIRDLE | HUMERUS | FOREARM or parent == "ground":
                return parent
            return base_of(model, parent)
    return body_name


def vec(v):
    return np.array([v.get(0), v.get(1), v.get(2)])


class Holzbaur:
    def __init__(self, path):
        self.model = osim.Model(path)
        self.state = self.model.initSystem()

    def pose(self, **deg):
        """Shoulder coordinates 0, elbow 90 deg, forearm neutral (pro_sup 0), unless given."""
        q = {"elv_angle": 0.0, "shoulder_elv": 0.0, "shoulder_rot": 0.0, "elbow_flexion": 90.0, "pro_sup": 0.0}
        q.update(deg)
        cs = self.model.getCoordinateSet()
        for k, v in q.items():
            cs.get(k).setValue(self.state, math.radians(v), False)
        self.model.assemble(self.state)
        self.model.realizeVelocity(self.state)

    def ground(self, body, p=(0.0, 0.0, 0.0)):
        b = self.model.getBodySet().get(body)
        return vec(b.findStationLocationInGround(self.state, osim.Vec3(*p)))

    def path(self, name):
        """The muscle's current path (with its wrap points) in ground, each with its segment."""
        mu = self.model.getMuscles().get(name)
        gp = mu.getGeometryPath()
        out = []
        current = gp.getCurrentPath(self.state)
        for k in range(current.getSize()):
            pt = current.get(k)
            frame = pt.getParentFrame()
            base = base_of(self.model, frame.findBaseFrame().getName())
            seg = next((s for s, names in (("girdle", GIRDLE), ("humerus", HUMERUS), ("forearm", FOREARM)) if base in names), None)
            if seg is None:
                raise SystemExit(f"{name}: no segment for {base} ({frame.getName()}, point {pt.getName()})")
            loc = vec(pt.getLocation(self.state))
            out.append((seg, vec(frame.findStationLocationInGround(self.state, osim.Vec3(*loc))), pt.getName()))
        return out

    def moment_arm(self, name, coordinate):
        mu = self.model.getMuscles().get(name)
        return mu.computeMomentArm(self.state, self.model.getCoordinateSet().get(coordinate))

    def length(self, name):
        return self.model.getMuscles().get(name).getLength(self.state)


def frames(h):
    """The driver arm's segment frames in Holzbaur's ground at the reference pose.

    Holzbaur's ground: x anterior, y superior, z to the right. The driver arm at
    q = 0 (right arm): x forward, y to the left, z up, the upper arm hanging
    along -z from the shoulder A and the forearm forward along x from the
    elbow B. The upper arm's z axis runs from the elbow centre to the
    glenohumeral centre; the forearm's x axis from the elbow centre to the grip
    point (the middle of the third metacarpal, between its base and head).
    """
    h.pose()
    gh, el = h.ground("humerus"), h.ground("ulna")
    grip = 0.5 * (h.ground("thirdmc") + h.ground("3proxph"))
    ez = (gh - el) / np.linalg.norm(gh - el)
    ex = np.array([1.0, 0.0, 0.0]) - ez[0] * ez
    ex /= np.linalg.norm(ex)
    upper = np.array([ex, np.cross(ez, ex), ez])  # rows: the frame's axes in Holzbaur's ground
    fx = (grip - el) / np.linalg.norm(grip - el)
    fz = ez - (ez @ fx) * fx
    fz /= np.linalg.norm(fz)
    fore = np.array([fx, np.cross(fz, fx), fz])
    return gh, el, grip, upper, fore


# The driver arm's default segment lengths (`driver-arm params`: l2 = l4, l3 = l5),
# for the scale of the fibre and tendon lengths only.
L2, L3 = 0.32922, 0.354


def fmt(c, scale):
    """A coordinate as a formula of the segment's length parameter."""
    if abs(c) < 5e-7:
        return "0"
    return f"{c:.6f}*{scale}"


def normalised(pts, gh, el, upper, fore, l_hum, l_fore):
    """Each point in its driver-arm segment's frame, in units of the segment's length (right arm)."""
    out = []
    for seg, p, _ in pts:
        if seg == "forearm":
            out.append(fore @ (p - el) / l_fore)
        else:
            c = upper @ (p - gh) / l_hum
            if seg == "humerus":
                c = c + np.array([0.0, 0.0, 1.0])
            out.append(c)
    return out


def rot(axis, a):
    c, s = math.cos(a), math.sin(a)
    return {"y": np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]]), "z": np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])}[axis]


def driver_length(points, beta1, gamma, beta2):
    """The right arm's path length at alpha1 = 0 (the thesis's frames: docs/spec.md section 1)."""
    ru = rot("y", beta1)
    b = ru @ np.array([0.0, 0.0, -L2])
    world = []
    for seg, c in points:
        if seg == "girdle":
            world.append(L2 * c)
        elif seg == "humerus":
            world.append(b + ru @ rot("z", gamma) @ (L2 * c))
        else:
            world.append(b + ru @ rot("z", gamma) @ rot("y", beta2) @ (L3 * c))
    return sum(np.linalg.norm(y - x) for x, y in zip(world, world[1:]))


# The three single-joint sweeps over the driver's range of motion (the thesis
# sweep reaches 20-63 deg shoulder flexion, 74-96 deg elbow flexion and -10 to 65 deg
# humeral rotation): (driver coordinate, Holzbaur coordinate, Holzbaur angles, the
# driver's angle of a Holzbaur angle, the sign r_driver = sign * r_holzbaur).
SWEEPS = [
    ("beta1", "shoulder_elv", range(0, 91, 10), lambda a: {"elv_angle": 90.0, "shoulder_elv": a}, -1.0),
    ("beta2", "elbow_flexion", range(40, 131, 10), lambda a: {"elbow_flexion": a}, -1.0),
    ("gamma2", "shoulder_rot", range(-40, 21, 10), lambda a: {"shoulder_rot": a}, 1.0),
]


def compare(h, local):
    """Moment arms of the driver arm's via-point paths against Holzbaur's wrapped ones.

    The driver arm's side is evaluated here with its own kinematics (central
    differences of the length, step 1e-6 rad); Holzbaur's by OpenSim's
    computeMomentArm, which includes its scapulohumeral rhythm (the scapula and
    clavicle follow shoulder_elv) — the driver arm's girdle is fixed.
    Both scaled: the driver's moment arms divided by l2 / l_humerus.
    """
    out = []
    for key, name, points in local:
        row = {"holzbaur": key, "name": name, "sweeps": []}
        for ours, theirs, angles, pose, sign in SWEEPS:
            values = []
            for a in angles:
                h.pose(**pose(float(a)))
                r_h = h.moment_arm(key, theirs)
                q = {"beta1": 0.0, "gamma": 0.0, "beta2": 0.0}
                if ours == "beta1":
                    q["beta1"] = -math.radians(a)
                elif ours == "beta2":
                    q["beta2"] = math.radians(90.0 - a)
                else:
                    q["gamma"] = math.radians(a)
                k = {"beta1": "beta1", "beta2": "beta2", "gamma2": "gamma"}[ours]
                step = 1e-6
                up, down = dict(q), dict(q)
                up[k] += step
                down[k] -= step
                r = -(driver_length(points, up["beta1"], up["gamma"], up["beta2"]) - driver_length(points, down["beta1"], down["gamma"], down["beta2"])) / (2 * step)
                values.append({"angle_deg": a, "holzbaur_m": sign * r_h, "driver_m": r / (L2 / h.l_hum)})
            row["sweeps"].append({"driver": ours, "holzbaur": theirs, "values": values})
        out.append(row)
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("osim")
    ap.add_argument("--compare", help="write the moment-arm comparison JSON here")
    ap.add_argument("--mapping", help="write the mapped points and parameters as JSON here")
    args = ap.parse_args()
    h = Holzbaur(args.osim)
    gh, el, grip, upper, fore = frames(h)
    l_hum = np.linalg.norm(gh - el)
    h.l_hum = l_hum
    l_fore = np.linalg.norm(grip - el)
    # Rows of `upper` and `fore`: the driver's x (forward), y = z × x (to the left,
    # medial for the right arm) and z in Holzbaur's ground; the left arm mirrors y.
    mapping = {"l_humerus": l_hum, "l_forearm": l_fore, "muscles": []}
    local = []
    out = []
    for arm, side in (("r", +1), ("l", -1)):
        up, l_up, fo, l_fo, fore_body, shoulder_y = {
            "r": ("l2", l_hum, "l3", l_fore, "forearm_r", None),
            "l": ("l4", l_hum, "l5", l_fore, "forearm_l", "l1"),
        }[arm]
        gamma = {"r": "gamma2", "l": "gamma3"}[arm]
        for key, what, name in MUSCLES:
            pts = h.path(key)
            mu = h.model.getMuscles().get(key)
            path = []
            world = []  # the driver arm's point at q = 0 (default lengths), right arm
            for seg, p, pname in pts:
                if seg == "forearm":
                    c = fore @ (p - el) / l_fore
                    world.append(np.array([0.0, 0.0, -L2]) + L3 * c)
                    c[1] *= side
                    at = [fmt(c[0], fo), fmt(c[1], fo), fmt(c[2], fo)]
                    path.append(f'{{ body = "{fore_body}", at = [{", ".join(f"{chr(34)}{a}{chr(34)}" if a != "0" else "0" for a in at)}] }}')
                elif seg == "humerus":
                    c = upper @ (p - gh) / l_hum
                    world.append(L2 * c)
                    c[1] *= side
                    c[2] += 1.0  # from the elbow B, one upper-arm length below the shoulder
                    at = [fmt(c[0], up), fmt(c[1], up), fmt(c[2], up)]
                    path.append(f'{{ body = "{fore_body}", after = "{gamma}", at = [{", ".join(f"{chr(34)}{a}{chr(34)}" if a != "0" else "0" for a in at)}] }}')
                else:
                    c = upper @ (p - gh) / l_hum
                    world.append(L2 * c)
                    c[1] *= side
                    ys = fmt(c[1], up)
                    if shoulder_y:
                        ys = f"{shoulder_y} + {ys}" if ys != "0" else shoulder_y
                    at = [fmt(c[0], up), ys, fmt(c[2], up)]
                    path.append(f'{{ body = "girdle", at = [{", ".join(f"{chr(34)}{a}{chr(34)}" if a != "0" else "0" for a in at)}] }}')
            mapping["muscles"].append({"holzbaur": key, "name": f"{name}_{arm}", "points": [(s, n) for s, _, n in pts]})
            if arm == "r":
                local.append((key, name, [(seg, c) for seg, c in zip([s for s, _, _ in pts], normalised(pts, gh, el, upper, fore, l_hum, l_fore))]))
            f0 = mu.getMaxIsometricForce()
            lo = mu.getOptimalFiberLength()
            ls = mu.getTendonSlackLength()
            pa = mu.getPennationAngleAtOptimalFiberLength()
            ours = sum(np.linalg.norm(b - a) for a, b in zip(world, world[1:]))
            out.append((name, arm, what, key, path, f0, lo, ls, pa, h.length(key), ours))
    if args.mapping:
        with open(args.mapping, "w") as f:
            json.dump(mapping, f, indent=1)
    if args.compare:
        with open(args.compare, "w") as f:
            json.dump(compare(h, local), f, indent=1)
    w = sys.stdout
    for name, arm, what, key, path, f0, lo, ls, pa, lmt, ours in out:
        scale = ours / lmt
        side = {"r": "right", "l": "left"}[arm]
        w.write("\n[[muscles]]\n")
        w.write(f'name = "{name}_{arm}"\n')
        w.write(f'doc = "{side} {what} (Holzbaur et al. 2005: {key})"\n')
        w.write("path = [\n")
        for p in path:
            w.write(f"    {p},\n")
        w.write("]\n")
        w.write(f"# Holzbaur et al. 2005 (its model file, {key}): F_max = {f0:.1f} N, l_opt = {lo:.4f} m, l_ts = {ls:.4f} m,\n")
        w.write(f"# alpha = {pa:.6f} rad; l_opt and l_ts scaled by l_mt here at q = 0 over l_mt there at the reference\n")
        w.write(f"# pose, {ours:.6f} m / {lmt:.6f} m = {scale:.6f} (docs/muscles.md).\n")
        w.write(f'max_isometric_force = {f0:.1f}\n')
        w.write(f'optimal_fiber_length = {lo * scale:.6f}\n')
        w.write(f'tendon_slack_length = {ls * scale:.6f}\n')
        w.write(f'pennation_angle = {pa:.6f}\n')


if __name__ == "__main__":
    main()
