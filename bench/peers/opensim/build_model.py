"""Builds an OpenSim model from a model-gen topology file (issue 13's peer).

The topology (model-gen/src/topology/mod.rs documents the format) is read with
tomllib; its formulas are evaluated by a small evaluator over Python's `ast`
that accepts only the formula grammar of model-gen/src/formula.rs (numbers,
names, + - * /, `^` with an integer exponent, unary minus, sin, cos, sqrt,
the constant pi): nothing else is evaluated. The parameter values are given
(the numbers of the generated `Model`, from `cargo run -p bench --bin
peer-input`); [definitions] are formulas of them.

The frames are model-gen's (model-gen/src/kinematics.rs `derive`): a body's
frame is its parent's frame translated by `joint` (in the parent's frame) and
then turned by the elementary rotations of `rotations` in order, each about an
axis of the frame built so far (R = R_parent R_a1(q1) R_a2(q2) ...). Here every
elementary rotation is one OpenSim PinJoint (which turns about the Z axis of
its frames), with the joint frames on both sides turned so that their Z axis is
the named body axis: X_PC = O Rz(q) O^T = R_axis(q) exactly. A body with n
rotations is a chain of n - 1 massless intermediate bodies `<body>_after_<q>`
and the body itself; a body without rotations is welded. The intermediate body
after coordinate q is the frame of a path point `{ body, after = "q", at }`.

Each muscle is a DeGrooteFregly2016Muscle through PathPoints at the topology's
points (in ground or in the frame of the body, or of the intermediate body of
`after`), with the four Hill parameters of the topology, a rigid tendon
(ignore_tendon_compliance), no activation dynamics, fibre damping 0,
passive_fiber_strain_at_one_norm_force 0.6 and max_contraction_velocity 10
(OpenSim 4.6's defaults for the last three, set explicitly). A topology
whose muscles give no Hill parameters (all or none) keeps OpenSim's defaults
for them: its paths can be checked, its static optimisation cannot.

Inertia: the topology's if it gives one (about the CoM, body frame, as
OpenSim's Body takes it); otherwise, since the TMT model is point masses,
a placeholder m (0.05 m)^2 on each axis, which keeps the mass matrix regular
(a point mass on a joint axis would make it singular) and does not enter the
statics. The intermediate bodies have no mass and no inertia.

    python build_model.py TOPOLOGY.toml INPUT.json OUT.osim
"""

from __future__ import annotations

import ast
import json
import math
import sys
import tomllib
from dataclasses import dataclass, field

AXES = ("x", "y", "z")
# Body-fixed XYZ Euler angles of the joint frames: their Z axis along the named axis.
# x: Ry(+pi/2) takes z to x; y: Rx(-pi/2) takes z to y; z: identity.
PIN_FRAME_ORIENTATION = {"x": (0.0, math.pi / 2, 0.0), "y": (-math.pi / 2, 0.0, 0.0), "z": (0.0, 0.0, 0.0)}
# The placeholder radius of gyration of a body whose topology gives no inertia, m.
PLACEHOLDER_RADIUS = 0.05


class TopologyError(ValueError):
    """A topology or parameter file this peer cannot build a model from."""


# ---------------------------------------------------------------------------
# Formulas


_FUNCS = {"sin": math.sin, "cos": math.cos, "sqrt": math.sqrt}


def parse_formula(text: str, where: str) -> ast.expr:
    """Parses one formula of the topology grammar; refuses anything else."""
    if not isinstance(text, str):
        raise TopologyError(f"{where}: a formula is a string or a number, not {text!r}")
    try:
        tree = ast.parse(text.replace("^", "**"), mode="eval").body
    except SyntaxError as e:
        raise TopologyError(f"{where}: cannot parse the formula {text!r}: {e.msg}") from None
    _check(tree, text, where)
    return tree


def _integer_exponent(node: ast.expr) -> bool:
    if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub):
        node = node.operand
    return isinstance(node, ast.Constant) and type(node.value) is int


