#!/usr/bin/env python3
"""The driver-arm kernels of issue 7 generated with CasADi and with SymPy, as C.

The arm is derived here from the spec (docs/spec.md; the external driver-arm.md it restates): the rotation
chains and points of §1, the bodies, points and constraints of the model file
(arm-dynamics/models/driver_arm.toml: its coordinate and parameter order are
read from the file and checked against the derivation below), and the wheel
targets of §3. Nothing is read from the Rust that model-gen generates.

Every kernel takes the 21 parameters as an array `p` in the model file's order
(the order of `Model::to_array`), so no parameter is baked into the C and the
compiler cannot fold anything that depends only on them (the Rust side passes
its `Model` through `black_box` in the benches for the same reason).

Kernels (the table of issue 7), each the same inputs and outputs as the
generated Rust, matrices row-major:

  (a) com                x (15) and T = dx/dq (15x8)
  (b) com_convective     g = (d(T qd)/dq) qd (15)
  (c) constraints        C (6), C_q (6x8) and (d(C_q qd)/dq) qd (6)
  (d) mass_matrix        Mbar = T^T M T (8x8), M = diag(m1, m1, m1, ..., m5, m5, m5)
  (e) evaluate           all of the above in one function
  (f) newton_kernel      C (6) and dC/d(beta1, beta2, beta3, beta4, gamma2, gamma3) (6x6)

Writes c/casadi_arm.c and c/sympy_arm.c (both include c/peers.h, which is not
generated). Prints the time of each generator's phases.

    generate.py --out c            # write the C
    generate.py --out c --check    # only compare with the files there
    generate.py --out c --repeat 5 # time 5 runs of each (median printed)
"""

import argparse
import os
import statistics
import sys
import time
import tomllib

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
MODEL = os.path.join(ROOT, "arm-dynamics", "models", "driver_arm.toml")

# Spec §1: q = (alpha1, alpha4, beta1, beta2, beta3, beta4, gamma2, gamma3).
COORDINATES = ["alpha1", "alpha4", "beta1", "beta2", "beta3", "beta4", "gamma2", "gamma3"]
# The parameters, in the model file's order (= Model::to_array).
PARAMETERS = [
    "l1", "l2", "l3", "l4", "l5", "cg2", "cg3", "cg4", "cg5", "m1", "m2", "m3", "m4", "m5",
    "r_sw", "c_sw_x", "c_sw_y", "c_sw_z", "n_sw_x", "n_sw_z", "g",
]  # fmt: skip
# The free coordinates of the posture solve (spec §4): beta1, beta2, beta3, beta4, gamma2, gamma3.
FREE = [2, 3, 4, 5, 6, 7]


def check_model_file():
    """The derivation below is of the model file's arm: same coordinates, parameters, bodies, points."""
    with open(MODEL, "rb") as f:
        model = tomllib.load(f)
    assert model["coordinates"] == COORDINATES, model["coordinates"]
    assert list(model["parameters"]) == PARAMETERS, list(model["parameters"])
    bodies = [(b["name"], b["parent"], [tuple(r) for r in b.get("rotations", [])], b["mass"]) for b in model["bodies"]]
    assert bodies == [
        ("girdle", "ground", [], "m1"),
        ("upper_arm_r", "girdle", [("x", "alpha1"), ("y", "beta1")], "m2"),
        ("forearm_r", "upper_arm_r", [("z", "gamma2"), ("y", "beta2")], "m3"),
        ("upper_arm_l", "girdle", [("x", "alpha4"), ("y", "beta4")], "m4"),
        ("forearm_l", "upper_arm_l", [("z", "gamma3"), ("y", "beta3")], "m5"),
    ], bodies
    assert [(c["name"], c["point"]) for c in model["constraints"]] == [("hand_r", "hand_r"), ("hand_l", "hand_l")]
    assert {p["name"]: (p["body"], p["at"]) for p in model["points"]}["hand_r"] == ("forearm_r", ["l3", 0, 0])
    assert {p["name"]: (p["body"], p["at"]) for p in model["points"]}["hand_l"] == ("forearm_l", ["l5", 0, 0])


