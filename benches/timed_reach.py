#!/usr/bin/env python3
"""Timed-reach tasks built from benchmark instances, decided by `chainsynth check`.

For each instance (the benchmark's G !obstacles & G F goal_i), two timed tasks
G !obstacles & F[0, T_i] goal_i & ...:
  known  T_i = the first visit of goal_i by a known run: chainsynth's own run
         that stops at every waypoint (`synth --motion stop`), so a run meeting
         every deadline exists;
  short  one goal's deadline 0.9 x its physical bound (from rest an axis moves
         at most umax t^r / r! by t), the others as in `known`: unrealizable.
Prints, per set and kind, how many answers were REALIZABLE / UNREALIZABLE /
UNKNOWN, wrong ones, and the median decision time; every REALIZABLE answer's
run report (check --certificate) and every UNREALIZABLE certificate is
re-checked by `chainsynth verify`.

    python3 benches/timed_reach.py [--shared DIR] [--sets mc-small,dense] [--limit N]
"""
import argparse, json, math, os, re, statistics, subprocess, sys, tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BIN = os.path.join(ROOT, "target", "release", "chainsynth")


def run(args):
    return subprocess.run([BIN] + args, capture_output=True, text=True)


def bound(inst, goal_index):
    """(r! gap_j / umax_j)^(1/r), largest over axes, to goal_index's box."""
    d = len(inst["Y"]["H"][0])
    r = len(inst["Xinit"]) // d
    start = inst["Xinit"][:d]
    goal = inst["goals"][goal_index]
    H, K = goal["H"], goal["K"]
    lo, hi = [None] * d, [None] * d
    for row, k in zip(H, K):
        for j, a in enumerate(row):
            if a > 0:
                hi[j] = k / a
            elif a < 0:
                lo[j] = k / a
    U = inst["U"]
    umax = [0.0] * d
    for row, k in zip(U["H"], U["K"]):
        for j, a in enumerate(row):
            if a != 0:
                umax[j] = max(umax[j], abs(k / a))
    fact = math.factorial(r)
    t = 0.0
    for j in range(d):
        gap = max(lo[j] - start[j], start[j] - hi[j], 0.0)
        t = max(t, (fact * gap / umax[j]) ** (1.0 / r))
    return t


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--shared", default=os.environ.get("CHAINSYNTH_SHARED", os.path.join(ROOT, "..", "shared")))
    ap.add_argument("--sets", default="mc-small,dense")
    ap.add_argument("--limit", type=int, default=40)
    a = ap.parse_args()
    tmp = tempfile.mkdtemp()
    print(f"{'set':<12} {'kind':<6} {'n':>4} {'REAL':>5} {'UNREAL':>6} {'UNK':>4} {'wrong':>5} {'unverified':>10} {'decided':>8} {'median s':>9}")
    for name in a.sets.split(","):
        folder = os.path.join(a.shared, "instances", name)
        files = sorted(f for f in os.listdir(folder) if f.endswith(".json"))[: a.limit]
        rows = {"known": [], "short": []}
        for f in files:
            path = os.path.join(folder, f)
            inst = json.load(open(path))
            text = run(["fmt", path]).stdout
            report = os.path.join(tmp, "stop.json")
            s = run(["synth", path, "--motion", "stop", "-o", report])
            if s.returncode != 10:
                continue
            checked = json.load(open(report))["chainsynth"]["verification"]
            firsts = dict(checked["first_visits"])
            goals = [g["label"] for g in inst["goals"]]
            if not all(g in firsts for g in goals):
                continue
            obstacles = [o["label"] for o in inst["obstacles"]]
            known = {g: math.ceil(firsts[g] * 100 + 1) / 100 for g in goals}
            k = hash(f) % len(goals)
            short = dict(known)
            short[goals[k]] = round(0.9 * bound(inst, k), 3)
            for kind, deadlines in (("known", known), ("short", short)):
                if kind == "short" and short[goals[k]] <= 0:
                    continue
                parts = []
                if obstacles:
                    parts.append("G !(" + " | ".join(obstacles) + ")")
                parts += [f"F[0, {deadlines[g]}] {g}" for g in goals]
                spec = re.sub(r"(?m)^spec .*$", "spec " + " & ".join(parts), text)
                sp = os.path.join(tmp, f"{name}-{f}-{kind}.spec")
                open(sp, "w").write(spec)
                cert = sp + ".cert.json"
                c = run(["check", sp, "--json", "--certificate", cert])
                out = json.loads(c.stdout.splitlines()[0])
                verdict = out["verdict"]
                v = run(["verify", sp, cert]) if verdict != "UNKNOWN" else None
                verified = v is not None and v.returncode == 0
                wrong = (kind == "short" and verdict == "REALIZABLE") or (kind == "known" and verdict == "UNREALIZABLE")
                rows[kind].append((verdict, wrong, verified, out["seconds"]))
        for kind, r in rows.items():
            if not r:
                continue
            count = lambda v: sum(1 for x in r if x[0] == v)
            decided = [x for x in r if x[0] != "UNKNOWN"]
            unverified = sum(1 for x in decided if not x[2])
            print(f"{name:<12} {kind:<6} {len(r):>4} {count('REALIZABLE'):>5} {count('UNREALIZABLE'):>6} {count('UNKNOWN'):>4} "
                  f"{sum(1 for x in r if x[1]):>5} {unverified:>10} {len(decided) / len(r):>8.0%} {statistics.median(x[3] for x in r):>9.3f}")


if __name__ == "__main__":
    sys.exit(main())
