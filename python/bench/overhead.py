"""What a call from Python costs beyond the Rust it runs, measured side by side in one process.

    python python/bench/overhead.py        (after `pip install ./python`)

Prints, per state: the kernels called in a Rust loop (`Arm._time_kernels`, no
Python between calls), one `Arm.evaluate` call from Python (argument checks,
the copy out of NumPy, the GIL released and taken back, eleven new arrays),
one with only C_q, and `Arm.evaluate_batch` over 10⁴ states (new arrays, the
arrays of the last call, only the Jacobians). Each figure is the
median of 15 rounds, the spread is the rounds' lowest and highest; the machine is noisy,
so the ratios within one run are what to quote.
"""

import statistics
import time

import numpy as np

import driver_arm as da

ROUNDS = 15


def per_call(f, n):
    """Median, lowest and highest seconds per call of f() over ROUNDS rounds of n calls."""
    times = []
    for _ in range(ROUNDS):
        start = time.perf_counter()
        for _ in range(n):
            f()
        times.append((time.perf_counter() - start) / n)
    return statistics.median(times), min(times), max(times)


def main():
    arm = da.Arm()
    q = arm.posture(10.0)
    qdot = np.zeros(8)
    theta = np.radians(10.0)
    rng = np.random.default_rng(1)
    n = 10_000
    qs = q + 0.05 * rng.standard_normal((n, 8))
    thetas = np.full(n, theta)

    rust = [arm._time_kernels(q, theta, 20_000) / 20_000 for _ in range(ROUNDS)]
    rust = (statistics.median(rust), min(rust), max(rust))
    single = per_call(lambda: arm.evaluate(q, qdot, theta), 20_000)
    batch = tuple(t / n for t in per_call(lambda: arm.evaluate_batch(qs, thetas), 3))
    out = arm.evaluate_batch(qs, thetas)
    into = tuple(t / n for t in per_call(lambda: arm.evaluate_batch(qs, thetas, out=out), 3))
    jacobians = tuple(t / n for t in per_call(lambda: arm.evaluate_batch(qs, thetas, keys=["T", "C_q"]), 3))
    few = per_call(lambda: arm.evaluate(q, qdot, theta, keys=["C_q"]), 20_000)

    def line(name, t):
        print(f"{name:<46} {t[0] * 1e9:9.0f} ns  ({t[1] * 1e9:.0f}…{t[2] * 1e9:.0f})  {t[0] / rust[0]:6.2f}× the Rust loop")

    print(f"driver_arm {da.__version__}, numpy {np.__version__}; per state, median of {ROUNDS} rounds (lowest…highest)")
    line("kernels in a Rust loop (Arm._time_kernels)", rust)
    line("Arm.evaluate from Python, one state a call", single)
    line("Arm.evaluate, keys=['C_q']", few)
    line(f"Arm.evaluate_batch, {n} states a call", batch)
    line(f"  the same into the arrays of the last call (out=)", into)
    line(f"  only T and C_q (keys=)", jacobians)
    print(f"Python's overhead of one evaluate call: {(single[0] - rust[0]) * 1e9:.0f} ns")


if __name__ == "__main__":
    main()
