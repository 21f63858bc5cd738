#!/usr/bin/env python3
"""A machine for `fieldtune tune` (tests/api/tune_e2e_test.py, and the README): one run of the tea-shoot picker,
simulated. Reads the run from stdin as fieldtune tune writes it ({run_id, coded: {omega, theta, lM}, ...}), draws
successes out of 100 picks from the seed paper's fitted quadratic (JIA Jiangming et al., Trans. CSAM 2022, 53(5):
86-92; the same surface as core/ground_truth.cc's "seed" truth):

    phi = 40.80 + 6.625A - 3.125B - 6.25C + 9.25AB - 6.00AC + 13.50BC + 7.975A^2 + 6.475B^2 + 7.225C^2   (percent)

clipped to 0..100 %, with binomial noise seeded by (--seed, run id), and prints {"successes", "attempts", "notes"}.

Options: --seed N (default 16), --sleep S (the machine's time per run, default 0), --hang-after N --marker FILE
(the N+1-th run of this process's machine writes the run id to FILE and then hangs: a machine that dies mid-run),
--count-file FILE (where the runs of this machine are counted; needed with --hang-after).
"""
import argparse
import json
import os
import random
import sys
import time

ATTEMPTS = 100


def seed_surface(a, b, c):
    phi = (40.80 + 6.625 * a - 3.125 * b - 6.25 * c + 9.25 * a * b - 6.00 * a * c + 13.50 * b * c
           + 7.975 * a * a + 6.475 * b * b + 7.225 * c * c)
    return min(100.0, max(0.0, phi))


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--seed", type=int, default=16)
    p.add_argument("--sleep", type=float, default=0.0)
    p.add_argument("--hang-after", type=int, default=None)
    p.add_argument("--marker", default=None)
    p.add_argument("--count-file", default=None)
    args = p.parse_args()
    run = json.load(sys.stdin)
    if args.hang_after is not None:
        count = 0
        if os.path.exists(args.count_file):
            with open(args.count_file) as f:
                count = int(f.read() or 0)
        with open(args.count_file, "w") as f:
            f.write(str(count + 1))
        if count >= args.hang_after:
            with open(args.marker, "w") as f:
                f.write(str(run["run_id"]))
            time.sleep(600)
    # Environment and stdin carry the same settings (fieldtune tune's contract).
    for key, value in run["settings"].items():
        assert abs(float(os.environ["FT_" + key]) - value) <= 1e-9 * max(1.0, abs(value)), key
    c = run["coded"]
    rate = seed_surface(c["omega"], c["theta"], c["lM"]) / 100.0
    rng = random.Random(args.seed * 1000003 + int(run["run_id"]))
    successes = sum(1 for _ in range(ATTEMPTS) if rng.random() < rate)
    time.sleep(args.sleep)
    print(json.dumps({"successes": successes, "attempts": ATTEMPTS,
                      "notes": f"simulated: true rate {100 * rate:.2f} %"}))


if __name__ == "__main__":
    main()
