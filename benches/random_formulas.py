#!/usr/bin/env python3
"""Random formulas: Büchi automaton sizes of chainsynth beside ltl2ba, spin -f and lbt.

Formulas are drawn with a fixed seed (no X; G F U R W-free for spin, whose
syntax lacks W and M): N formulas of a given size over 4 propositions.
Prints the average states and transitions per tool over the formulas all
tools finished within the time limit, and how often chainsynth is no larger
than ltl2ba (built from source: LTL2BA=path/to/ltl2ba, or on PATH).
Usage: benches/random_formulas.py [N] [SIZE]
"""
import os, random, re, shutil, subprocess, sys

N = int(sys.argv[1]) if len(sys.argv) > 1 else 200
SIZE = int(sys.argv[2]) if len(sys.argv) > 2 else 10
LIMIT = 10.0
rng = random.Random(2016)
PROPS = ["p0", "p1", "p2", "p3"]

def formula(size):
    """A random formula as a tree: (op, children...)."""
    if size <= 1:
        return ("ap", rng.choice(PROPS))
    op = rng.choice(["!", "G", "F", "&", "|", "U", "R"])
    if op in "!GF":
        return (op, formula(size - 1))
    left = rng.randint(1, size - 2) if size > 2 else 1
    return (op, formula(left), formula(max(1, size - 1 - left)))

def spot(f):
    if f[0] == "ap":
        return f[1]
    if len(f) == 2:
        return f"{f[0]} ({spot(f[1])})"
    return f"({spot(f[1])}) {f[0]} ({spot(f[2])})"

def spin(f):
    if f[0] == "ap":
        return f[1]
    unary = {"!": "!", "G": "[]", "F": "<>"}
    binary = {"&": "&&", "|": "||", "U": "U", "R": "V"}
    if len(f) == 2:
        return f"{unary[f[0]]} ({spin(f[1])})"
    return f"({spin(f[1])}) {binary[f[0]]} ({spin(f[2])})"

def lbt(f):
    if f[0] == "ap":
        return f[1]
    if len(f) == 2:
        return f"{f[0]} {lbt(f[1])}"
    op = "V" if f[0] == "R" else f[0]  # LBT spells release V
    return f"{op} {lbt(f[1])} {lbt(f[2])}"

def run(cmd, stdin=None):
    try:
        return subprocess.run(cmd, input=stdin, capture_output=True, text=True, timeout=LIMIT).stdout
    except subprocess.TimeoutExpired:
        return None

def sizes_chainsynth(f):
    out = run(["target/release/chainsynth", "translate", spot(f), "--buchi"])
    if out is None:
        return None
    return int(re.search(r"States: (\d+)", out).group(1)), len(re.findall(r"^\[", out, re.M))

def sizes_spin(f):
    out = run(["spin", "-f", spin(f)])
    if out is None or "never" not in out:
        return None
    states = len(re.findall(r"^\w+:", out, re.M))
    edges = len(re.findall(r"^\s*:: ", out, re.M))
    # spin writes an accepting sink as "accept_all: skip" with one implicit edge.
    if "skip" in out:
        edges += out.count("skip")
    return max(states, 1), edges

LTL2BA = os.environ.get("LTL2BA") or shutil.which("ltl2ba")

def sizes_ltl2ba(f):
    out = run([LTL2BA, "-f", spin(f)])
    if out is None or "never" not in out:
        return None
    states = len(re.findall(r"^\w+:", out, re.M))
    edges = len(re.findall(r"^\s*:: ", out, re.M)) + out.count("skip")
    # The empty automaton is written as a never claim with no state.
    return max(states, 1), edges

def sizes_lbt(f):
    out = run(["lbt"], stdin=lbt(f) + "\n")
    if out is None or not out.strip():
        return None
    lines = [l for l in out.splitlines()[1:] if l.strip() and l.strip() != "-1"]
    states = int(out.split()[0])
    return states, max(0, len(lines) - states)

tools = [("chainsynth", sizes_chainsynth)]
if LTL2BA:
    tools.append(("ltl2ba", sizes_ltl2ba))
if shutil.which("spin"):
    tools.append(("spin -f", sizes_spin))
if shutil.which("lbt"):
    tools.append(("lbt", sizes_lbt))
totals = {name: [0, 0, 0] for name, _ in tools}
larger = 0
at_most_ltl2ba = 0
larger_by_two = 0
done = 0
for _ in range(N):
    f = formula(SIZE)
    results = {name: fn(f) for name, fn in tools}
    if any(r is None for r in results.values()):
        continue
    done += 1
    for name, (s, e) in results.items():
        totals[name][0] += s
        totals[name][1] += e
        totals[name][2] = max(totals[name][2], s)
    if "spin -f" in results and results["chainsynth"][0] > results["spin -f"][0]:
        larger += 1
    if "ltl2ba" in results:
        at_most_ltl2ba += results["chainsynth"][0] <= results["ltl2ba"][0]
        larger_by_two += results["chainsynth"][0] >= 2 * results["ltl2ba"][0] and results["chainsynth"][0] > 1
print(f"{done} of {N} random formulas of size {SIZE} finished by every tool within {LIMIT} s")
for name, (s, e, m) in totals.items():
    print(f"  {name:<12} {s / max(done, 1):7.2f} states {e / max(done, 1):8.2f} transitions on average, {m} states at most")
if done and "spin -f" in totals:
    print(f"  chainsynth larger than spin on {larger} formulas")
if done and "ltl2ba" in totals:
    ratio = totals["chainsynth"][0] / max(totals["ltl2ba"][0], 1)
    print(f"  chainsynth at most ltl2ba's size on {at_most_ltl2ba} of {done} ({at_most_ltl2ba / done:.0%}), "
          f"at least twice on {larger_by_two}; mean states {ratio:.2f}x ltl2ba's")
