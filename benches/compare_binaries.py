#!/usr/bin/env python3
"""First cycles of chainsynth binaries, side by side, on instance files.

usage: compare_binaries.py OLD NEW INSTANCE.json...

Runs `BINARY synth INSTANCE -o report.json` for each binary and instance,
one at a time (the corridor search is bound by wall time, so runs side by
side slow each other), and reads the run report: the first cycle (every goal
seen, hold included), the hold, and whether the run verified. Prints one row
per instance, then per set (the instance's directory) the median ratio of
the first cycle to the issue's bound, the share within 30 s and the mean
hold, the pooled median of mc-small and dense, and the instances whose
first cycle changed by more than 3%. The bounds are those of
benches/results/synth-detail-round10.tsv (realizable instances only).

Run it twice with the binaries swapped: the machine is shared and noisy.
"""
import csv
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
BOUNDS = os.path.join(HERE, "results", "synth-detail-round10.tsv")


def first_cycle(binary, instance):
    """(first cycle, hold, verified) of one run; nan when none."""
    with tempfile.TemporaryDirectory() as d:
        out = os.path.join(d, "report.json")
        subprocess.run([binary, "synth", instance, "-o", out], capture_output=True)
        try:
            report = json.load(open(out))["chainsynth"]
        except (OSError, ValueError, KeyError):
            return math.nan, 0.0, False
    check = report.get("verification") or {}
    seen = (check.get("all_visited_at") or [math.nan])[0]
    hold = report.get("hold_steps", 0) * report["dt"]
    verified = report.get("failure") is None and bool(check.get("formula_holds"))
    return seen, hold, verified


def main():
    if len(sys.argv) < 4:
        sys.exit(__doc__)
    binaries, instances = sys.argv[1:3], sys.argv[3:]
    rows = {(r["set"], r["file"]): r for r in csv.DictReader(open(BOUNDS), delimiter="\t")}
    results = {}
    for instance in instances:
        key = (os.path.basename(os.path.dirname(instance)), os.path.basename(instance))
        runs = [first_cycle(b, instance) for b in binaries]
        results[key] = runs
        cells = "\t".join(
            "%.2f (hold %.2f)%s" % (s, h, "" if v else " NOT VERIFIED") for s, h, v in runs
        )
        print("%s/%s\t%s" % (key[0], key[1], cells), flush=True)
    for i, binary in enumerate(binaries):
        sets = {}
        for key, runs in results.items():
            bound = float(rows.get(key, {}).get("bound") or 0)
            seen, hold, _ = runs[i]
            if bound > 0 and seen == seen:
                sets.setdefault(key[0], []).append((seen / bound, seen, hold))
        parts = [
            "%s median %.3f, within 30 s %.0f%%, mean hold %.2f s"
            % (
                name,
                statistics.median(r[0] for r in found),
                100 * sum(r[1] <= 30 for r in found) / len(found),
                statistics.mean(r[2] for r in found),
            )
            for name, found in sorted(sets.items())
        ]
        pooled = [r[0] for name in ("mc-small", "dense") for r in sets.get(name, [])]
        if pooled:
            parts.append("mc-small and dense pooled %.3f" % statistics.median(pooled))
        print("%s: %s" % (binary, "; ".join(parts)))
    logs, faster, slower = [], [], []
    for key, runs in results.items():
        (old, _, _), (new, _, _) = runs
        if not (old > 0 and new > 0):
            continue
        logs.append(math.log(new / old))
        order = rows.get(key, {}).get("order", "?")
        line = "%s/%s (r%s) %.2f -> %.2f" % (key[0], key[1], order, old, new)
        if new < 0.97 * old:
            faster.append(line)
        elif new > 1.03 * old:
            slower.append(line)
    if logs:
        print("geometric mean new/old %.4f over %d" % (math.exp(sum(logs) / len(logs)), len(logs)))
    print("faster by more than 3%%: %d\n  %s" % (len(faster), "\n  ".join(faster)))
    print("slower by more than 3%%: %d\n  %s" % (len(slower), "\n  ".join(slower)))


if __name__ == "__main__":
    main()
