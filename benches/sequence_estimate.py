#!/usr/bin/env python3
"""How fast a run's own visiting sequence could go without obstacles, estimated.

usage: sequence_estimate.py REPORT.json [--step SECONDS]

REPORT.json is a run report (`chainsynth synth INSTANCE -o REPORT.json`) of
a version-0 instance with box goals and a box workspace. Its goals are
taken in the order the run first saw them, at the times it saw them. With
the visit times fixed, the axes are independent: per axis, a linear
program (HiGHS, through SciPy) over the inputs of the forward Euler model
at STEP (default 0.1 s), with |u_j| <= U's bound, every other sample in the
workspace, each goal's visit sample in it, and the chain at rest 4 s after
the last visit (it must be able to stay in the workspace). The visit times
are scaled down together by bisection as far as the programs stay
feasible, then each visit, last first, is moved as early as it can go
between its neighbours, and the times scaled again (twice). Prints the
run's first cycle and the estimate.

What it is: an achievable time for the run's own sequence of goals when
the obstacles do not matter, so a measure of how far the run's motion is
from its best, and of what the obstacles and the order cost. What it is
not: a bound. Other visiting orders are not tried, the visit times are
searched locally, and a coarser step is not the instance's period.
chain_tour_estimate.py searches every order of up to two goals instead.
"""
import argparse
import json
import math

import numpy as np
from scipy.optimize import linprog

TAIL_SECONDS = 4.0
BISECTION_STEPS = 12


class Sequence:
    def __init__(self, report, step):
        instance = report["problem_instance"]
        self.dims = len(instance["Y"]["K"]) // 2
        self.order = len(instance["Xinit"]) // self.dims
        self.step = step
        K = instance["U"]["K"]
        self.umax = [min(K[2 * j], K[2 * j + 1]) for j in range(self.dims)]
        W = instance["Y"]["K"]
        self.workspace = [(-W[2 * j], W[2 * j + 1]) for j in range(self.dims)]
        goals = {
            g["label"]: [(-g["K"][2 * j], g["K"][2 * j + 1]) for j in range(self.dims)]
            for g in instance["goals"]
        }
        seen = sorted(report["chainsynth"]["verification"]["first_visits"], key=lambda v: v[1])
        self.goals = [goals[name] for name, _ in seen]
        self.times = [t for _, t in seen]
        r, d = self.order, self.dims
        self.x0 = [np.array([instance["Xinit"][i * d + j] for i in range(r)]) for j in range(d)]
        self.A = np.eye(r) + step * np.diag(np.ones(r - 1), 1)
        self.B = np.zeros(r)
        self.B[-1] = step
        self.tail = int(TAIL_SECONDS / step)
        self.models = {}

    def model(self, n):
        """A^k for k = 0..n, and the state at sample n per input."""
        if n not in self.models:
            powers = [np.eye(self.order)]
            for _ in range(n):
                powers.append(self.A @ powers[-1])
            impulse = np.array([powers[m] @ self.B for m in range(n)])  # (n, r)
            self.models[n] = (powers, impulse)
        return self.models[n]

    def feasible(self, times):
        n = max(int(math.ceil(t / self.step)) for t in times) + 1 + self.tail
        powers, impulse = self.model(n)
        position = np.zeros((n + 1, n))
        for k in range(1, n + 1):
            position[k, :k] = impulse[:k, 0][::-1]
        for j in range(self.dims):
            free = np.array([(powers[k] @ self.x0[j])[0] for k in range(n + 1)])
            rows, bounds = [], []
            for goal, t in zip(self.goals, times):
                k = int(round(t / self.step))
                lo, hi = goal[j]
                rows += [position[k], -position[k]]
                bounds += [hi - free[k], free[k] - lo]
            lo, hi = self.workspace[j]
            for k in range(0, n + 1, 2):
                rows += [position[k], -position[k]]
                bounds += [hi - free[k], free[k] - lo]
            # At rest at the end: every derivative above position is zero.
            end = powers[n] @ self.x0[j]
            equal = [impulse[::-1, i] for i in range(1, self.order)]
            at_rest = [-end[i] for i in range(1, self.order)]
            result = linprog(
                np.zeros(n),
                A_ub=np.array(rows),
                b_ub=np.array(bounds),
                A_eq=np.array(equal) if equal else None,
                b_eq=np.array(at_rest) if at_rest else None,
                bounds=[(-self.umax[j], self.umax[j])] * n,
                method="highs",
            )
            if result.status != 0:
                return False
        return True

    def scaled(self, times, low):
        """The times scaled by the least factor in [low, 1] that is feasible."""
        high = 1.0
        for _ in range(BISECTION_STEPS):
            middle = (low + high) / 2
            if self.feasible([middle * t for t in times]):
                high = middle
            else:
                low = middle
        return [high * t for t in times]

    def estimate(self):
        times = list(self.times)
        # The run's own times can miss on the coarser step: slow them first.
        while not self.feasible(times):
            times = [1.05 * t for t in times]
            if times[-1] > 3 * self.times[-1]:
                return math.nan
        times = self.scaled(times, 0.0)
        for _ in range(2):
            for i in reversed(range(len(times))):
                earliest, latest = (times[i - 1] if i else 0.0), times[i]
                for _ in range(BISECTION_STEPS):
                    middle = (earliest + latest) / 2
                    if self.feasible(times[:i] + [middle] + times[i + 1:]):
                        latest = middle
                    else:
                        earliest = middle
                times[i] = latest
            times = self.scaled(times, 0.5)
        return max(times)


def main():
    parser = argparse.ArgumentParser(usage=__doc__)
    parser.add_argument("report")
    parser.add_argument("--step", type=float, default=0.1)
    args = parser.parse_args()
    sequence = Sequence(json.load(open(args.report)), args.step)
    print(
        "%s\torder %d\tdims %d\tgoals %d\trun %.2f\testimate %.2f"
        % (
            args.report,
            sequence.order,
            sequence.dims,
            len(sequence.goals),
            sequence.times[-1],
            sequence.estimate(),
        )
    )


if __name__ == "__main__":
    main()
