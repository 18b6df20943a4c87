#!/usr/bin/env python3
"""Median first cycle / lower bound against the chain's order r, as an SVG.

Reads the per-instance rows the synth bench writes with SYNTH_DETAIL, one
file per labelled run, and draws one line per (run, set):

    SYNTH_DETAIL=after.tsv CHAINSYNTH_SHARED=../shared cargo bench --bench synth
    python3 benches/ratio_by_order.py -o ratio.svg before=before.tsv after=after.tsv

Prints the table it draws.
"""

import argparse
import csv
import statistics
from collections import defaultdict

SETS = ["mc-small", "dense", "scale-order"]
COLOURS = {"mc-small": "#1f77b4", "dense": "#2ca02c", "scale-order": "#d62728"}
DASHES = ["6,4", ""]  # the first run dashed, the last solid


def medians(path):
    """Per (set, order), the median ratio over instances with a bound > 0."""
    ratios = defaultdict(list)
    with open(path) as f:
        for row in csv.DictReader(f, delimiter="\t"):
            bound = float(row["bound"])
            if row["set"] in SETS and bound > 0:
                ratios[(row["set"], int(row["order"]))].append(float(row["first"]) / bound)
    return {k: (statistics.median(v), len(v)) for k, v in ratios.items()}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", help="LABEL=FILE.tsv, oldest first")
    parser.add_argument("-o", "--output", required=True, help="SVG to write")
    args = parser.parse_args()
    runs = []
    for run in args.runs:
        label, _, path = run.partition("=")
        if not path:
            parser.error(f"{run}: expected LABEL=FILE.tsv")
        runs.append((label, medians(path)))

    orders = sorted({r for _, m in runs for (_, r) in m})
    top = max(v for _, m in runs for v, _ in m.values())
    top = max(2.0, float(int(top) + 1))
    width, height, left, right, upper, lower = 640, 380, 56, 170, 36, 44
    plot_w, plot_h = width - left - right, height - upper - lower

    def x(r):
        span = max(orders) - min(orders) or 1
        return left + (r - min(orders)) / span * plot_w

    def y(v):
        return upper + plot_h - v / top * plot_h

    out = [
        f"<svg xmlns='http://www.w3.org/2000/svg' width='{width}' height='{height}' "
        "font-family='sans-serif' font-size='11'>",
        "<rect width='100%' height='100%' fill='white'/>",
        f"<text x='{left + plot_w / 2}' y='20' text-anchor='middle' font-size='13'>"
        "median first cycle / lower bound, by order r</text>",
    ]
    step = 1 if top <= 8 else 2
    for v in range(0, int(top) + 1, step):
        out.append(
            f"<line x1='{left}' y1='{y(v)}' x2='{left + plot_w}' y2='{y(v)}' stroke='#ddd'/>"
            f"<text x='{left - 6}' y='{y(v) + 4}' text-anchor='end'>{v}</text>"
        )
    for r in orders:
        out.append(f"<text x='{x(r)}' y='{upper + plot_h + 16}' text-anchor='middle'>{r}</text>")
    out.append(
        f"<text x='{left + plot_w / 2}' y='{height - 8}' text-anchor='middle'>order r</text>"
        f"<line x1='{left}' y1='{upper + plot_h}' x2='{left + plot_w}' y2='{upper + plot_h}' stroke='black'/>"
        f"<line x1='{left}' y1='{upper}' x2='{left}' y2='{upper + plot_h}' stroke='black'/>"
    )
    legend_y = upper + 6
    print(f"{'run':<10} {'set':<12} " + " ".join(f"{'r=' + str(r):>6}" for r in orders))
    for i, (label, m) in enumerate(runs):
        dash = DASHES[-1] if i == len(runs) - 1 else DASHES[0]
        for s in SETS:
            points = [(r, m[(s, r)][0]) for r in orders if (s, r) in m]
            if not points:
                continue
            cells = [f"{m[(s, r)][0]:6.2f}" if (s, r) in m else f"{'-':>6}" for r in orders]
            print(f"{label:<10} {s:<12} " + " ".join(cells))
            path = " ".join(f"{x(r):.1f},{y(v):.1f}" for r, v in points)
            out.append(
                f"<polyline points='{path}' fill='none' stroke='{COLOURS[s]}' "
                f"stroke-width='2' stroke-dasharray='{dash}'/>"
            )
            for r, v in points:
                out.append(f"<circle cx='{x(r):.1f}' cy='{y(v):.1f}' r='3' fill='{COLOURS[s]}'/>")
            lx = left + plot_w + 14
            out.append(
                f"<line x1='{lx}' y1='{legend_y}' x2='{lx + 24}' y2='{legend_y}' "
                f"stroke='{COLOURS[s]}' stroke-width='2' stroke-dasharray='{dash}'/>"
                f"<text x='{lx + 30}' y='{legend_y + 4}'>{s} ({label})</text>"
            )
            legend_y += 16
    out.append("</svg>")
    with open(args.output, "w") as f:
        f.write("\n".join(out) + "\n")


if __name__ == "__main__":
    main()
