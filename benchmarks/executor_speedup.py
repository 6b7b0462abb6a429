"""Executor speed-up: the same seeded jobs serially, on 2 local worker processes and
on a local Ray, with identical results.

Measures (wall time, same run, so the ratios share the machine's load):
- a TestBench subset (`--algorithms`, 1 fitness, 1 colour space, `--runs` runs of `--steps`
  evaluations): serial vs `--workers` processes vs local Ray;
- one walk-tuning generation as `naokit walk tune --workers N` runs it: the `--population`
  candidates of es-3+9's first ask (default: the whole generation, 9), each walked `--seconds` s
  on `--train-seeds` simulated robots, one job per (candidate, robot): serial vs processes;
- the machine's own ceiling in the same run: a pure-CPU loop (no memory traffic) serially vs on
  the same number of processes - a VM's vCPUs need not scale like physical cores;
- the executors' own overhead per job: `--overhead-jobs` jobs that only return a real TestBench
  result (the payload every job sends back), warmed pools, as worker-seconds per job
  (wall x workers / jobs), relative to the mean serial TestBench run - the issue's "overhead per
  job"; and end-to-end Ray vs processes on the TestBench subset (Ray's own daemons share the
  2 cores with the jobs, which this includes).
The worker pools are warmed up first (a warm-up job per worker imports the modules), because a
long sweep pays the start-up of its workers (a fresh Python importing naokit and MuJoCo) once;
the TestBench row "incl. worker start-up" shows the cold figure too. Reports the 1-minute load
average before and after (a loaded machine shrinks every ratio) and, per sweep, the share of the
machine's CPU time the hypervisor stole during the serial and the parallel run of the median pair
(/proc/stat "steal": on a VM, two busy vCPUs may get less than two cores).

    nice .venv/bin/python benchmarks/executor_speedup.py [--workers 2] [--runs 6] [--steps 150]
        [--population 9] [--train-seeds 2] [--seconds 3] [--overhead-jobs 200] [--no-ray] [--json]
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time

import numpy as np

from naokit.executor import Job, ProcessExecutor, SerialExecutor, make_executor, run_jobs


def _testbench_jobs(algorithms, runs, steps, seed):
    from naokit.vision.settings.testbench import BenchConfig, compute_task, tasks

    cfg = BenchConfig(algorithms=algorithms, fitness=["f1"], spaces=["yuv"], runs=runs, max_steps=steps, seed=seed)
    return [Job(t.stem, compute_task, (cfg, t), seed=seed) for t in tasks(cfg)]


def _strip(rows):
    return [{k: v for k, v in r["row"].items() if k != "wall_seconds"} | {"csv": r["csv"]} for r in rows]


def _walk_jobs(population, seconds, seed, n_train):
    from naokit.optimize import make_optimizer
    from naokit.walk.params import WalkParams
    from naokit.walk.tuning import candidate_jobs, params_to_vector, search_space

    space = search_space()
    opt = make_optimizer("es-3+9", space, np.random.default_rng(seed), maximize=False, max_evals=64,
                         x0=space.project(params_to_vector(WalkParams())))
    X = opt.ask()[:population]
    return candidate_jobs(X, range(len(X)), [seed + k for k in range(n_train)], "timing", seconds)


def _burn(n: int) -> int:
    """The machine's own ceiling: pure-Python CPU work, no memory traffic, no imports."""
    acc = 0
    for i in range(n):
        acc += i * i
    return acc


def _echo(payload):
    """An overhead probe: a job that does no work and sends back a real job's result."""
    return payload


def _overhead(executor, workers, payload, n_jobs):
    """Worker-seconds per job of the executor itself (dispatch, pickling, result return)."""
    jobs = [Job(f"echo{i}", _echo, (payload,)) for i in range(n_jobs)]
    _, wall = _timed(jobs, executor, close=False)
    return wall * workers / n_jobs


def _warm(modules: list[str], hold_s: float) -> int:
    """A warm-up job: import what the real jobs import, so worker start-up is not timed; it holds
    its worker a moment so that the next warm-up job lands on another worker."""
    import importlib

    for m in modules:
        importlib.import_module(m)
    time.sleep(hold_s)
    return os.getpid()


def _cpu_ticks():
    """The machine's CPU time counters (/proc/stat, all CPUs): (steal, total) in ticks, or None
    off Linux. Steal is time the hypervisor gave this VM's vCPUs to someone else."""
    try:
        with open("/proc/stat") as f:
            vals = [int(v) for v in f.readline().split()[1:9]]
    except (OSError, ValueError):
        return None
    return vals[7], sum(vals)


class _Timed(tuple):
    """(sweep, wall) with the share of the machine's CPU time the hypervisor stole meanwhile."""

    steal_pct: float | None = None