# ---------------------------------------------------------------------------
# The arm of spec §1 and §3, over any scalar type with + - * (CasADi SX
# elements, SymPy expressions). Python ints 0 and 1 stand for structural zeros
# and ones, so neither backend sees a multiplication by them.


def _zero(a):
    return isinstance(a, int) and a == 0


def _one(a):
    return isinstance(a, int) and a == 1


def mul(a, b):
    if _zero(a) or _zero(b):
        return 0
    if _one(a):
        return b
    if _one(b):
        return a
    return a * b


def add(a, b):
    if _zero(a):
        return b
    if _zero(b):
        return a
    return a + b


def neg(a):
    return 0 if _zero(a) else -a


def matmul(a, b):
    """3x3 times 3x3, or 3x3 times a 3-vector."""
    if isinstance(b[0], list):
        return [[_dot(a[i], [b[k][j] for k in range(3)]) for j in range(3)] for i in range(3)]
    return [_dot(a[i], b) for i in range(3)]


def _dot(u, v):
    s = 0
    for x, y in zip(u, v):
        s = add(s, mul(x, y))
    return s


def vadd(u, v):
    return [add(x, y) for x, y in zip(u, v)]


def vsub(u, v):
    return [add(x, neg(y)) for x, y in zip(u, v)]


def vscale(s, u):
    return [mul(s, x) for x in u]


def rot(axis, a, sin, cos):
    """The elementary rotations of thesis eq. (1): right-handed, active."""
    s, c = sin(a), cos(a)
    if axis == "x":
        return [[1, 0, 0], [0, c, neg(s)], [0, s, c]]
    if axis == "y":
        return [[c, 0, s], [0, 1, 0], [neg(s), 0, c]]
    if axis == "z":
        return [[c, neg(s), 0], [s, c, 0], [0, 0, 1]]
    raise ValueError(axis)


def arm(q, p, theta, sin, cos, sqrt):
    """x (15 CoM coordinates), the hands (C, D) and the wheel targets (p_R, p_L)."""
    a1, a4, b1, b2, b3, b4, g2, g3 = q
    P = dict(zip(PARAMETERS, p))
    l1, l2, l3, l4, l5 = (P[k] for k in ("l1", "l2", "l3", "l4", "l5"))
    cg2, cg3, cg4, cg5 = (P[k] for k in ("cg2", "cg3", "cg4", "cg5"))
    # Spec §1: the chains.
    r_u_right = matmul(rot("x", a1, sin, cos), rot("y", b1, sin, cos))
    r_f_right = matmul(matmul(r_u_right, rot("z", g2, sin, cos)), rot("y", b2, sin, cos))
    r_u_left = matmul(rot("x", a4, sin, cos), rot("y", b4, sin, cos))
    r_f_left = matmul(matmul(r_u_left, rot("z", g3, sin, cos)), rot("y", b3, sin, cos))
    # The points.
    A = [0, 0, 0]
    F = [0, l1, 0]
    B = vadd(A, matmul(r_u_right, [0, 0, neg(l2)]))
    E = vadd(F, matmul(r_u_left, [0, 0, neg(l4)]))
    C = vadd(B, matmul(r_f_right, [l3, 0, 0]))
    D = vadd(E, matmul(r_f_left, [l5, 0, 0]))
    com = [
        [0, mul(l1, 0.5), 0],
        vadd(A, matmul(r_u_right, [0, 0, neg(cg2)])),
        vadd(B, matmul(r_f_right, [cg3, 0, 0])),
        vadd(F, matmul(r_u_left, [0, 0, neg(cg4)])),
        vadd(E, matmul(r_f_left, [cg5, 0, 0])),
    ]
    x = [c for v in com for c in v]
    # Spec §3: n = n_sw/|n_sw| (n_sw has no y part), y = (0, 1, 0), u = n x y.
    n_sw = [P["n_sw_x"], 0, P["n_sw_z"]]
    norm = sqrt(add(mul(n_sw[0], n_sw[0]), mul(n_sw[2], n_sw[2])))
    n_hat = [n_sw[0] / norm, 0, n_sw[2] / norm]
    y_hat = [0, 1, 0]
    u_hat = [
        add(mul(n_hat[1], y_hat[2]), neg(mul(n_hat[2], y_hat[1]))),
        add(mul(n_hat[2], y_hat[0]), neg(mul(n_hat[0], y_hat[2]))),
        add(mul(n_hat[0], y_hat[1]), neg(mul(n_hat[1], y_hat[0]))),
    ]
    c_sw = [P["c_sw_x"], P["c_sw_y"], P["c_sw_z"]]
    rim = vscale(P["r_sw"], vsub(vscale(cos(theta), y_hat), vscale(sin(theta), u_hat)))
    p_l = vadd(c_sw, rim)
    p_r = vsub(c_sw, rim)
    return x, C + D, p_r + p_l


