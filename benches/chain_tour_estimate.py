#!/usr/bin/env python3
"""The fastest first cycle of a chain of any order without obstacles, estimated.

usage: chain_tour_estimate.py INSTANCE.json [--horizon SECONDS] [--grid N]

For a version-0 instance with box goals and a box workspace, the axes are
independent once the samples at which the goals are visited are fixed: per
axis, a linear program (HiGHS, through SciPy) over the inputs of the
benchmark's forward Euler model at the instance's period, with |u_j| <= U's
bound, every sample in the workspace, the visit samples in their goals, and
the chain at rest again within 4 s after the last visit (it must stay in the
workspace). For each order of the goals (one or two goals), the last visit
is found by bisection over the samples, the first over a grid of N points
below it; the earliest over the orders is printed.

What it is: a measure of how far a run is from the best motion when the
obstacles do not matter. What it is not: a proof. The obstacles are
ignored (a bound where they matter, but the run may have to go round
them), the first visit is searched on a grid, and the bisection assumes
that a later last visit is always possible. Up to two goals.

Run it on one instance at a time; each takes a few minutes.
"""
import argparse
import itertools
import json

import numpy as np
from scipy.linalg import toeplitz
from scipy.optimize import linprog

TAIL_SECONDS = 4.0


def boxes(K, dims):
    return [(-K[2 * j], K[2 * j + 1]) for j in range(dims)]


class Chain:
    def __init__(self, instance):
        self.dims = len(instance["Y"]["K"]) // 2
        self.order = len(instance["Xinit"]) // self.dims
        self.dt = instance["period"]
        K = instance["U"]["K"]
        self.umax = [min(K[2 * j], K[2 * j + 1]) for j in range(self.dims)]
        self.workspace = boxes(instance["Y"]["K"], self.dims)
        self.goals = [boxes(g["K"], self.dims) for g in instance["goals"]]
        r, d = self.order, self.dims
        self.x0 = [[instance["Xinit"][i * d + j] for i in range(r)] for j in range(d)]
        self.A = np.eye(r) + self.dt * np.diag(np.ones(r - 1), 1)
        self.B = np.zeros(r)
        self.B[-1] = self.dt
        self.tail = int(TAIL_SECONDS / self.dt)
        self.maps = {}
        self.known = {}

    def powers(self, n):
        """A^k for k = 0..n, and the position row of each sample."""
        if n not in self.maps:
            powers = [np.eye(self.order)]
            for _ in range(n + 1):
                powers.append(self.A @ powers[-1])
            p = np.array([(powers[m] @ self.B)[0] for m in range(n + 1)])
            rows = np.zeros((n + 1, n))
            rows[1:, :] = toeplitz(p[:n], np.zeros(n))
            self.maps[n] = (powers, rows)
        return self.maps[n]

    def axis_feasible(self, j, visits, n):
        """Whether axis j can be at visits' goals at their samples, in n samples."""
        key = (j, tuple(visits), n)
        if key in self.known:
            return self.known[key]
        powers, rows = self.powers(n)
        free = np.array([(powers[k] @ np.array(self.x0[j]))[0] for k in range(n + 1)])
        lo, hi = self.workspace[j]
        a_ub = [rows[1:], -rows[1:]]
        b_ub = [hi - free[1:], free[1:] - lo]
        for k, g in visits:
            glo, ghi = self.goals[g][j]
            a_ub += [rows[k : k + 1], -rows[k : k + 1]]
            b_ub += [np.array([ghi - free[k]]), np.array([free[k] - glo])]
        # At rest at the end: every derivative zero.
        end = powers[n] @ np.array(self.x0[j])
        a_eq = np.array([(powers[n - 1 - i] @ self.B)[1:] for i in range(n)]).T
        result = linprog(
            np.zeros(n),
            A_ub=np.vstack(a_ub),
            b_ub=np.concatenate(b_ub),
            A_eq=a_eq,
            b_eq=-end[1:],
            bounds=[(-self.umax[j], self.umax[j])] * n,
            method="highs",
        )
        self.known[key] = result.status == 0
        return self.known[key]

    def feasible(self, order, samples):
        visits = list(zip(samples, order))
        n = samples[-1] + self.tail
        return all(self.axis_feasible(j, visits, n) for j in range(self.dims))


def earliest(chain, order, horizon, grid):
    """The earliest last visit (samples) of `order` within `horizon`, or None."""

    def visits_by(last):
        if len(order) == 1:
            return chain.feasible(order, [last])
        step = max(1, last // grid)
        return any(chain.feasible(order, [first, last]) for first in range(1, last, step))

    low, high = 0, int(horizon / chain.dt)
    if not visits_by(high):
        return None
    while high - low > 1:
        middle = (low + high) // 2
        if visits_by(middle):
            high = middle
        else:
            low = middle
    return high


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("instance")
    parser.add_argument("--horizon", type=float, default=15.0, help="seconds searched (default 15)")
    parser.add_argument("--grid", type=int, default=40, help="first-visit grid points (default 40)")
    args = parser.parse_args()
    chain = Chain(json.load(open(args.instance)))
    if not 1 <= len(chain.goals) <= 2:
        raise SystemExit("one or two goals only")
    best = None
    for order in itertools.permutations(range(len(chain.goals))):
        last = earliest(chain, order, args.horizon, args.grid)
        shown = "none within %.1f s" % args.horizon if last is None else "%.3f s" % (last * chain.dt)
        print("order %s: every goal seen after %s" % (order, shown), flush=True)
        if last is not None and (best is None or last < best):
            best = last
    if best is not None:
        print("estimate %.3f s" % (best * chain.dt))


if __name__ == "__main__":
    main()