def _timed(jobs, executor, close=True):
    c0 = _cpu_ticks()
    t0 = time.perf_counter()
    sweep = run_jobs(jobs, executor, close=close)
    out = _Timed((sweep, time.perf_counter() - t0))
    c1 = _cpu_ticks()
    if c0 and c1 and c1[1] > c0[1]:
        out.steal_pct = round(100 * (c1[0] - c0[0]) / (c1[1] - c0[1]), 2)
    return out


def _warmed(executor, workers, modules):
    """Warm-up rounds until every worker has run one (a pool starts its workers on demand)."""
    seen: set[int] = set()
    for r in range(6):
        sweep = run_jobs([Job(f"warm{r}-{i}", _warm, (modules, 0.3 * (r + 1))) for i in range(workers)],
                         executor, close=False)
        seen.update(sweep.results)
        if len(seen) >= workers:
            break
    return executor


def _pairs(jobs, parallel, repeat, first):
    """`repeat` serial/parallel pairs, interleaved so that both see the same load; returns the
    parallel sweep, the median serial and parallel walls (of the pair with the median ratio) and
    the [min, max] ratio."""
    pairs = []
    for k in range(repeat):
        s = first if k == 0 else _timed(jobs, SerialExecutor())
        p = _timed(jobs, parallel, close=False)
        pairs.append((s[1] / p[1], s[1], p[1], p[0], [s.steal_pct, p.steal_pct]))
    pairs.sort(key=lambda t: t[0])
    ratio, sw, pw, sweep, steal = pairs[len(pairs) // 2]
    _pairs.steal = steal  # hypervisor steal [%] in the median pair: serial, parallel
    return sweep, sw, pw, [round(pairs[0][0], 3), round(pairs[-1][0], 3)]


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--algorithms", nargs="+", default=["ea1+1", "cobyqa"])
    p.add_argument("--runs", type=int, default=3)
    p.add_argument("--steps", type=int, default=150)
    p.add_argument("--population", type=int, default=9)
    p.add_argument("--train-seeds", type=int, default=2)
    p.add_argument("--seconds", type=float, default=3.0)
    p.add_argument("--overhead-jobs", type=int, default=200)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--repeat", type=int, default=3,
                   help="serial/parallel pairs per sweep, interleaved; the median ratio is reported with its range")
    p.add_argument("--no-ray", action="store_true")
    p.add_argument("--json", action="store_true")
    a = p.parse_args(argv)
    load0 = os.getloadavg()[0]
    out = {"command": "benchmarks/executor_speedup.py " + " ".join(argv if argv is not None else sys.argv[1:]),
           "workers": a.workers, "cpu_count": os.cpu_count(), "load_before": round(load0, 2)}
    tb = _testbench_jobs(a.algorithms, a.runs, a.steps, a.seed)
    tb_mods = ["naokit.vision.settings.testbench"]
    first = _timed(tb, SerialExecutor())
    s_sweep = first[0]
    _, cold_wall = _timed(tb, ProcessExecutor(a.workers))  # includes starting the workers
    pex = _warmed(ProcessExecutor(a.workers), a.workers, tb_mods)
    p_sweep, s_wall, p_wall, tb_range = _pairs(tb, pex, a.repeat, first)
    tb_steal = _pairs.steal
    out["testbench"] = {"jobs": len(tb), "serial_s": round(s_wall, 2), "processes_s": round(p_wall, 2),
                        "speedup": round(s_wall / p_wall, 3), "speedup_range": tb_range, "repeat": a.repeat,
                        "processes_cold_s": round(cold_wall, 2),
                        "speedup_cold": round(s_wall / cold_wall, 3),
                        "identical": _strip(s_sweep.results) == _strip(p_sweep.results),
                        "steal_pct": tb_steal,
                        "mean_serial_run_s": round(s_wall / len(tb), 3)}
    mean_run = s_wall / len(tb)
    payload = s_sweep.results[0]
    p_over = _overhead(pex, a.workers, payload, a.overhead_jobs)
    pex.close()
    out["testbench"].update({"processes_overhead_per_job_s": round(p_over, 5),
                             "processes_overhead_pct_of_run": round(100 * p_over / mean_run, 3)})
    if not a.no_ray:
        ray_ex = _warmed(make_executor(workers=a.workers, ray=True), a.workers, tb_mods)  # start-up is not per job
        r_sweep, r_wall = _timed(tb, ray_ex, close=False)
        r_over = _overhead(ray_ex, a.workers, payload, a.overhead_jobs)
        ray_ex.close()
        out["testbench"].update({"ray_s": round(r_wall, 2), "ray_identical": _strip(s_sweep.results) == _strip(r_sweep.results),
                                 "ray_speedup": round(s_wall / r_wall, 3),
                                 "ray_overhead_per_job_s": round(r_over, 5),
                                 "ray_overhead_pct_of_run": round(100 * r_over / mean_run, 3),
                                 "ray_end_to_end_excess_pct": round(100 * (r_wall - p_wall) / p_wall, 1)})
    # reference in the same run: what 2 processes give on this machine for pure CPU work
    # (a VM's vCPUs need not scale like cores); the sweeps' speed-ups are read against it
    bj = [Job(f"burn{i}", _burn, (4_000_000,)) for i in range(4 * a.workers)]
    bex = _warmed(ProcessExecutor(a.workers), a.workers, [])
    _, bs_wall, bp_wall, b_range = _pairs(bj, bex, a.repeat, _timed(bj, SerialExecutor()))
    bex.close()
    out["ceiling"] = {"jobs": len(bj), "serial_s": round(bs_wall, 2), "processes_s": round(bp_wall, 2),
                      "speedup": round(bs_wall / bp_wall, 3), "speedup_range": b_range, "steal_pct": _pairs.steal}
    wj = _walk_jobs(a.population, a.seconds, a.seed, a.train_seeds)
    wfirst = _timed(wj, SerialExecutor())
    ws = wfirst[0]
    wex = _warmed(ProcessExecutor(a.workers), a.workers, ["naokit.walk.tuning", "naokit.walk.run", "mujoco"])
    wp, ws_wall, wp_wall, w_range = _pairs(wj, wex, a.repeat, wfirst)
    wex.close()
    out["walk_generation"] = {"candidates": len(wj) // a.train_seeds, "train_seeds": a.train_seeds, "jobs": len(wj),
                              "serial_s": round(ws_wall, 2), "processes_s": round(wp_wall, 2),
                              "speedup": round(ws_wall / wp_wall, 3), "speedup_range": w_range,
                              "steal_pct": _pairs.steal,
                              "identical": [r[0] for r in ws.results] == [r[0] for r in wp.results]}
    load_after = os.getloadavg()[0]
    out["load_after"] = round(load_after, 2)
    t, w = out["testbench"], out["walk_generation"]
    rng = lambda r: f"{r[0]:.2f}-{r[1]:.2f}"  # noqa: E731
    steal = lambda d: " / ".join("-" if v is None else f"{v:.1f}" for v in d["steal_pct"])  # noqa: E731
    out["tables"] = [{"name": "speedup", "title": f"{a.workers} workers vs serial (load {load0:.1f} before, "
                      f"{load_after:.1f} after; median of {a.repeat} interleaved pairs)",
                      "columns": ["sweep", "jobs", "serial [s]", "parallel [s]", "speed-up", "range", "identical",
                                  "hypervisor steal serial / parallel [%]"],
                      "rows": [["TestBench subset", t["jobs"], t["serial_s"], t["processes_s"], t["speedup"],
                                rng(t["speedup_range"]), t["identical"], steal(t)],
                               ["TestBench subset incl. worker start-up", t["jobs"], t["serial_s"], t["processes_cold_s"],
                                t["speedup_cold"], "one run", t["identical"], "-"],
                               [f"walk-tuning generation ({w['candidates']} candidates x {w['train_seeds']} robots)",
                                w["jobs"], w["serial_s"], w["processes_s"], w["speedup"], rng(w["speedup_range"]),
                                w["identical"], steal(w)]]}]
    c = out["ceiling"]
    out["tables"][0]["rows"].insert(0, ["reference: pure CPU loop (this machine's ceiling)", c["jobs"], c["serial_s"],
                                        c["processes_s"], c["speedup"], rng(c["speedup_range"]), True, steal(c)])
    if "ray_s" in t:
        out["tables"][0]["rows"].append(["TestBench subset on a local Ray", t["jobs"], t["serial_s"], t["ray_s"],
                                         t["ray_speedup"], "one run", t["ray_identical"], "-"])
    over = [["local processes", a.overhead_jobs, t["processes_overhead_per_job_s"] * 1000,
             t["processes_overhead_pct_of_run"]]]
    if "ray_s" in t:
        over.append(["local Ray", a.overhead_jobs, t["ray_overhead_per_job_s"] * 1000, t["ray_overhead_pct_of_run"]])
    out["tables"].append({"name": "overhead", "title": f"executor overhead per job (warm, {a.workers} workers), "
                          f"vs a mean TestBench run of {mean_run:.2f} s",
                          "columns": ["executor", "probe jobs", "overhead [ms worker-time/job]", "% of a TestBench run"],
                          "rows": [[r[0], r[1], round(r[2], 2), r[3]] for r in over]})
    if a.json:
        print(json.dumps(out, indent=2))
    else:
        print(f"load {out['load_before']} -> {out['load_after']} on {out['cpu_count']} cores")
        for row in out["tables"][0]["rows"]:
            print(f"{row[0]:<24} {row[1]:>3} jobs  serial {row[2]:7.1f} s  parallel {row[3]:7.1f} s  "
                  f"x{row[4]:.2f} ({row[5]})  identical {row[6]}  steal {row[7]} %")
        for row in out["tables"][1]["rows"]:
            print(f"overhead {row[0]:<16} {row[2]:8.2f} ms/job = {row[3]:.3f} % of a TestBench run")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
