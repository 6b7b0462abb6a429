"""The sweeps wired to the executor give the same results serially, on local processes and on
Ray (the TestBench, a walk-tuning run through the optimiser's ask/tell)."""

from __future__ import annotations

import json

import pytest

from naokit.executor import ProcessExecutor, SerialExecutor, make_executor
from naokit.vision.settings.testbench import BenchConfig, run_bench, tasks


def _bench_rows(out, cfg):
    rows = []
    for t in tasks(cfg):
        r = json.loads((out / f"{t.stem}.json").read_text())
        r.pop("wall_seconds")
        rows.append((r, (out / f"{t.stem}.csv").read_text()))
    return rows


def _cfg():
    return BenchConfig(algorithms=["ea1+1", "cobyqa"], fitness=["f1"], spaces=["yuv"], runs=2, max_steps=15, seed=5)


@pytest.mark.slow
def test_testbench_identical_serial_processes_and_resumes(tmp_path):
    cfg = _cfg()
    a = run_bench(cfg, tmp_path / "serial", executor=SerialExecutor())
    b = run_bench(cfg, tmp_path / "procs", executor=ProcessExecutor(2))
    assert a["executor"] == {"kind": "serial", "workers": 1} and b["executor"] == {"kind": "processes", "workers": 2}
    assert _bench_rows(tmp_path / "serial", cfg) == _bench_rows(tmp_path / "procs", cfg)
    again = run_bench(cfg, tmp_path / "procs", executor=ProcessExecutor(2))
    assert again["new_runs"] == 0 and again["runs"] == 4


@pytest.mark.slow
def test_testbench_on_local_ray_identical(tmp_path):
    pytest.importorskip("ray")
    cfg = _cfg()
    run_bench(cfg, tmp_path / "serial", executor=SerialExecutor())
    r = run_bench(cfg, tmp_path / "ray", executor=make_executor(workers=2, ray=True))
    assert r["executor"]["kind"] == "ray"
    assert _bench_rows(tmp_path / "serial", cfg) == _bench_rows(tmp_path / "ray", cfg)


@pytest.mark.slow
def test_walk_tuning_generation_identical_serial_and_processes():
    from naokit.walk.tuning import tune

    # two training seeds: the parallel run splits each candidate into one job per seed and
    # merges them; the values and the trace must equal the serial run's
    kw = dict(budget=4, algorithm="es-3+9", seed=1, seconds=1.0, train_seeds=[1, 2], heldout_seeds=[7, 8])
    serial = tune(**kw)
    ex = ProcessExecutor(2)
    try:
        par = tune(**kw, executor=ex)
    finally:
        ex.close()
    assert serial.history == par.history and serial.best_x == par.best_x and len(par.history) == 4
    assert serial.trace == par.trace and serial.heldout == par.heldout and len(par.heldout["tuned"]) == 2


@pytest.mark.slow
def test_walk_push_benchmark_identical_serial_and_processes():
    from naokit.walk.bench import bench_push

    serial = bench_push(trials=2, seed=3)
    ex = ProcessExecutor(2)
    try:
        par = bench_push(trials=2, seed=3, executor=ex)
    finally:
        ex.close()
    assert serial["rows"] == par["rows"]
