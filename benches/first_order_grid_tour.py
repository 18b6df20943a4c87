#!/usr/bin/env python3
"""The fastest first-order tour of an instance's goals on a grid, around its obstacles.

For order 1 the velocity is the input, |u_j| <= umax_j, so a path's time is the
sum over its segments of the largest per-axis displacement / umax_j. This
script restricts paths to a lattice of spacing H (moves to any of the 3^d - 1
neighbours, each kept when both ends and its middle miss every obstacle's
interior) and finds, over every visiting order, the fastest path from the start
that touches every goal: per order, a Dijkstra per goal, seeded with the times
at which the goal's lattice points were reached (so a visit is entered and left
at the same point). Orders are searched depth first, a prefix's time bounding
its completions.

It is an estimate, not a bound: a lattice path is one feasible path (up to the
middle-point test), so the figure is at least the true optimum less the
lattice's rounding, and a run that matches it is as fast as the lattice's best.
`first_order_tour_bound.py` gives the proven bound without obstacles.

Needs numpy and scipy (e.g. in a venv: `pip install numpy scipy`).

    python3 benches/first_order_grid_tour.py INSTANCE.json [H]

Memory and time grow as (20 / H)^d: H = 0.1 suits 2-D worlds, 0.25 to 0.4
3-D ones. A goal with no lattice point (thinner than H) is reported.
"""
import itertools
import json
import sys

import numpy as np
from scipy.sparse import coo_matrix, csr_matrix, hstack, vstack
from scipy.sparse.csgraph import dijkstra


def boxes(regions):
    """(lo, hi) per region of H = [-e_1, e_1, -e_2, e_2, ...] rows."""
    out = []
    for r in regions:
        k = r["K"]
        d = len(k) // 2
        out.append((np.array([-k[2 * j] for j in range(d)]), np.array([k[2 * j + 1] for j in range(d)])))
    return out


def main():
    instance = json.load(open(sys.argv[1]))
    h = float(sys.argv[2]) if len(sys.argv) > 2 else 0.1
    (w_lo, w_hi), = boxes([instance["Y"]])
    (_, umax), = boxes([instance["U"]])
    d = len(w_lo)
    obstacles = boxes(instance["obstacles"])
    goals = boxes(instance["goals"])
    axes = [np.arange(w_lo[j], w_hi[j] + 1e-9, h) for j in range(d)]
    shape = [len(a) for a in axes]
    grid = np.stack(np.meshgrid(*axes, indexing="ij"), -1).reshape(-1, d)

    def misses(points):
        free = np.ones(len(points), bool)
        for lo, hi in obstacles:
            free &= ~np.all((points > lo) & (points < hi), 1)
        return free

    free = misses(grid)
    index = np.arange(len(grid)).reshape(shape)
    rows, cols, times = [], [], []
    for move in itertools.product([-1, 0, 1], repeat=d):
        if not any(move):
            continue
        a = index[tuple(slice(max(0, -m), s - max(0, m)) for m, s in zip(move, shape))].ravel()
        b = index[tuple(slice(max(0, m), s - max(0, -m)) for m, s in zip(move, shape))].ravel()
        ok = free[a] & free[b] & misses((grid[a] + grid[b]) / 2)
        rows.append(a[ok])
        cols.append(b[ok])
        times.append(np.full(ok.sum(), max(abs(m) * h / umax[j] for j, m in enumerate(move))))
    n = len(grid)
    graph = coo_matrix((np.concatenate(times), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n)).tocsr()
    start = np.array(instance["Xinit"][:d])
    source = int(np.argmin(np.abs(grid - start).max(1) + 1e9 * ~free))
    inside = [np.where(free & np.all((grid >= lo - 1e-9) & (grid <= hi + 1e-9), 1))[0] for lo, hi in goals]
    for g, points in enumerate(inside):
        if len(points) == 0:
            print(f"{sys.argv[1]}: goal {g} has no lattice point at H = {h}; try a finer one")
            return

    def from_seeds(seeds):
        # A super-source joined to every seeded point by its time.
        reached = np.isfinite(seeds)
        base = seeds[reached].min()
        top = csr_matrix((seeds[reached] - base + 1e-12, (np.zeros(reached.sum(), int), np.where(reached)[0])), shape=(1, n + 1))
        extended = vstack([hstack([graph, csr_matrix((n, 1))]), top]).tocsr()
        return dijkstra(extended, indices=n)[:n] + base

    best = [np.inf, None]

    def search(times, left, prefix):
        for g in left:
            seeds = np.full(n, np.inf)
            seeds[inside[g]] = times[inside[g]]
            reached = seeds[inside[g]].min()
            if reached >= best[0]:
                continue
            if len(left) == 1:
                best[0], best[1] = reached, prefix + [g]
                continue
            search(from_seeds(seeds), [x for x in left if x != g], prefix + [g])

    search(dijkstra(graph, indices=source), list(range(len(goals))), [])
    if best[1] is None:
        print(f"{sys.argv[1]}: some goal is not reachable on the lattice at H = {h}")
    else:
        print(f"{sys.argv[1]}: every goal seen after {best[0]:.2f} s on the lattice H = {h} (order {best[1]})")


if __name__ == "__main__":
    main()
