"""The planning benchmark on naokit.executor: the same seeds give the same numbers serial and on
two local worker processes (real spawned processes, real planners incl. OMPL when installed);
only the timings may differ."""

import json

from naokit.cli import main
from naokit.executor import ProcessExecutor, SerialExecutor
from naokit.plan import ompl_adapter
from naokit.plan.bench import run_bench
from naokit.plan.config import PlanConfig
from naokit.plan.generate import field_from_model, generate


def _untimed(res: dict) -> list[dict]:
    """Every planner figure that is not a time (times depend on the machine, not on the seeds)."""
    return [{k: v for k, v in row.items() if "ms" not in k and "within_limit" not in k} for row in res["planners"]]


def test_serial_and_two_workers_give_the_same_numbers():
    scenes = generate(4, 11, "cluttered", field_from_model("spl2025"))
    names = ["rrt", "rrt_nocache", "visgraph"] + (["ompl_RRTConnect"] if ompl_adapter.available() else [])
    kw = dict(cfg=PlanConfig(), seed=3, replans=2, jitter=0.03, planners=names, scenes_per_job=1)
    serial = run_bench(scenes, executor=SerialExecutor(), **kw)
    parallel = run_bench(scenes, executor=ProcessExecutor(2), **kw)
    assert serial["blocked_scenes"] >= 2  # the replans (cache, jumping) are exercised
    assert _untimed(serial) == _untimed(parallel)
    assert serial["executor"] == {"kind": "serial", "workers": 1}
    assert parallel["executor"] == {"kind": "processes", "workers": 2}
    assert parallel["wall_seconds"] > 0
    # the jobs' timings are CPU time per planner call, present for every planner
    assert all(r["median_cpu_ms"] is not None and r["median_cpu_ms"] > 0 for r in parallel["planners"])


def test_cli_reports_the_executor_and_clamps_workers_to_jobs(capsys):
    args = ["plan", "bench", "--set", "cluttered", "--n", "3", "--scene-seed", "2", "--field", "spl2025",
            "--planners", "rrt", "--replans", "1", "--json"]
    assert main([*args, "--workers", "8"]) == 0  # 3 scenes = 1 job: clamped to serial
    out = json.loads(capsys.readouterr().out)
    assert out["executor"] == {"kind": "serial", "workers": 1} and out["wall_seconds"] > 0
    assert main([*args, "--workers", "0"]) == 2
    assert "--workers" in capsys.readouterr().err