def _check(node: ast.expr, text: str, where: str) -> None:
    bad = lambda what: TopologyError(f"{where}: {what} in the formula {text!r}")  # noqa: E731
    if isinstance(node, ast.Constant):
        if type(node.value) not in (int, float):
            raise bad(f"the literal {node.value!r} is not a number")
    elif isinstance(node, ast.Name):
        pass
    elif isinstance(node, ast.UnaryOp):
        if not isinstance(node.op, ast.USub):
            raise bad("only unary minus is allowed")
        _check(node.operand, text, where)
    elif isinstance(node, ast.BinOp):
        if isinstance(node.op, ast.Pow):
            if not _integer_exponent(node.right):
                raise bad("`^` takes an integer literal exponent")
            if isinstance(node.left, ast.BinOp) and isinstance(node.left.op, ast.Pow):
                raise bad("a power of a power needs parentheses")
        elif not isinstance(node.op, (ast.Add, ast.Sub, ast.Mult, ast.Div)):
            raise bad(f"the operator {type(node.op).__name__} is not allowed (+ - * / ^ only)")
        _check(node.left, text, where)
        _check(node.right, text, where)
    elif isinstance(node, ast.Call):
        if not isinstance(node.func, ast.Name) or node.func.id not in _FUNCS:
            raise bad("only sin, cos and sqrt may be called")
        if len(node.args) != 1 or node.keywords:
            raise bad(f"{node.func.id} takes one argument")
        _check(node.args[0], text, where)
    else:
        raise bad(f"`{ast.unparse(node)}` is not part of the formula grammar")


class Scope:
    """The values of a topology's names: the parameters given, the [definitions] (formulas of
    them, evaluated once, in any order of dependence), and pi."""

    def __init__(self, topology: dict, values: dict[str, float]):
        declared = list(topology.get("parameters", {}))
        missing = [n for n in declared if n not in values]
        extra = [n for n in values if n not in declared]
        if missing or extra:
            raise TopologyError(f"the parameter values do not match the topology's [parameters]: missing {missing}, unknown {extra}")
        self.values = {n: float(values[n]) for n in declared}
        self.definitions = {n: parse_formula(f, f"[definitions] {n}") if isinstance(f, str) else f for n, f in topology.get("definitions", {}).items()}
        self.inputs = set(topology.get("inputs", {}))
        self._resolving: list[str] = []

    def lookup(self, name: str, where: str) -> float:
        if name in self.values:
            return self.values[name]
        if name in self.definitions:
            if name in self._resolving:
                raise TopologyError(f"{where}: the definitions refer to each other in a cycle: {' -> '.join(self._resolving + [name])}")
            self._resolving.append(name)
            d = self.definitions[name]
            value = float(d) if isinstance(d, (int, float)) else self._eval(d, f"[definitions] {name}")
            self._resolving.pop()
            self.values[name] = value
            return value
        if name == "pi":
            return math.pi
        if name in self.inputs:
            raise TopologyError(f"{where}: `{name}` is an input; a model quantity is a formula of parameters only")
        raise TopologyError(f"{where}: unknown name `{name}`")

    def _eval(self, node: ast.expr, where: str) -> float:
        if isinstance(node, ast.Constant):
            return float(node.value)
        if isinstance(node, ast.Name):
            return self.lookup(node.id, where)
        if isinstance(node, ast.UnaryOp):
            return -self._eval(node.operand, where)
        if isinstance(node, ast.Call):
            return _FUNCS[node.func.id](self._eval(node.args[0], where))
        a = self._eval(node.left, where)
        if isinstance(node.op, ast.Pow):
            n = node.right
            exponent = -n.operand.value if isinstance(n, ast.UnaryOp) else n.value
            return a**exponent
        b = self._eval(node.right, where)
        if isinstance(node.op, ast.Add):
            return a + b
        if isinstance(node.op, ast.Sub):
            return a - b
        if isinstance(node.op, ast.Mult):
            return a * b
        return a / b

    def value(self, formula, where: str) -> float:
        """A number, or a formula string, evaluated."""
        if isinstance(formula, bool) or not isinstance(formula, (int, float, str)):
            raise TopologyError(f"{where}: expected a number or a formula, found {formula!r}")
        if isinstance(formula, str):
            v = self._eval(parse_formula(formula, where), where)
        else:
            v = float(formula)
        if not math.isfinite(v):
            raise TopologyError(f"{where}: the value {v} is not finite")
        return v

    def vector(self, v, where: str) -> tuple[float, float, float]:
        if not isinstance(v, list) or len(v) != 3:
            raise TopologyError(f"{where}: expected [x, y, z], found {v!r}")
        return tuple(self.value(c, f"{where}[{i}]") for i, c in enumerate(v))


