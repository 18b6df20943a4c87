#!/usr/bin/env python3
"""A proven lower bound on the time a first-order chain needs to see every goal.

For order 1 the velocity is the input, |u_j| <= umax_j, so any run that visits
the goals in some order takes at least the sum over its legs of the largest
per-axis displacement / umax_j, whatever the obstacles (they only lengthen
legs). For a fixed order, the least such sum over visit points inside the goal
boxes is a linear program; a depth-first branch and bound over orders (a
prefix's optimum bounds every completion of it, the costs being non-negative)
finds the least over all orders. If it exceeds a trial's duration, no
controller can reach every goal in that trial.

Needs numpy and scipy (not a dependency of the crate; e.g. in a venv:
`pip install numpy scipy`).

    python3 benches/first_order_tour_bound.py INSTANCE.json ...
    python3 benches/first_order_tour_bound.py --campaign DATA.json --trials 198,208

Prints per instance the bound in seconds, the order that attains it, and
whether the search finished within --seconds (otherwise the figure is only an
upper bound on the bound, and says so).
"""
import argparse
import json
import time

import numpy as np
from scipy.optimize import linprog


def axes(instance):
    return len(instance["Y"]["K"]) // 2


def order_of(instance):
    return len(instance["Xinit"]) // axes(instance)


class Tour:
    def __init__(self, instance):
        n = axes(instance)
        self.n = n
        self.start = np.array(instance["Xinit"][:n], dtype=float)
        k = instance["U"]["K"]
        # The largest speed on each axis, either way: a bound for any U box.
        self.umax = np.array([max(k[2 * j], k[2 * j + 1]) for j in range(n)], dtype=float)
        self.boxes = [
            (
                np.array([-g["K"][2 * j] for j in range(n)], dtype=float),
                np.array([g["K"][2 * j + 1] for j in range(n)], dtype=float),
            )
            for g in instance["goals"]
        ]

    def least_time(self, order):
        """Least sum of legs' times visiting the goals of `order` in turn."""
        n, m = self.n, len(order)
        if m == 0:
            return 0.0
        variables = m * n + m  # points, then one time per leg
        cost = np.zeros(variables)
        cost[m * n:] = 1.0
        rows, rhs = [], []
        for k in range(m):
            for j in range(n):
                for sign in (1.0, -1.0):
                    row = np.zeros(variables)
                    row[k * n + j] = sign / self.umax[j]
                    if k > 0:
                        row[(k - 1) * n + j] = -sign / self.umax[j]
                        bound = 0.0
                    else:
                        bound = sign * self.start[j] / self.umax[j]
                    row[m * n + k] = -1.0
                    rows.append(row)
                    rhs.append(bound)
        bounds = []
        for g in order:
            lo, hi = self.boxes[g]
            bounds += list(zip(lo, hi))
        bounds += [(0.0, None)] * m
        result = linprog(cost, A_ub=np.array(rows), b_ub=np.array(rhs), bounds=bounds, method="highs")
        if result.status != 0:
            raise RuntimeError(f"linprog failed: {result.message}")
        return result.fun


def bound(instance, seconds):
    tour = Tour(instance)
    goals = len(tour.boxes)
    best = [np.inf, None]
    began = time.time()
    finished = [True]

    def search(order, cost):
        if time.time() - began > seconds:
            finished[0] = False
            return
        if cost >= best[0] - 1e-9:
            return
        if len(order) == goals:
            best[0], best[1] = cost, order
            return
        children = [(tour.least_time(order + [g]), g) for g in range(goals) if g not in order]
        for child_cost, g in sorted(children):
            search(order + [g], child_cost)

    search([], 0.0)
    return best[0], best[1], finished[0]


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("instances", nargs="*", help="version-0 JSON instances")
    parser.add_argument("--campaign", help="a campaign's data file (chainsynth trials -o)")
    parser.add_argument("--trials", default="", help="trial indices of the campaign, comma separated")
    parser.add_argument("--seconds", type=float, default=900.0, help="search time per instance")
    args = parser.parse_args()
    cases = [(path, json.load(open(path)), None) for path in args.instances]
    if args.campaign:
        data = json.load(open(args.campaign))
        wanted = {int(t) for t in args.trials.split(",") if t}
        for trial in data["trials"]:
            if trial["index"] in wanted:
                cases.append((f"trial {trial['index']}", trial["problem_instance"], trial["duration"]))
    for name, instance, duration in cases:
        if order_of(instance) != 1:
            print(f"{name}: order {order_of(instance)}, the bound is for first-order chains only")
            continue
        seconds, order, finished = bound(instance, args.seconds)
        verdict = "proven" if finished else "search cut short: an upper bound on the bound"
        against = f", trial lasts {duration} s" if duration is not None else ""
        print(f"{name}: every goal seen no sooner than {seconds:.2f} s (order {order}; {verdict}){against}")


if __name__ == "__main__":
    main()
