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
    python3 holzbaur_map.py Stanford_VA_Upper_Limb_original.osim --variant girdle > girdle_muscles.toml.in

needs `opensim` (pip install opensim==4.6) and writes the `[[muscles]]` tables
of both arms (the left arm mirrored) and, with --compare FILE, the moment-arm
comparison of docs/muscles.md. --variant wrist|girdle|wrist_girdle writes
the tables of that variant of models/variants/ instead: the same muscles on
the variant's bodies (the wrist variants with four wrist muscles more). See
docs/muscles.md for the mapping.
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
# The finer split of the variants (models/variants/): the clavicle and
# scapula move with the girdle variants' clavicle bodies, the thorax stays
# the fixed girdle; the carpals and metacarpals move with the wrist
# variants' hand bodies, the radius and ulna stay the forearm.
SHOULDER = {"clavicle", "clavphant", "scapula", "scapphant"}
HAND = FOREARM - {"ulna", "radius"}

# The wrist muscles the wrist variants add, per arm: with FCR (a flexor and
# radial deviator) they hold both wrist coordinates in both directions:
# flexion FCR, FCU against extension ECRL, ECRB, ECU; radial deviation FCR,
# ECRL, ECRB against ulnar deviation FCU, ECU.
WRIST_MUSCLES = [
    ("ECRL", "extensor carpi radialis longus", "ecr_long"),
    ("ECRB", "extensor carpi radialis brevis", "ecr_brev"),
    ("ECU", "extensor carpi ulnaris", "ecu"),
    ("FCU", "flexor carpi ulnaris", "fcu"),
]

# Which bodies of its topology file a variant has beyond the eight-hinge
# model's: the clavicles (girdle), the hands (wrist).
VARIANTS = {
    "eight": (False, False),
    "wrist": (False, True),
    "girdle": (True, False),
    "wrist_girdle": (True, True),
}

# The wrist variants' forearm, elbow to wrist, as a fraction of elbow to grip
# (arm_dynamics::model::variants::Split: Winter 2009 fig. 4.1, 0.146 H of
# 0.146 H + 0.5 * 0.108 H), for the moment-arm comparison only.
WRIST_AT = 0.146 / (0.146 + 0.5 * 0.108)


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
        """Shoulder coordinates 0, elbow 90 deg, forearm neutral (pro_sup 0), unless given.

        The wrist's flexion and deviation (0 in the file, the reference pose)
        are set only when given.
        """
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
        """The muscle's current path (with its wrap points) in ground, each with its segment, name and base body."""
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
            out.append((seg, vec(frame.findStationLocationInGround(self.state, osim.Vec3(*loc))), pt.getName(), base))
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
    for seg, p, _, _ in pts:
        if seg in ("forearm", "hand"):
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


def driver_length(points, beta1, gamma, beta2, flex=0.0, dev=0.0):
    """The right arm's path length at alpha1 = 0 (the thesis's frames: docs/spec.md section 1).

    A "hand" point (the wrist variants) turns with the wrist at WRIST_AT of
    the forearm, R_z(flex) R_y(dev) as in models/variants/driver_arm_wrist.toml.
    """
    ru = rot("y", beta1)
    b = ru @ np.array([0.0, 0.0, -L2])
    world = []
    for seg, c in points:
        if seg == "girdle":
            world.append(L2 * c)
        elif seg == "humerus":
            world.append(b + ru @ rot("z", gamma) @ (L2 * c))
        elif seg == "hand":
            wrist = np.array([WRIST_AT * L3, 0.0, 0.0])
            fore = ru @ rot("z", gamma) @ rot("y", beta2)
            world.append(b + fore @ (wrist + rot("z", flex) @ rot("y", dev) @ (L3 * c - wrist)))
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