# ---------------------------------------------------------------------------
# The topology, checked and evaluated


@dataclass
class Body:
    name: str
    parent: str  # "ground" or a body
    joint: tuple[float, float, float]
    rotations: list[tuple[str, str]]  # (axis, coordinate)
    com: tuple[float, float, float]
    mass: float
    inertia: tuple[float, ...] | None  # xx, yy, zz, xy, xz, yz


@dataclass
class PathPoint:
    body: str  # "ground" or a body
    after: str | None  # a coordinate of that body's rotations, or None: the body frame
    at: tuple[float, float, float]


@dataclass
class Muscle:
    name: str
    path: list[PathPoint]
    # The Hill parameters, None for a muscle that gives none (its path is still checked).
    max_isometric_force: float | None
    optimal_fiber_length: float | None
    tendon_slack_length: float | None
    pennation_angle: float | None

    @property
    def has_hill(self) -> bool:
        return self.max_isometric_force is not None


@dataclass
class Evaluated:
    name: str
    coordinates: list[str]
    gravity: tuple[float, float, float]
    bodies: list[Body]
    points: dict[str, tuple[str, tuple[float, float, float]]]
    muscles: list[Muscle]
    scope: Scope = field(repr=False)


def _keys(table: dict, allowed: set[str], where: str) -> None:
    unknown = sorted(set(table) - allowed)
    if unknown:
        raise TopologyError(f"{where}: unknown keys {unknown} (this peer knows {sorted(allowed)})")


