#!/usr/bin/env python3
"""Polygon worlds in the plane, decided by `chainsynth check` and re-checked.

Instances come from `chainsynth gen --shapes rotated-boxes|polygons` (the
benchmark's counts and distributions, shapes turned or drawn as convex
polygons), with extra obstacles added here: walls across Y at a random
angle, split in two pieces that touch exactly (gap 0: the second piece's
cut is the first's row negated) or leave a gap of 1e-2; and in a third of
the instances the start is moved onto the boundary of Y. Tasks are the
benchmark's G !obstacles & G F goal_i.

For each: the answer and its decision time (`check --json`), the
certificate re-checked by `chainsynth verify` (for UNREALIZABLE it is
re-decided on verify's own arrangement of all the polygons' lines, an
independent oracle), and for REALIZABLE a synthesized run that must verify
(`synth` exits 10 only then). Prints a table per shape kind and the
decision time against the number of facets (rows of H over all polygons).

    python3 benches/polygons.py [--count N] [--obstacles LO HI] [--seed S] [--dims 2|3]

With --dims 3 the worlds are in space (rotated boxes, random polyhedra,
walls as slabs cut in two) and are decided on the adaptive refinement;
no exact oracle exists there, so the check is verify's: a polyline
witness re-read exactly, a cover refutation re-decided on verify's own
classification of the boxes.
"""
import argparse, json, math, os, random, statistics, subprocess, sys, tempfile, time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BIN = os.path.join(ROOT, "target", "release", "chainsynth")


def run(args):
    return subprocess.run([BIN] + args, capture_output=True, text=True)


def wall(rng, gap):
    """Two pieces of a wall through a random point at a random angle."""
    cx, cy, angle, width = rng.uniform(-8, 8), rng.uniform(-8, 8), rng.uniform(0, math.pi), 0.2
    s, c = math.sin(angle), math.cos(angle)
    n, t = (-s, c), (c, s)
    at = lambda d: d[0] * cx + d[1] * cy
    low, high, cut = at(n) - width / 2, at(n) + width / 2, at(t)
    strip_h, strip_k = [[n[0], n[1]], [-n[0], -n[1]]], [high, -low]
    first = {"H": strip_h + [[t[0], t[1]], [-t[0], -t[1]]], "K": strip_k + [cut, 40.0 - cut]}
    second = {"H": strip_h + [[-t[0], -t[1]], [t[0], t[1]]], "K": strip_k + [-(cut + gap), cut + 40.0]}
    return [first, second]


def wall3(rng, gap):
    """A wall in space: a slab of width 0.2 through a random point with a
    random unit normal n, cut in two along a plane of normal t (orthogonal
    to n), bounded beyond Y along the third direction n x t."""
    def unit(v):
        m = math.sqrt(sum(x * x for x in v))
        return [x / m for x in v]
    c = [rng.uniform(-8, 8) for _ in range(3)]
    n = unit([rng.gauss(0, 1) for _ in range(3)])
    r = [rng.gauss(0, 1) for _ in range(3)]
    dot = sum(a * b for a, b in zip(r, n))
    t = unit([a - dot * b for a, b in zip(r, n)])
    w = [n[1] * t[2] - n[2] * t[1], n[2] * t[0] - n[0] * t[2], n[0] * t[1] - n[1] * t[0]]
    at = lambda d: sum(a * b for a, b in zip(d, c))
    neg = lambda d: [-x for x in d]
    low, high, cut = at(n) - 0.1, at(n) + 0.1, at(t)
    strip_h, strip_k = [n, neg(n), w, neg(w)], [high, -low, at(w) + 40, 40 - at(w)]
    first = {"H": strip_h + [t, neg(t)], "K": strip_k + [cut, 40.0 - cut]}
    second = {"H": strip_h + [neg(t), t], "K": strip_k + [-(cut + gap), cut + 40.0]}
    return [first, second]


