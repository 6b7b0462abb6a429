"""The walking benchmarks on naokit.executor: the same seeds give the same numbers serial and on
2 worker processes (spawned: the simulator realism travels with each job), tiny cases."""

from __future__ import annotations

import pytest

from naokit.executor import ProcessExecutor
from naokit.sim.realism import parse, use
from naokit.walk import bench


def _physics(rows):
    """The rows without the measured CPU time per cycle (a timing, not a result of the seeds)."""
    return [{k: v for k, v in r.items() if k != "compute_fraction_median"} for r in rows]


def _both(fn, **kw):
    serial = fn(**kw)
    ex = ProcessExecutor(2)
    try:
        par = fn(**kw, executor=ex)
    finally:
        ex.close()
    return serial, par


@pytest.mark.slow
def test_falls_identical_serial_and_processes_with_realism():
    case = [c for c in bench.FALL_CASES if c[0] == "forward 300 mm/s"]
    with use(parse("realistic")):
        serial, par = _both(bench.bench_falls, runs=2, seconds=4.0, seed=7, cases=case)
    assert _physics(serial["rows"]) == _physics(par["rows"])
    # the realism reached the workers: the ideal robot walks measurably differently
    ideal = bench.bench_falls(runs=2, seconds=4.0, seed=7, cases=case)
    assert ideal["rows"][0]["speed_error_pct_mean"] != serial["rows"][0]["speed_error_pct_mean"]


@pytest.mark.slow
def test_deviation_and_odometry_identical_serial_and_processes():
    s, p = _both(bench.bench_deviation, runs=2, distance_mm=250.0, seed=3)
    assert s["rows"] == p["rows"] and len(s["rows"][1]["deviations_deg_per_mm"]) == 2
    s, p = _both(bench.bench_odometry, runs=2, distance_mm=250.0, seed=3)
    assert s["rows"] == p["rows"]


def test_walk_bench_cli_reports_the_executor(capsys):
    import json

    from naokit.cli import main

    assert main(["walk", "bench", "falls", "--case", "forward 100", "--runs", "1", "--seconds", "1",
                 "--workers", "1", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["executor"] == {"kind": "serial", "workers": 1} and out["wall_seconds"] > 0
    assert out["rows"][0]["runs"] == 1


@pytest.mark.parametrize("script,args", [("walk_odometry_lut.py", ["--robots", "one,two"]),
                                         ("walk_push.py", ["--directions", "up"]),
                                         ("walk_push.py", ["--seed", "4", "--also-seed", "4"]),
                                         ("walk_speed.py", ["--runs", "-1"]),
                                         ("walk_falls.py", ["--case", "nothing like this", "--runs", "1"])])
def test_walk_benchmark_scripts_refuse_bad_input_in_one_line(script, args):
    import subprocess
    import sys
    from pathlib import Path

    path = Path(__file__).resolve().parents[2] / "benchmarks" / script
    p = subprocess.run([sys.executable, str(path), *args, "--json"], capture_output=True, text=True, timeout=120)
    assert p.returncode == 2, (p.stdout, p.stderr)
    assert "Traceback" not in p.stderr + p.stdout


def test_a_fall_at_a_goal_post_is_recognised_from_the_field_model():
    """The falls benchmark counts falls at a goal post apart: the posts of the simulator's field
    (its default field model, `naokit.field`), within 0.5 m of a post's centre."""
    from naokit.field import load_field
    from naokit.field.model import DEFAULT_FIELD
    from naokit.walk.run import CLEAR_LANE_START, near_goal_post

    f = load_field(DEFAULT_FIELD)
    post = (f.length / 2 + f.goal_post_diameter / 2, f.goal_inner_width / 2 + f.goal_post_diameter / 2)
    assert near_goal_post(*post) and near_goal_post(-post[0], -post[1] + 0.3)
    assert near_goal_post(post[0] - 0.14, post[1] + 0.04)  # where tuning seed 3010 fell at 400 mm/s
    assert not near_goal_post(0.0, 0.0) and not near_goal_post(*CLEAR_LANE_START[:2])
    assert not near_goal_post(post[0], post[1] + 0.6)