def evaluate_topology(topology: dict, values: dict[str, float]) -> Evaluated:
    """Checks what the peer needs of the topology and evaluates its numbers."""
    scope = Scope(topology, values)
    if "name" not in topology:
        raise TopologyError("the topology has no `name`")
    coordinates = [c if isinstance(c, str) else c.get("name") for c in topology.get("coordinates", [])]
    if any(not isinstance(c, str) for c in coordinates):
        raise TopologyError("every coordinate needs a name")
    gravity = scope.vector(topology["gravity"], "gravity") if "gravity" in topology else (0.0, 0.0, 0.0)

    bodies: list[Body] = []
    names = {"ground"}
    rotated: dict[str, str] = {}  # coordinate -> body
    for i, b in enumerate(topology.get("bodies", [])):
        where = f"[[bodies]] {b.get('name', '#' + str(i + 1))}"
        _keys(b, {"name", "doc", "parent", "joint", "rotations", "com", "mass", "inertia"}, where)
        for key in ("name", "parent", "com", "mass"):
            if key not in b:
                raise TopologyError(f"{where}: no `{key}`")
        if b["parent"] not in names:
            raise TopologyError(f"{where}: the parent `{b['parent']}` is not ground or a body listed before it")
        rotations = []
        for r in b.get("rotations", []):
            if not (isinstance(r, list) and len(r) == 2 and r[0] in AXES and r[1] in coordinates):
                raise TopologyError(f"{where}: a rotation is [axis, coordinate] with axis x, y or z and a declared coordinate, not {r!r}")
            if r[1] in rotated:
                raise TopologyError(f"{where}: the coordinate `{r[1]}` already turns the body `{rotated[r[1]]}`")
            rotated[r[1]] = b["name"]
            rotations.append((r[0], r[1]))
        inertia = None
        if "inertia" in b:
            t = b["inertia"]
            _keys(t, {"xx", "yy", "zz", "xy", "xz", "yz"}, f"{where} inertia")
            inertia = tuple(scope.value(t.get(k, 0), f"{where} inertia.{k}") for k in ("xx", "yy", "zz", "xy", "xz", "yz"))
        mass = scope.value(b["mass"], f"{where} mass")
        if not mass > 0:
            raise TopologyError(f"{where}: the mass {mass} is not positive")
        bodies.append(
            Body(
                name=b["name"],
                parent=b["parent"],
                joint=scope.vector(b.get("joint", [0, 0, 0]), f"{where} joint"),
                rotations=rotations,
                com=scope.vector(b["com"], f"{where} com"),
                mass=mass,
                inertia=inertia,
            )
        )
        names.add(b["name"])
    unrotated = [c for c in coordinates if c not in rotated]
    if unrotated:
        raise TopologyError(f"the coordinates {unrotated} turn no body")
    by_name = {b.name: b for b in bodies}

    points = {}
    for p in topology.get("points", []):
        if p.get("body") not in by_name:
            raise TopologyError(f"[[points]] {p.get('name')}: the body {p.get('body')!r} is not a body")
        points[p["name"]] = (p["body"], scope.vector(p["at"], f"[[points]] {p['name']} at"))

    muscles = []
    hill = ("max_isometric_force", "optimal_fiber_length", "tendon_slack_length", "pennation_angle")
    for i, m in enumerate(topology.get("muscles", [])):
        where = f"[[muscles]] {m.get('name', '#' + str(i + 1))}"
        _keys(m, {"name", "doc", "path", *hill}, where)
        if "name" not in m or "path" not in m:
            raise TopologyError(f"{where}: a muscle has a name and a path")
        given = [k for k in hill if k in m]
        if given and len(given) != len(hill):
            raise TopologyError(f"{where}: the Hill parameters are all four or none; no {[k for k in hill if k not in m]}")
        path = []
        if not isinstance(m["path"], list) or len(m["path"]) < 2:
            raise TopologyError(f"{where}: a path has two or more points")
        for k, pp in enumerate(m["path"]):
            pwhere = f"{where} path[{k}]"
            _keys(pp, {"body", "after", "at"}, pwhere)
            body = pp.get("body")
            if body not in names:
                raise TopologyError(f"{pwhere}: the body {body!r} is not ground or a body")
            after = pp.get("after")
            if after is not None and (body == "ground" or after not in [c for _, c in by_name[body].rotations]):
                own = [] if body == "ground" else [c for _, c in by_name[body].rotations]
                raise TopologyError(f"{pwhere}: `after = {after!r}` is not one of the rotations of `{body}` ({own})")
            if "at" not in pp:
                raise TopologyError(f"{pwhere}: no `at`")
            path.append(PathPoint(body=body, after=after, at=scope.vector(pp["at"], f"{pwhere} at")))
        if given:
            v = {k: scope.value(m[k], f"{where} {k}") for k in hill}
            for k in hill[:3]:
                if not v[k] > 0:
                    raise TopologyError(f"{where}: {k} = {v[k]} is not positive")
            if not 0 <= v["pennation_angle"] < math.pi / 2:
                raise TopologyError(f"{where}: pennation_angle = {v['pennation_angle']} is outside [0, pi/2)")
        else:
            v = {k: None for k in hill}
        muscles.append(Muscle(name=m["name"], path=path, **v))
    if len({mu.max_isometric_force is None for mu in muscles}) > 1:
        raise TopologyError("the Hill parameters are given for some muscles and not for others: all or none")
    return Evaluated(topology["name"], coordinates, gravity, bodies, points, muscles, scope)


def read_input(path: str) -> dict:
    """The JSON of `peer-input`: parameters as [[name, value], ...], postures."""
    with open(path, "rb") as f:
        data = json.load(f)
    for key in ("model", "parameters", "coordinates", "postures"):
        if key not in data:
            raise TopologyError(f"{path}: no `{key}` (is this the output of `peer-input`?)")
    return data


def load(topology_path: str, input_path: str) -> tuple[Evaluated, dict]:
    with open(topology_path, "rb") as f:
        try:
            topology = tomllib.load(f)
        except tomllib.TOMLDecodeError as e:
            raise TopologyError(f"{topology_path}: {e}") from None
    data = read_input(input_path)
    values = dict(data["parameters"])
    if len(values) != len(data["parameters"]):
        raise TopologyError(f"{input_path}: a parameter is given twice")
    model = evaluate_topology(topology, values)
    if model.name != data["model"]:
        raise TopologyError(f"{input_path} is for the model `{data['model']}`, {topology_path} is `{model.name}`")
    if model.coordinates != data["coordinates"]:
        raise TopologyError(f"the coordinates differ: {topology_path} {model.coordinates}, {input_path} {data['coordinates']}")
    if "muscles" in data and [m.name for m in model.muscles] != data["muscles"]:
        raise TopologyError(f"the muscles differ: {topology_path} {[m.name for m in model.muscles]}, {input_path} {data['muscles']}")
    return model, data