def masses(p):
    """The diagonal of M: m1, m1, m1, ..., m5, m5, m5."""
    P = dict(zip(PARAMETERS, p))
    return [P[f"m{k}"] for k in range(1, 6) for _ in range(3)]


# ---------------------------------------------------------------------------
# The C interface (peers.h): one wrapper per kernel and backend.

KERNELS = [
    # name, inputs, outputs (name, length)
    ("com", ["p", "q"], [("x", 15), ("t", 120)]),
    ("com_convective", ["p", "q", "qd"], [("g", 15)]),
    ("constraints", ["p", "q", "qd", "theta"], [("c", 6), ("c_q", 48), ("c_conv", 6)]),
    ("mass_matrix", ["p", "q"], [("m", 64)]),
    ("evaluate", ["p", "q", "qd", "theta"], [("x", 15), ("t", 120), ("g", 15), ("c", 6), ("c_q", 48), ("c_conv", 6), ("m", 64)]),
    ("newton_kernel", ["p", "q", "theta"], [("c", 6), ("j", 36)]),
]
INPUT_DECL = {"p": "const double p[21]", "q": "const double q[8]", "qd": "const double qd[8]", "theta": "double theta"}


def signature(prefix, name, inputs, outputs):
    args = [INPUT_DECL[i] for i in inputs] + [f"double {o}[{n}]" for o, n in outputs]
    return f"void {prefix}_{name}({', '.join(args)})"


BANNER = """\
/* {what}
 *
 * GENERATED by bench/peers/generate.py ({tool}) - do not edit; regenerate with
 * bench/peers/generate.sh. The driver arm of shared/spec/driver-arm.md (§1, §3),
 * derived independently of model-gen. Parameters are passed in p[21], in the
 * order of arm-dynamics/models/driver_arm.toml (Model::to_array); matrices are
 * row-major. The wrappers are declared in peers.h.
 */
"""


# ---------------------------------------------------------------------------
# CasADi: SX, jacobian / jtimes, cse, CasADi's code generator, plain wrappers.


