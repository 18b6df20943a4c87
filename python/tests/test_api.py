"""The Python API against the command line's behaviour and the benchmark's row pairing."""

import json
import os
import pathlib
import subprocess

import numpy as np
import pytest

import chainsynth as cs

ROOT = pathlib.Path(__file__).resolve().parents[2]
SPEC = ROOT / "specs" / "surveillance-2d.spec"
INSTANCE = ROOT / "tests" / "data" / "instances" / "mc-small" / "001.json"


def test_check_gives_the_answer_reason_and_certificate():
    a = cs.check(cs.load(SPEC))
    assert a.verdict == "REALIZABLE"
    assert "goal_0" in a.reason
    assert a.certificate["verdict"] == "REALIZABLE"
    assert a.certificate["witness"]["cycle"]


def test_an_unrealizable_instance_and_another_formula():
    p = cs.load(ROOT / "specs" / "start-in-obstacle.spec")
    assert cs.check(p).verdict == "UNREALIZABLE"
    q = cs.load(SPEC)
    assert cs.check(q, formula="G F goal_0").verdict == "REALIZABLE"
    assert cs.check(q, formula="F wall").verdict == "UNREALIZABLE"


def test_timed_tasks_are_decided_with_their_proofs():
    short = cs.check(cs.load(ROOT / "specs" / "timed-too-soon.spec"))
    assert short.verdict == "UNREALIZABLE"
    assert short.certificate["refutation"]["kind"] == "deadline-unreachable"
    met = cs.check(cs.load(ROOT / "specs" / "timed-reach.spec"))
    assert met.verdict == "REALIZABLE"
    # The proof of a timed task is its run: the certificate is the run report.
    deadlines = met.certificate["chainsynth"]["verification"]["deadlines"]
    assert deadlines and all(d["holds"] for d in deadlines)


def test_polygon_worlds_are_decided_and_run():
    touching = cs.check(cs.load(ROOT / "specs" / "rotated-walls.spec"))
    assert touching.verdict == "UNREALIZABLE"
    gap = cs.load(ROOT / "specs" / "rotated-gap.spec")
    answer = cs.check(gap)
    assert answer.verdict == "REALIZABLE"
    assert answer.certificate["witness"]["kind"] == "plane"
    assert cs.synth(gap).verified


def test_json_instances_load():
    p = cs.load(INSTANCE)
    assert "goal_0" in p.spec
    assert cs.check(p).verdict in {"REALIZABLE", "UNREALIZABLE"}


def test_synth_rows_follow_the_benchmarks_pairing():
    p = cs.load(SPEC)
    r = cs.synth(p)
    assert r.verified
    report = r.report
    x = np.array(report["problem_instance"]["Xinit"], dtype=float)
    dt = report["problem_instance"]["period"]
    d = 2
    order = len(x) // d
    assert r.trajectory.shape[1] == 2 + d + d * order
    worst = 0.0
    for row in r.trajectory:
        u, state = row[2 : 2 + d], row[2 + d :]
        nxt = x.copy()
        for j in range(d):
            for i in range(order - 1):
                nxt[i * d + j] = x[i * d + j] + dt * x[(i + 1) * d + j]
            nxt[(order - 1) * d + j] = x[(order - 1) * d + j] + dt * u[j]
        worst = max(worst, float(np.max(np.abs(nxt - state) / (1 + np.abs(nxt)))))
        x = state
    assert worst < 1e-9


def test_the_report_equals_what_the_command_line_writes(tmp_path):
    out = tmp_path / "run.json"
    candidates = [os.environ.get("CHAINSYNTH_BIN", "")] + [str(ROOT / "target" / p / "chainsynth") for p in ("release", "debug")]
    binary = next((c for c in candidates if c and pathlib.Path(c).exists()), None)
    if binary is None:
        pytest.skip("no chainsynth binary built (set CHAINSYNTH_BIN)")
    done = subprocess.run([binary, "synth", SPEC, "-o", out], capture_output=True)
    assert done.returncode == 10, done.stdout
    cli = json.loads(out.read_text())
    py = cs.synth(cs.load(SPEC)).report
    # Measured times and stamps differ from run to run; everything else is equal.
    for report in (cli, py):
        for key in ("start_time", "decision_time", "trajectory", "duration"):
            report.pop(key)
        for key in ("timings", "stats", "hold_steps", "cycle_starts", "verification"):
            report["chainsynth"].pop(key)
    assert cli == py


def test_bad_input_raises_the_located_diagnostic():
    with pytest.raises(cs.ChainsynthError) as e:
        cs.parse("system { dims 2 order 2 input box [-1, 1]^2 period 0.05 }\nworkspace box [-10, 10]^2\ninit [0, 0]\nspec G F nowhere\n", name="bad.spec")
    assert "bad.spec:4:" in str(e.value)
    assert isinstance(e.value, ValueError)
    with pytest.raises(cs.ChainsynthError):
        cs.translate("G F (a")


def test_translate_gives_hoa():
    h = cs.translate("G F a & G !b")
    assert h.startswith("HOA: v1")
    assert "Acceptance:" in h
    b = cs.translate("G F a & G F b", buchi=True)
    assert "Acceptance: 1 Inf(0)" in b