# ---------------------------------------------------------------------------
# The OpenSim model


def opensim():
    """The opensim module, with its log file (opensim.log in the working directory) off
    and its console log at warnings."""
    import opensim as osim

    osim.Logger.removeFileSink()
    osim.Logger.setLevelString("warn")
    return osim


def frame_name(body: str, after: str | None) -> str:
    """The OpenSim body whose frame is `body`'s frame after the rotation by `after`."""
    return body if after is None else f"{body}_after_{after}"


def build(model: Evaluated, muscles: bool = True, locked: dict[str, float] | None = None):
    """The OpenSim Model (not yet initialised). `locked`: coordinate -> value, locked there."""
    osim = opensim()

    m = osim.Model()
    m.setName(model.name)
    m.setGravity(osim.Vec3(*model.gravity))
    frames = {"ground": m.getGround()}
    coordinates = {}
    for b in model.bodies:
        body = osim.Body(b.name, b.mass, osim.Vec3(*b.com), _inertia(osim, b))
        parent = frames[b.parent]
        if not b.rotations:
            joint = osim.WeldJoint(f"{b.name}_weld", parent, osim.Vec3(*b.joint), osim.Vec3(0, 0, 0), body, osim.Vec3(0, 0, 0), osim.Vec3(0, 0, 0))
            m.addBody(body)
            m.addJoint(joint)
            frames[b.name] = body
            continue
        offset = b.joint
        for k, (axis, q) in enumerate(b.rotations):
            last = k == len(b.rotations) - 1
            if last:
                child = body
            else:
                child = osim.Body(frame_name(b.name, q), 0.0, osim.Vec3(0, 0, 0), osim.Inertia(0, 0, 0))
            o = osim.Vec3(*PIN_FRAME_ORIENTATION[axis])
            joint = osim.PinJoint(f"{b.name}_{q}", parent, osim.Vec3(*offset), o, child, osim.Vec3(0, 0, 0), o)
            coord = joint.upd_coordinates(0)
            coord.setName(q)
            coord.setRangeMin(-4 * math.pi)
            coord.setRangeMax(4 * math.pi)
            coord.set_clamped(False)
            if locked and q in locked:
                coord.setDefaultValue(locked[q])
                coord.setDefaultLocked(True)
            m.addBody(child)
            m.addJoint(joint)
            frames[frame_name(b.name, q)] = child
            coordinates[q] = coord
            parent, offset = child, (0.0, 0.0, 0.0)
        frames[b.name] = body
    if muscles:
        for mu in model.muscles:
            muscle = osim.DeGrooteFregly2016Muscle()
            muscle.setName(mu.name)
            if mu.has_hill:
                muscle.set_max_isometric_force(mu.max_isometric_force)
                muscle.set_optimal_fiber_length(mu.optimal_fiber_length)
                muscle.set_tendon_slack_length(mu.tendon_slack_length)
                muscle.set_pennation_angle_at_optimal(mu.pennation_angle)
            muscle.set_ignore_tendon_compliance(True)
            muscle.set_ignore_activation_dynamics(True)
            muscle.set_fiber_damping(0.0)
            muscle.set_passive_fiber_strain_at_one_norm_force(0.6)
            muscle.set_max_contraction_velocity(10.0)
            muscle.setMinControl(0.0)
            muscle.setMaxControl(1.0)
            for k, p in enumerate(mu.path):
                muscle.addNewPathPoint(f"{mu.name}_p{k}", frames[frame_name(p.body, p.after)], osim.Vec3(*p.at))
            m.addForce(muscle)
    return m


def _inertia(osim, b: Body):
    if b.inertia is not None:
        xx, yy, zz, xy, xz, yz = b.inertia
        return osim.Inertia(xx, yy, zz, xy, xz, yz)
    i = b.mass * PLACEHOLDER_RADIUS**2
    return osim.Inertia(i, i, i)


def _elementary(axis: str, angle: float):
    import numpy as np

    c, s = math.cos(angle), math.sin(angle)
    if axis == "x":
        return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    if axis == "y":
        return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def frames(model: Evaluated, q) -> dict[str, tuple]:
    """Every frame of the model at q, computed here with numpy as model-gen derives them
    (independently of OpenSim): name (as frame_name) -> (R, origin) in the world frame."""
    import numpy as np

    value = dict(zip(model.coordinates, q, strict=True))
    out = {"ground": (np.eye(3), np.zeros(3))}
    for b in model.bodies:
        r_parent, o_parent = out[b.parent]
        origin = o_parent + r_parent @ np.array(b.joint)
        r = r_parent
        for axis, c in b.rotations:
            r = r @ _elementary(axis, value[c])
            out[frame_name(b.name, c)] = (r, origin)
        out[b.name] = (r, origin)
    return out


