"""chainsynth from Python: exact realizability checking and verified synthesis
for chains of integrators under LTL specifications.

    import chainsynth as cs
    p = cs.load("specs/surveillance-2d.spec")   # or a version-0 JSON instance
    a = cs.check(p)                              # a.verdict, a.reason, a.certificate
    r = cs.synth(p)                              # r.verified, r.trajectory, r.report
    h = cs.translate("G F a & G !b")             # HOA v1 text

Bad input raises :class:`ChainsynthError` (a ``ValueError``) whose message is
the located diagnostic the command line prints.
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from typing import Any, Optional

import numpy as np

from . import _native

__all__ = ["ChainsynthError", "Problem", "Answer", "Run", "load", "parse", "check", "synth", "translate"]


class ChainsynthError(ValueError):
    """Bad input: the message names the file, line and column."""


def _native_call(function, *args):
    try:
        return function(*args)
    except ValueError as e:
        raise ChainsynthError(str(e)) from None


@dataclass(frozen=True)
class Problem:
    """A problem: the source text and the name diagnostics use.

    The text is checked when the problem is made; ``spec`` is its canonical
    spec-file form.
    """

    name: str
    text: str
    spec: str

    def __str__(self) -> str:
        return self.spec


@dataclass(frozen=True)
class Answer:
    """The answer of :func:`check`."""

    verdict: str
    """``"REALIZABLE"``, ``"UNREALIZABLE"`` or ``"UNKNOWN"``."""
    reason: str
    """One sentence that names regions."""
    certificate: dict
    """The evidence, as ``check --certificate`` writes it."""
    stats: dict
    """Sizes seen while deciding, and the seconds to the proven answer."""


@dataclass(frozen=True)
class Run:
    """The result of :func:`synth`."""

    verified: bool
    """Whether the run was made and its formula evaluated and holding."""
    trajectory: np.ndarray
    """One benchmark row ``[sec, nsec, u_1..u_d, x_1..x_(d r)]`` per sample
    after Xinit (each row's state is the one its input reaches); empty when
    no run was made."""
    report: dict
    """The run report, equal to what ``synth -o`` writes."""


def parse(text: str, name: str = "<string>") -> Problem:
    """A problem from spec-file text or a version-0 JSON instance."""
    return Problem(name=name, text=text, spec=_native_call(_native.canonical, name, text))


def load(path: "str | os.PathLike[str]") -> Problem:
    """A problem from a spec file or a version-0 JSON instance."""
    path = os.fspath(path)
    with open(path, encoding="utf-8") as f:
        return parse(f.read(), name=path)


def check(problem: Problem, formula: Optional[str] = None, timeout: Optional[float] = None) -> Answer:
    """Decides realizability of ``problem`` (or of ``formula`` over its regions).

    ``timeout`` in seconds ends in ``UNKNOWN`` with the reason. The
    certificate is the evidence ``check --certificate`` writes: a lasso of
    cells or a refutation; for a realizable task with timed conjuncts
    (``F[0, 30] goal``), the run report that meets every deadline.
    """
    out = json.loads(_native_call(_native.check, problem.name, problem.text, formula, timeout))
    return Answer(verdict=out["verdict"], reason=out["reason"], certificate=out["certificate"], stats=out["stats"])


def synth(problem: Problem, formula: Optional[str] = None) -> Run:
    """Decides, plans, controls, simulates and verifies a run."""
    out = json.loads(_native_call(_native.synth, problem.name, problem.text, formula))
    report: dict[str, Any] = out["report"]
    rows = report.get("trajectory") or []
    trajectory = np.array(rows, dtype=float) if rows else np.zeros((0, 0))
    return Run(verified=bool(out["verified"]), trajectory=trajectory, report=report)


def translate(formula: str, buchi: bool = False) -> str:
    """The automaton of an LTL formula (Spot or SPIN syntax) as HOA v1 text:
    a transition-based generalized Büchi automaton, or a state-based Büchi
    automaton with ``buchi=True``."""
    return _native_call(_native.translate, formula, buchi)