# The wrist variants' sweeps of the wrist muscles (and FCR): elbow flexion as
# above, and the wrist over Holzbaur's ranges (flexion -70..70, deviation
# -10..25 deg) within +-60 deg, the other wrist angle 0. Holzbaur's flexion > 0
# is flexion and deviation > 0 ulnar deviation, as wrist_flex_r and
# wrist_dev_r > 0 of the wrist variants: r_driver = r_holzbaur.
WRIST_SWEEPS = [
    ("beta2", "elbow_flexion", range(40, 131, 10), lambda a: {"elbow_flexion": a, "flexion": 0.0, "deviation": 0.0}, -1.0),
    ("wrist_flex", "flexion", range(-60, 61, 10), lambda a: {"flexion": a, "deviation": 0.0}, 1.0),
    ("wrist_dev", "deviation", range(-10, 26, 5), lambda a: {"flexion": 0.0, "deviation": a}, 1.0),
]


def compare(h, local, sweeps=SWEEPS):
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
        for ours, theirs, angles, pose, sign in sweeps:
            values = []
            for a in angles:
                h.pose(**pose(float(a)))
                r_h = h.moment_arm(key, theirs)
                q = {"beta1": 0.0, "gamma": 0.0, "beta2": 0.0, "wrist_flex": 0.0, "wrist_dev": 0.0}
                if ours == "beta1":
                    q["beta1"] = -math.radians(a)
                elif ours == "beta2":
                    q["beta2"] = math.radians(90.0 - a)
                elif ours in ("wrist_flex", "wrist_dev"):
                    q[ours] = math.radians(a)
                else:
                    q["gamma"] = math.radians(a)
                k = {"beta1": "beta1", "beta2": "beta2", "gamma2": "gamma"}.get(ours, ours)
                step = 1e-6
                up, down = dict(q), dict(q)
                up[k] += step
                down[k] -= step

                def length(v):
                    return driver_length(points, v["beta1"], v["gamma"], v["beta2"], v["wrist_flex"], v["wrist_dev"])

                r = -(length(up) - length(down)) / (2 * step)
                values.append({"angle_deg": a, "holzbaur_m": sign * r_h, "driver_m": r / (L2 / h.l_hum)})
            row["sweeps"].append({"driver": ours, "holzbaur": theirs, "values": values})
        out.append(row)
    return out