def facets(inst):
    return sum(len(p["H"]) for p in [inst["Y"]] + inst["goals"] + inst["obstacles"])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--count", type=int, default=40)
    ap.add_argument("--obstacles", type=int, nargs=2, default=[0, 8])
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--dims", type=int, default=2, choices=[2, 3])
    ap.add_argument("--walls", type=int, default=2, help="most split walls added to a world")
    args = ap.parse_args()
    rng = random.Random(args.seed)
    rows, by_facets = [], []
    with tempfile.TemporaryDirectory() as tmp:
        for shapes in ["rotated-boxes", "polygons"]:
            out = os.path.join(tmp, shapes)
            gen = run(["gen", "--output-dim-bounds", str(args.dims), str(args.dims), "--number-integrators-bounds", "1", "2",
                       "--number-goals-bounds", "1", "4", "--number-obstacles-bounds", *map(str, args.obstacles),
                       "--period-bounds", "0.05", "0.05", "--shapes", shapes,
                       "--seed", str(args.seed), "--count", str(args.count), "--out", out])
            if gen.returncode != 0:
                sys.exit(gen.stderr)
            tally = dict(n=0, realizable=0, unrealizable=0, unknown=0, valid=0, runs=0, verified=0,
                         ms=[], verify_ms=[])
            for name in sorted(os.listdir(out)):
                path = os.path.join(out, name)
                inst = json.load(open(path))
                gaps = []
                for k in range(rng.choice(list(range(args.walls + 1)))):
                    make = wall if args.dims == 2 else wall3
                    gaps.append(rng.choice([0.0, 1e-2]))
                    for piece, p in zip("ab", make(rng, gaps[-1])):
                        inst["obstacles"].append({"label": f"wall_{k}{piece}", **p})
                if rng.random() < 1 / 3:
                    inst["Xinit"][rng.randrange(args.dims)] = rng.choice([-10.0, 10.0])
                json.dump(inst, open(path, "w"))
                cert = path + ".cert"
                checked = run(["check", path, "--json", "--certificate", cert])
                if not checked.stdout.startswith("{"):
                    sys.exit(f"{path}: {checked.stderr}")
                answer = json.loads(checked.stdout)
                verdict = answer["verdict"]
                tally["n"] += 1
                tally[verdict.lower()] += 1
                if verdict == "UNKNOWN":
                    print(f"UNKNOWN {name} (wall gaps {gaps}): {answer['reason']}", file=sys.stderr)
                tally["ms"].append(answer["seconds"] * 1e3)
                by_facets.append((facets(inst), answer["seconds"] * 1e3, shapes))
                if verdict != "UNKNOWN":
                    t = time.perf_counter()
                    v = run(["verify", path, cert])
                    tally["verify_ms"].append((time.perf_counter() - t) * 1e3)
                    tally["valid"] += v.stdout.startswith("VALID")
                    if not v.stdout.startswith("VALID"):
                        print(f"not VALID: {path}: {v.stdout.strip()}", file=sys.stderr)
                if verdict == "REALIZABLE":
                    tally["runs"] += 1
                    s = run(["synth", path])
                    tally["verified"] += s.returncode == 10
                    if s.returncode != 10:
                        print(f"run not verified: {path}: {s.stdout.strip().splitlines()[-1]}", file=sys.stderr)
            rows.append((shapes, tally))
    print(f"{'shapes':<14} {'n':>4} {'real':>5} {'unreal':>6} {'unknown':>7} {'valid':>6} {'runs ok':>8} "
          f"{'median ms':>10} {'max ms':>8} {'verify ms':>10}")
    for shapes, t in rows:
        decided = t["realizable"] + t["unrealizable"]
        print(f"{shapes:<14} {t['n']:>4} {t['realizable']:>5} {t['unrealizable']:>6} {t['unknown']:>7} "
              f"{t['valid']:>3}/{decided:<3}{t['verified']:>4}/{t['runs']:<4}"
              f"{statistics.median(t['ms']):>9.2f} {max(t['ms']):>8.1f} {statistics.median(t['verify_ms'] or [0]):>10.1f}")
    print("\ndecision time against facets (rows of H over Y, goals and obstacles)")
    print(f"{'facets':>10} {'n':>4} {'median ms':>10} {'max ms':>8}")
    buckets = {}
    for f, ms, _ in by_facets:
        buckets.setdefault(10 * (f // 10), []).append(ms)
    for b in sorted(buckets):
        v = buckets[b]
        print(f"{b:>4}-{b + 9:<5} {len(v):>4} {statistics.median(v):>10.2f} {max(v):>8.1f}")


if __name__ == "__main__":
    main()