def path_points_in_world(model: Evaluated, q) -> list[list]:
    """Each muscle's path points in the world frame at q (numpy, as `frames`)."""
    import numpy as np

    f = frames(model, q)
    out = []
    for mu in model.muscles:
        pts = []
        for p in mu.path:
            r, o = f[frame_name(p.body, p.after)]
            pts.append(o + r @ np.array(p.at))
        out.append(pts)
    return out


def add_point_forces(m, model: Evaluated, forces: dict[str, list[float]]) -> None:
    """A PrescribedForce per named point: the force (constant, world frame) at the point
    (fixed in its body, at the topology's `at`)."""
    osim = opensim()

    for name in sorted(forces):
        if name not in model.points:
            raise TopologyError(f"a force on `{name}`, which is not a [[points]] of the topology")
        body, at = model.points[name]
        f = forces[name]
        pf = osim.PrescribedForce(f"load_{name}", m.getBodySet().get(body))
        pf.setPointIsInGlobalFrame(False)
        pf.setForceIsInGlobalFrame(True)
        pf.setForceFunctions(osim.Constant(f[0]), osim.Constant(f[1]), osim.Constant(f[2]))
        pf.setPointFunctions(osim.Constant(at[0]), osim.Constant(at[1]), osim.Constant(at[2]))
        m.addForce(pf)


def set_posture(m, s, model: Evaluated, q) -> None:
    """Sets every coordinate (by name, in the topology's order) without projecting on
    constraints; the speeds are left as they are (zero)."""
    cs = m.getCoordinateSet()
    for name, v in zip(model.coordinates, q, strict=True):
        cs.get(name).setValue(s, float(v), False)


def speed_indices(m, s, model: Evaluated) -> list[int]:
    """The index into the state's U (and into inverse dynamics' result) of each coordinate,
    in the topology's order: found by setting each speed alone."""
    cs = m.getCoordinateSet()
    out = []
    for name in model.coordinates:
        c = cs.get(name)
        c.setSpeedValue(s, 1.0)
        u = s.getU()
        hits = [i for i in range(u.size()) if u.get(i) != 0.0]
        c.setSpeedValue(s, 0.0)
        if len(hits) != 1:
            raise RuntimeError(f"the speed of `{name}` is not one entry of U: {hits}")
        out.append(hits[0])
    return out


def cpu_model() -> str:
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    import platform

    return platform.processor() or platform.machine()


def opensim_version() -> str:
    return opensim().__version__


def write_json(path: str, obj: dict, rows: str) -> None:
    """Writes `obj` with sorted keys, two-space indents, and each entry of the list
    `obj[rows]` on one line (so that a diff shows the postures that changed). Floats are
    Python's shortest round-trip form, so the file is a deterministic function of `obj`."""

    def dump(v) -> str:
        return json.dumps(v, sort_keys=True, separators=(", ", ": "), allow_nan=False)

    lines = ["{"]
    keys = sorted(obj)
    for k, key in enumerate(keys):
        comma = "," if k + 1 < len(keys) else ""
        if key == rows:
            lines.append(f"  {json.dumps(key)}: [")
            for i, r in enumerate(obj[key]):
                lines.append(f"    {dump(r)}{',' if i + 1 < len(obj[key]) else ''}")
            lines.append(f"  ]{comma}")
        else:
            lines.append(f"  {json.dumps(key)}: {dump(obj[key])}{comma}")
    lines.append("}")
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


def main(argv: list[str]) -> int:
    if len(argv) != 4:
        print(__doc__.strip().splitlines()[-1].strip(), file=sys.stderr)
        return 2
    try:
        model, _ = load(argv[1], argv[2])
    except TopologyError as e:
        print(f"build_model.py: {e}", file=sys.stderr)
        return 1
    m = build(model)
    m.finalizeConnections()
    m.printToXML(argv[3])
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