def casadi_exprs(ca):
    """The kernels' outputs as SX (dense, row-major through transposes)."""
    p = ca.SX.sym("p", 21)
    q = ca.SX.sym("q", 8)
    qd = ca.SX.sym("qd", 8)
    theta = ca.SX.sym("theta")
    x, hands, targets = arm([q[i] for i in range(8)], [p[i] for i in range(21)], theta, ca.sin, ca.cos, ca.sqrt)
    x = ca.vertcat(*x)
    c = ca.vertcat(*hands) - ca.vertcat(*targets)
    t = ca.jacobian(x, q)
    g = ca.jtimes(ca.jtimes(x, q, qd), q, qd)
    c_q = ca.jacobian(c, q)
    c_conv = ca.jtimes(ca.jtimes(c, q, qd), q, qd)
    m = ca.mtimes([t.T, ca.diag(ca.vertcat(*masses([p[i] for i in range(21)]))), t])
    j = ca.jacobian(c, ca.vertcat(*[q[i] for i in FREE]))

    def rm(a):  # row-major dense: CasADi's storage is column-major
        return ca.densify(a.T)

    outs = {"x": ca.densify(x), "t": rm(t), "g": ca.densify(g), "c": ca.densify(c), "c_q": rm(c_q), "c_conv": ca.densify(c_conv), "m": rm(m), "j": rm(j)}
    ins = {"p": p, "q": q, "qd": qd, "theta": theta}
    return ins, outs


def casadi_generate(ca):
    """(C source, timings): the SX build and derivation, then code generation."""
    t0 = time.perf_counter()
    ins, outs = casadi_exprs(ca)
    functions = []
    for name, inputs, outputs in KERNELS:
        f = ca.Function(f"arm_ca_{name}", [ins[i] for i in inputs], [outs[o] for o, _ in outputs], inputs, [o for o, _ in outputs], {"cse": True})
        functions.append((name, inputs, outputs, f))
    t1 = time.perf_counter()
    cg = ca.CodeGenerator("casadi_arm", {"with_header": False, "with_export": False})
    for *_, f in functions:
        cg.add(f)
    body = cg.dump()
    t2 = time.perf_counter()
    wrappers = ["", "/* The plain wrappers of peers.h: fixed arrays in, fixed arrays out. */", '#include "peers.h"', ""]
    for name, inputs, outputs, f in functions:
        # Every output must be dense (the wrappers pass fixed arrays).
        for k, (_, n) in enumerate(outputs):
            assert f.nnz_out(k) == n, (name, k, f.nnz_out(k), n)
        args = ["&theta" if i == "theta" else i for i in inputs]
        wrappers += [
            signature("casadi", name, inputs, outputs) + " {",
            f"  const casadi_real* arg[{max(f.sz_arg(), len(inputs))}] = {{{', '.join(args)}}};",
            f"  casadi_real* res[{max(f.sz_res(), len(outputs))}] = {{{', '.join(o for o, _ in outputs)}}};",
            f"  casadi_int iw[{max(f.sz_iw(), 1)}];",
            f"  casadi_real w[{max(f.sz_w(), 1)}];",
            f"  arm_ca_{name}(arg, res, iw, w, 0);",
            "}",
            "",
        ]
    src = BANNER.format(what="The driver-arm kernels, generated with CasADi.", tool=f"CasADi {ca.__version__}, SX, Function option cse") + body + "\n".join(wrappers)
    nodes = {name: f.n_nodes() for name, _, _, f in functions}
    return src, {"build": t1 - t0, "codegen": t2 - t1}, nodes


# ---------------------------------------------------------------------------
# SymPy: the same derivation on symbols, sympy.cse per kernel, the C99 printer.


def sympy_exprs(sp):
    p = [sp.Symbol(k) for k in PARAMETERS]
    q = [sp.Symbol(f"q[{i}]") for i in range(8)]
    qd = [sp.Symbol(f"qd[{i}]") for i in range(8)]
    theta = sp.Symbol("theta")
    x, hands, targets = arm(q, p, theta, sp.sin, sp.cos, sp.sqrt)
    X = sp.Matrix(x)
    Cv = sp.Matrix(hands) - sp.Matrix(targets)
    Qd = sp.Matrix(qd)
    T = X.jacobian(q)
    g = (T * Qd).jacobian(q) * Qd
    C_q = Cv.jacobian(q)
    c_conv = (C_q * Qd).jacobian(q) * Qd
    M = T.T * sp.diag(*masses(p)) * T
    J = Cv.jacobian([q[i] for i in FREE])

    def flat(a):  # row-major
        return [a[i, j] for i in range(a.rows) for j in range(a.cols)]

    outs = {"x": list(X), "t": flat(T), "g": list(g), "c": list(Cv), "c_q": flat(C_q), "c_conv": list(c_conv), "m": flat(M), "j": flat(J)}
    return p, outs


