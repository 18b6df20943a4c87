#!/usr/bin/env python3
"""Side-by-side LTL-to-Büchi comparison: chainsynth, ltl2ba, spin -f and lbt.

Needs `cargo build --release` and, for the other columns, ltl2ba 1.1 built
from source (LTL2BA=path/to/ltl2ba, or on PATH) and Debian's `spin` and
`lbt` packages. Prints states, transitions and wall time per formula; a tool
that exceeds the time limit shows `timeout`. Usage: benches/compare_translators.py [LIMIT_SECONDS]
"""
import os, re, shutil, subprocess, sys, time

LIMIT = float(sys.argv[1]) if len(sys.argv) > 1 else 20.0
CHAINSYNTH = "target/release/chainsynth"

def families():
    for k in [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]:
        g = [f"g{i}" for i in range(1, k + 1)]
        yield ("surveillance", k,
               "G !o & " + " & ".join(f"G F {x}" for x in g),
               "[] !o && " + " && ".join(f"[] <> {x}" for x in g),
               nest("&", ["G ! o"] + [f"G F {x}" for x in g]))
    for k in [5, 10, 20]:
        yield ("sequence", k, seq(k, "F", "&"), seq(k, "<>", "&&"), seq_prefix(k))
    for k in [5, 10]:
        spot = " & ".join([f"(!g{i+1} U g{i})" for i in range(1, k)] + [f"F g{k}"])
        spin = " && ".join([f"(!g{i+1} U g{i})" for i in range(1, k)] + [f"<> g{k}"])
        lbt = nest("&", [f"U ! g{i+1} g{i}" for i in range(1, k)] + [f"F g{k}"])
        yield ("ordered", k, spot, spin, lbt)
    for k in [4, 6, 8, 9, 10]:
        # The strict patrol: g1 infinitely often, and each g_i held, then
        # left, before g_{i+1} comes.
        parts = [f"G (g{i} -> (g{i} U (!g{i} U g{i+1})))" for i in range(1, k)]
        spot = " & ".join(["G F g1"] + parts)
        spin = " && ".join(["[] <> g1"] + [p.replace("G (", "[] (") for p in parts])
        lbt = nest("&", ["G F g1"] + [f"G | ! g{i} U g{i} U ! g{i} g{i+1}" for i in range(1, k)])
        yield ("strict-patrol", k, spot, spin, lbt)

def nest(op, parts):
    out = parts[-1]
    for p in reversed(parts[:-1]):
        out = f"{op} {p} {out}"
    return out

def seq(k, f, a):
    s = f"{f} g{k}"
    for i in range(k - 1, 0, -1):
        s = f"{f} (g{i} {a} {s})"
    return s

def seq_prefix(k):
    s = f"F g{k}"
    for i in range(k - 1, 0, -1):
        s = f"F & g{i} {s}"
    return s

def run(cmd, stdin=None):
    start = time.perf_counter()
    try:
        out = subprocess.run(cmd, input=stdin, capture_output=True, text=True, timeout=LIMIT).stdout
    except subprocess.TimeoutExpired:
        return None, LIMIT
    return out, time.perf_counter() - start

def chainsynth(formula):
    out, t = run([CHAINSYNTH, "translate", formula, "--buchi"])
    if out is None:
        return "timeout"
    states = int(re.search(r"States: (\d+)", out).group(1))
    edges = len(re.findall(r"^\[", out, re.M))
    return f"{states}/{edges}/{t*1e3:.0f}ms"

LTL2BA = os.environ.get("LTL2BA") or shutil.which("ltl2ba")

def ltl2ba(formula):
    if not LTL2BA:
        return "n/a"
    out, t = run([LTL2BA, "-f", formula])
    if out is None:
        return "timeout"
    states = len(re.findall(r"^\w+:", out, re.M))
    edges = len(re.findall(r"^\s*:: ", out, re.M)) + out.count("skip")
    return f"{states}/{edges}/{t*1e3:.0f}ms"

def spin(formula):
    if not shutil.which("spin"):
        return "n/a"
    out, t = run(["spin", "-f", formula])
    if out is None:
        return "timeout"
    states = len(re.findall(r"^\w+:", out, re.M))
    edges = len(re.findall(r"^\s*:: ", out, re.M))
    return f"{states}/{edges}/{t*1e3:.0f}ms"

def lbt(formula):
    if not shutil.which("lbt"):
        return "n/a"
    # lbt names propositions p0, p1, ...
    formula = re.sub(r"\bg(\d+)\b", r"p\1", re.sub(r"\bo\b", "p0", formula))
    out, t = run(["lbt"], stdin=formula + "\n")
    if out is None:
        return "timeout"
    header = out.split()
    states = int(header[0]) if header else 0
    lines = [l for l in out.splitlines()[1:] if l.strip() and l.strip() != "-1"]
    edges = max(0, len(lines) - states)
    return f"{states}/{edges}/{t*1e3:.0f}ms"

print(f"{'family':<13} {'k':>3}  {'chainsynth (states/edges/time)':>32} {'ltl2ba':>22} {'spin -f':>22} {'lbt':>22}")
dead = {"ltl2ba": set(), "spin": set(), "lbt": set()}
for name, k, spot, spin_f, lbt_f in families():
    cols = [chainsynth(spot)]
    for tool, f, fn in [("ltl2ba", spin_f, ltl2ba), ("spin", spin_f, spin), ("lbt", lbt_f, lbt)]:
        if name in dead[tool]:
            cols.append("timeout")
            continue
        r = fn(f)
        if r == "timeout":
            dead[tool].add(name)
        cols.append(r)
    print(f"{name:<13} {k:>3}  {cols[0]:>32} {cols[1]:>22} {cols[2]:>22} {cols[3]:>22}")
