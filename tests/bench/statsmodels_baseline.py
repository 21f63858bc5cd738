#!/usr/bin/python3
"""Baseline for tests/bench/analysis_bench: a plain QR least-squares fit (statsmodels OLS, method='qr') plus a
Type III ANOVA (one Wald F test per term, which is what anova_lm(typ=3) computes) of the same matrix the C++
benchmark analyses: n = 100,000 runs, k = 8 factors, full quadratic (45 terms), data from the same splitmix64 stream
(tests/bench/bench_data.h). Prints the best wall and CPU seconds over a few repetitions. Also the same fit and ANOVA
of the 17-run seed study (coded, as BM_AnalyzeSeed in analysis_bench.cc): the best CPU time of one run over many.

Run with Debian's /usr/bin/python3 (python3-statsmodels, python3-numpy)."""
import math
import sys
import time

import numpy as np
import statsmodels.api as sm

SEED = 20221005
MASK = (1 << 64) - 1


def splitmix64(seed, count):
    """`count` uniforms in [0, 1) from splitmix64, as bench_data.h's SplitMix64::Uniform."""
    state = seed
    out = np.empty(count)
    for i in range(count):
        state = (state + 0x9E3779B97F4A7C15) & MASK
        z = state
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK
        z ^= z >> 31
        out[i] = (z >> 11) * 2.0**-53
    return out


def data(n, k):
    u = splitmix64(SEED, n * (k + 2)).reshape(n, k + 2)
    x = 2.0 * u[:, :k] - 1.0
    noise = np.sqrt(-2.0 * np.log(1.0 - u[:, k])) * np.cos(2.0 * math.pi * u[:, k + 1])
    y = 50.0 + x @ np.arange(1, k + 1) - 0.5 * (x * x) @ np.arange(1, k + 1)
    for i in range(k):
        for j in range(i + 1, k):
            y += (0.5 if (i + j) % 2 == 0 else -0.5) * x[:, i] * x[:, j]
    return x, y + noise


def model_matrix(x):
    """Intercept, A..H, AB..GH, A^2..H^2 (Design-Expert order, as core/terms.cc)."""
    n, k = x.shape
    cols = [np.ones(n)] + [x[:, i] for i in range(k)]
    cols += [x[:, i] * x[:, j] for i in range(k) for j in range(i + 1, k)]
    cols += [x[:, i] ** 2 for i in range(k)]
    return np.column_stack(cols)


def fit_and_anova(X, y):
    res = sm.OLS(y, X).fit(method="qr")
    p = X.shape[1]
    rows = []
    for j in range(1, p):  # Type III: one F test per term, all other terms kept
        r = np.zeros((1, p))
        r[0, j] = 1.0
        t = res.f_test(r)
        rows.append((float(np.squeeze(t.fvalue)), float(t.pvalue)))
    return res, rows


# The seed study's 17 runs in coded units and their results (JIA et al., Trans. CSAM 2022, Table 2), as analysis_bench.
SEED_RUNS = [(-1, -1, 0, 58), (1, -1, 0, 62), (-1, 1, 0, 30), (1, 1, 0, 71), (-1, 0, -1, 56), (1, 0, -1, 72),
             (-1, 0, 1, 52), (1, 0, 1, 44), (0, -1, -1, 74), (0, 1, -1, 44), (0, -1, 1, 38), (0, 1, 1, 62),
             (0, 0, 0, 45), (0, 0, 0, 35), (0, 0, 0, 38), (0, 0, 0, 37), (0, 0, 0, 49)]
SEED_REPS = 300


def seed_cpu_seconds():
    runs = np.array(SEED_RUNS, dtype=float)
    best = float("inf")
    for _ in range(SEED_REPS):
        c0 = time.process_time_ns()
        fit_and_anova(model_matrix(runs[:, :3]), runs[:, 3])
        best = min(best, (time.process_time_ns() - c0) * 1e-9)
    return best


def main():
    print(f"statsmodels_seed_cpu_seconds {seed_cpu_seconds():.9f}")
    n, k = 100000, 8
    reps = int(sys.argv[1]) if len(sys.argv) > 1 else 3
    x, y = data(n, k)
    best_wall = best_cpu = float("inf")
    for _ in range(reps):
        w0, c0 = time.perf_counter(), time.process_time()
        X = model_matrix(x)
        res, rows = fit_and_anova(X, y)
        best_wall = min(best_wall, time.perf_counter() - w0)
        best_cpu = min(best_cpu, time.process_time() - c0)
    print(f"statsmodels n={n} k={k} terms={X.shape[1]} r2={res.rsquared:.9f} intercept={res.params[0]:.9f} "
          f"F_A={rows[0][0]:.6f}")
    print(f"statsmodels_wall_seconds {best_wall:.6f}")
    print(f"statsmodels_cpu_seconds {best_cpu:.6f}")


if __name__ == "__main__":
    main()