def sympy_generate(sp):
    from sympy.printing.c import C99CodePrinter

    sp.core.cache.clear_cache()
    t0 = time.perf_counter()
    params, outs = sympy_exprs(sp)
    t1 = time.perf_counter()
    reduced = {}
    for name, _, outputs in KERNELS:
        exprs = [e for o, _ in outputs for e in outs[o]]
        reduced[name] = sp.cse(exprs, symbols=sp.numbered_symbols("s"))
    t2 = time.perf_counter()
    printer = C99CodePrinter()
    lines = ["", "#include <math.h>", '#include "peers.h"', ""]
    ops = {}
    for name, inputs, outputs in KERNELS:
        temps, exprs = reduced[name]
        used = set()
        for _, e in temps:
            used |= e.free_symbols
        for e in exprs:
            used |= e.free_symbols
        lines.append(signature("sympy", name, inputs, outputs) + " {")
        for k, s in enumerate(params):
            if s in used:
                lines.append(f"  const double {s.name} = p[{k}];")
        for s, e in temps:
            lines.append(f"  const double {s.name} = {printer.doprint(e)};")
        k = 0
        for o, n in outputs:
            for i in range(n):
                lines.append(f"  {o}[{i}] = {printer.doprint(exprs[k])};")
                k += 1
        lines += ["}", ""]
        ops[name] = sp.count_ops([e for _, e in temps] + list(exprs))
    t3 = time.perf_counter()
    src = BANNER.format(what="The driver-arm kernels, generated with SymPy.", tool=f"SymPy {sp.__version__}, sympy.cse, C99CodePrinter") + "\n".join(lines)
    return src, {"derive": t1 - t0, "cse": t2 - t1, "print": t3 - t2}, ops


# ---------------------------------------------------------------------------


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=os.path.join(HERE, "c"))
    ap.add_argument("--check", action="store_true", help="compare with the files in --out instead of writing them")
    ap.add_argument("--repeat", type=int, default=1, help="runs of each generator to time (the median is printed)")
    args = ap.parse_args()

    import casadi as ca
    import sympy as sp

    check_model_file()
    results = {}
    for tool, gen in (("casadi", casadi_generate), ("sympy", sympy_generate)):
        runs = []
        for _ in range(max(args.repeat, 1)):
            src, times, sizes = gen(ca if tool == "casadi" else sp)
            runs.append(times)
        results[tool] = src
        phases = list(runs[0])
        med = {k: statistics.median(r[k] for r in runs) for k in phases}
        total = statistics.median(sum(r.values()) for r in runs)
        what = "nodes" if tool == "casadi" else "ops after cse"
        version = ca.__version__ if tool == "casadi" else sp.__version__
        detail = ", ".join(f"{k} {1e3 * v:.1f} ms" for k, v in med.items())
        print(f"{tool} {version}: {1e3 * total:.1f} ms ({detail}; median of {len(runs)})")
        print(f"  {what}: " + ", ".join(f"{k} {v}" for k, v in sizes.items()))

    stale = []
    for tool, src in results.items():
        path = os.path.join(args.out, f"{tool}_arm.c")
        if args.check:
            with open(path, encoding="utf-8") as f:
                if f.read() != src:
                    stale.append(path)
        else:
            with open(path, "w", encoding="utf-8") as f:
                f.write(src)
            print(f"wrote {os.path.relpath(path, ROOT)} ({len(src)} bytes, {src.count(chr(10))} lines)")
    if stale:
        print("not current: " + ", ".join(stale), file=sys.stderr)
        sys.exit(1)
    if args.check:
        print("the C is current")


if __name__ == "__main__":
    main()