def quoted(at):
    return ", ".join(f'"{a}"' if a != "0" else "0" for a in at)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("osim")
    ap.add_argument("--variant", choices=sorted(VARIANTS), default="eight",
                    help="the topology file: eight (models/driver_arm.toml, the default) or a variant of models/variants/")
    ap.add_argument("--compare", help="write the moment-arm comparison JSON here")
    ap.add_argument("--mapping", help="write the mapped points and parameters as JSON here")
    args = ap.parse_args()
    clavicles, hands = VARIANTS[args.variant]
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
    # The eight-hinge file's muscles in its order (right arm, then left), then
    # the wrist variants' wrist muscles (right, then left), so that the first
    # 38 keep the indices of the eight-hinge model.
    rows = [(arm, m) for arm in ("r", "l") for m in MUSCLES]
    if hands:
        rows += [(arm, m) for arm in ("r", "l") for m in WRIST_MUSCLES]
    for arm, (key, what, name) in rows:
        side = {"r": +1, "l": -1}[arm]
        # The wrist variants have no l3, l5: the forearm and hand lengths add up to them.
        up, fo, fore_body, shoulder_y, wrist = {
            "r": ("l2", "(l3f + lh3)" if hands else "l3", "forearm_r", None, "l3f"),
            "l": ("l4", "(l5f + lh5)" if hands else "l5", "forearm_l", "l1", "l5f"),
        }[arm]
        gamma = {"r": "gamma2", "l": "gamma3"}[arm]
        pts = h.path(key)
        if hands:
            pts = [("hand" if base in HAND else seg, p, pname, base) for seg, p, pname, base in pts]
        mu = h.model.getMuscles().get(key)
        path = []
        world = []  # the driver arm's point at q = 0 (default lengths), right arm
        for seg, p, pname, base in pts:
            if seg in ("forearm", "hand"):
                c = fore @ (p - el) / l_fore
                world.append(np.array([0.0, 0.0, -L2]) + L3 * c)
                c[1] *= side
                at = [fmt(c[0], fo), fmt(c[1], fo), fmt(c[2], fo)]
                body = fore_body
                if seg == "hand":
                    # In the hand's frame: its origin the wrist, at l3f along the
                    # forearm's x, its axes the forearm's at zero wrist angles.
                    body = f"hand_{arm}"
                    at[0] = f"{at[0]} - {wrist}" if at[0] != "0" else f"-{wrist}"
                path.append(f'{{ body = "{body}", at = [{quoted(at)}] }}')
            elif seg == "humerus":
                c = upper @ (p - gh) / l_hum
                world.append(L2 * c)
                c[1] *= side
                c[2] += 1.0  # from the elbow B, one upper-arm length below the shoulder
                at = [fmt(c[0], up), fmt(c[1], up), fmt(c[2], up)]
                path.append(f'{{ body = "{fore_body}", after = "{gamma}", at = [{quoted(at)}] }}')
            else:
                c = upper @ (p - gh) / l_hum
                world.append(L2 * c)
                c[1] *= side
                ys = fmt(c[1], up)
                body = "girdle"
                if clavicles and base in SHOULDER:
                    # In the clavicle's frame: its origin the sternoclavicular
                    # joint (0, l1/2, 0) of the girdle, its axes the girdle's at
                    # zero girdle angles.
                    body = f"clavicle_{arm}"
                    if arm == "r":
                        ys = f"{ys} - l1/2" if ys != "0" else "-l1/2"
                    else:
                        ys = f"l1/2 + {ys}" if ys != "0" else "l1/2"
                elif shoulder_y:
                    ys = f"{shoulder_y} + {ys}" if ys != "0" else shoulder_y
                at = [fmt(c[0], up), ys, fmt(c[2], up)]
                path.append(f'{{ body = "{body}", at = [{quoted(at)}] }}')
        mapping["muscles"].append({"holzbaur": key, "name": f"{name}_{arm}", "points": [(s, n) for s, _, n, _ in pts]})
        if arm == "r":
            local.append((key, name, [(seg, c) for seg, c in zip([s for s, _, _, _ in pts], normalised(pts, gh, el, upper, fore, l_hum, l_fore))]))
        f0 = mu.getMaxIsometricForce()
        lo = mu.getOptimalFiberLength()
        ls = mu.getTendonSlackLength()
        pa = mu.getPennationAngleAtOptimalFiberLength()
        ours = sum(np.linalg.norm(b - a) for a, b in zip(world, world[1:]))
        out.append((name, arm, what, key, path, f0, lo, ls, pa, h.length(key), ours))
    if args.mapping:
        with open(args.mapping, "w") as f:
            json.dump(mapping, f, indent=1)
    if hands:
        # Holzbaur's radiocarpal joint centre (the lunate's origin) against the
        # wrist variants' wrist, as fractions of elbow to grip (docs/muscles.md).
        wrist_x = (fore @ (h.ground("lunate") - el) / l_fore)[0]
        print(f"Holzbaur's radiocarpal centre at {wrist_x:.4f} of elbow to grip; the variant's wrist at {WRIST_AT:.4f}", file=sys.stderr)
    if args.compare:
        if hands:
            # The wrist muscles (FCR and the four added) about the elbow and the wrist.
            wrist_keys = {"FCR"} | {k for k, _, _ in WRIST_MUSCLES}
            result = compare(h, [m for m in local if m[0] in wrist_keys], WRIST_SWEEPS)
        else:
            result = compare(h, local)
        with open(args.compare, "w") as f:
            json.dump(result, f, indent=1)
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
