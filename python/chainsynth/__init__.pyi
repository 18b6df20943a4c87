import os
from typing import Optional

import numpy as np

class ChainsynthError(ValueError): ...

class Problem:
    name: str
    text: str
    spec: str

class Answer:
    verdict: str
    reason: str
    certificate: dict
    stats: dict

class Run:
    verified: bool
    trajectory: np.ndarray
    report: dict

def parse(text: str, name: str = ...) -> Problem: ...
def load(path: "str | os.PathLike[str]") -> Problem: ...
def check(problem: Problem, formula: Optional[str] = ..., timeout: Optional[float] = ...) -> Answer: ...
def synth(problem: Problem, formula: Optional[str] = ...) -> Run: ...
def translate(formula: str, buchi: bool = ...) -> str: ...
