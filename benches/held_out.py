#!/usr/bin/env python3
"""First cycles on fresh instances of the benchmark's distributions.

usage: held_out.py [--seeds FIRST COUNT] [--dir DIR] [--sets mc-small,dense] BINARY...

The shared instance sets are one draw of 100 seeds each; a median over them
moves with the draw. This script draws others: per set, `chainsynth gen
--conf benches/results/trialconf-SET-*.json --seed S` for COUNT seeds from
FIRST (default 1001, 150 for mc-small and 250 for dense, which give about
100 realizable instances each), kept in DIR (default /tmp/held-out) so that
a second run meets the same files. Each is decided with `BINARY check`; the
realizable ones are run with every BINARY in turn, one run at a time (the
corridor search is bound by wall time). Prints one row per instance, then
per binary and set the median ratio of the first cycle (every goal seen,
hold included) to the issue's bound, the count at or below 1.68, the share
within 30 s, the mean hold, and the medians per order.

The issue's bound: from rest, with |u_j| <= umax, an axis moves at most
umax t^r / r! by time t, so the first cycle lasts at least the largest, over
goals and axes, of (r! D / umax)^(1/r), D the distance along that axis from
the start to the goal. Instances whose bound is 0 (the start in every goal)
are left out of the ratios.

Run it twice with the binaries swapped: the machine is shared and noisy.
"""
import argparse
import json
import math
import os
import statistics
import subprocess
import sys

from compare_binaries import first_cycle

HERE = os.path.dirname(os.path.abspath(__file__))
CONFS = {
    "mc-small": ("trialconf-mc-small-300.json", 150),
    "dense": ("trialconf-dense-200.json", 250),
}
REALIZABLE = 10


def issue_bound(instance):
    """(order, bound) of a version-0 instance."""
    dims = len(instance["Y"]["K"]) // 2
    order = len(instance["Xinit"]) // dims
    umax = min(abs(k) for k in instance["U"]["K"])
    bound = 0.0
    for goal in instance["goals"]:
        K = goal["K"]
        for j in range(dims):
            lo, hi, s = -K[2 * j], K[2 * j + 1], instance["Xinit"][j]
            distance = max(lo - s, s - hi, 0.0)
            bound = max(bound, (math.factorial(order) * distance / umax) ** (1.0 / order))
    return order, bound


def instances(binary, name, first, count, root):
    """Paths of the set's fresh instances that `binary` decides realizable."""
    conf = os.path.join(HERE, "results", CONFS[name][0])
    folder = os.path.join(root, name)
    os.makedirs(folder, exist_ok=True)
    for seed in range(first, first + count):
        path = os.path.join(folder, "%d.json" % seed)
        if not os.path.exists(path):
            made = subprocess.run(
                [binary, "gen", "--conf", conf, "--seed", str(seed)],
                capture_output=True, text=True, check=True,
            )
            with open(path, "w") as f:
                f.write(made.stdout)
        if subprocess.run([binary, "check", path], capture_output=True).returncode == REALIZABLE:
            yield seed, path


def summary(rows, column):
    ratios = [r["runs"][column][0] / r["bound"] for r in rows if r["bound"] > 0]
    by_order = {}
    for r in rows:
        if r["bound"] > 0:
            by_order.setdefault(r["order"], []).append(r["runs"][column][0] / r["bound"])
    within = sum(1 for r in rows if r["runs"][column][0] <= 30.0)
    verified = sum(1 for r in rows if r["runs"][column][2])
    return "n %d, verified %d, median ratio %.3f (%d at or below 1.68), within 30 s %.1f%%, mean hold %.2f s; by order %s" % (
        len(rows),
        verified,
        statistics.median(ratios),
        sum(1 for q in ratios if q <= 1.68),
        100.0 * within / len(rows),
        statistics.mean(r["runs"][column][1] for r in rows),
        ", ".join(
            "r%d %.2f (%d)" % (o, statistics.median(v), len(v)) for o, v in sorted(by_order.items())
        ),
    )


def main():
    parser = argparse.ArgumentParser(usage=__doc__)
    parser.add_argument("binaries", nargs="+")
    parser.add_argument("--seeds", nargs=2, type=int, metavar=("FIRST", "COUNT"))
    parser.add_argument("--dir", default="/tmp/held-out")
    parser.add_argument("--sets", default="mc-small,dense")
    args = parser.parse_args()
    rows = []
    for name in args.sets.split(","):
        first, count = args.seeds or (1001, CONFS[name][1])
        for seed, path in instances(args.binaries[0], name, first, count, args.dir):
            order, bound = issue_bound(json.load(open(path)))
            runs = [first_cycle(b, path) for b in args.binaries]
            rows.append({"set": name, "order": order, "bound": bound, "runs": runs})
            cells = "\t".join(
                "%.2f (hold %.2f)%s" % (s, h, "" if v else " NOT VERIFIED") for s, h, v in runs
            )
            print("%s/%d\tr%d\tbound %.3f\t%s" % (name, seed, order, bound, cells), flush=True)
    for column, binary in enumerate(args.binaries):
        print("\n%s" % binary)
        for name in args.sets.split(","):
            print("  %-9s %s" % (name, summary([r for r in rows if r["set"] == name], column)))
        print("  %-9s %s" % ("together", summary(rows, column)))


if __name__ == "__main__":
    sys.exit(main())
