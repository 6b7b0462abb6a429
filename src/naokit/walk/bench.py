"""Benchmarks for the walking-engine targets, shared by `benchmarks/walk_*.py` and
`naokit walk bench NAME`. Each returns a JSON-able dict with a `rows` list and the target;
`format_table` prints it. All runs are seeded and use the simulator's sensor noise.

- `falls`: forward 50..300 mm/s, 100 mm/s sideways, 60 deg/s turning; N runs of T s each;
  falls and achieved speed (steady state, ground truth) against the request.
- `push`: 20 N / 0.1 s pushes at random gait phases, from the right, left, behind and front:
  the default engine (lateral and impulse recovery + swing-foot tilt compensation +
  capture-point step adjustment), the previous default (without the lateral recovery), the one
  before (without the impulse recovery either), and (the reference, same seeds) the ankle gyro
  feedback only.
- `deviation`: straight walks with zero and with factory encoder offsets (report 4.3.6).
- `odometry`: odometry error after 3 m straight, zero and factory offsets.
- `compute`: the engine's computation per control cycle (thread CPU time) as a fraction
  of the cycle; with the leg IK's own share measured separately.
"""

from __future__ import annotations

import math
import platform
import time

import numpy as np

from naokit.walk.params import WalkParams

FALL_CASES = [("forward 50 mm/s", 0.05, 0.0, 0.0), ("forward 100 mm/s", 0.10, 0.0, 0.0),
              ("forward 150 mm/s", 0.15, 0.0, 0.0), ("forward 200 mm/s", 0.20, 0.0, 0.0),
              ("forward 250 mm/s", 0.25, 0.0, 0.0), ("forward 300 mm/s", 0.30, 0.0, 0.0),
              ("forward 350 mm/s", 0.35, 0.0, 0.0), ("forward 400 mm/s", 0.40, 0.0, 0.0),
              ("sideways 100 mm/s", 0.0, 0.10, 0.0), ("sideways 133 mm/s", 0.0, 0.133, 0.0),
              ("turning 60 deg/s", 0.0, 0.0, math.radians(60.0)), ("turning 80 deg/s", 0.0, 0.0, math.radians(80.0)),
              ("400 mm/s with heading hold", 0.40, 0.0, 0.0)]
# engine options of a case (group, field, value) on top of the defaults (`--case 'heading hold'`)
CASE_PARAMS = {"400 mm/s with heading hold": (("balance", "headingHold", True),)}
# the 2026 cases (350/400 mm/s, and sideways/turning raised by 4/3 like forward 300 -> 400)


def _machine() -> str:
    return f"{platform.machine()} {platform.python_implementation()} {platform.python_version()}"


def _falls_run(vx, vy, vt, seconds, seed, options=()) -> tuple[bool, float, float, bool]:
    """One falls run (a job for naokit.executor): (fell, speed error [%], compute fraction, fell at a
    goal post); `options`: (group, field, value) engine options on top of the defaults."""
    from naokit.walk.run import walk_with_request

    params = WalkParams()
    for group, name, value in options:
        setattr(getattr(params, group), name, value)
    r = walk_with_request(vx, vy, vt, seconds, offsets="zero", seed=seed, params=params)
    return bool(r.fell), float(r.speed_error_pct), float(r.compute_median_ms / r.cycle_ms), bool(r.at_goal_post)


def _sweep(jobs, executor, what: str) -> list:
    """Run executor jobs (each carrying the driver's simulator realism); a failed job is an error."""
    from naokit.executor import Job, run_jobs
    from naokit.walk import simio

    realism = simio.current_realism()
    wrapped = [Job(j.key, simio.call_in_realism, (realism, j.fn, *j.args), j.kwargs, j.seed) for j in jobs]
    sweep = run_jobs(wrapped, executor, close=False)
    if sweep.failures:
        f = sweep.failures[0]
        raise RuntimeError(f"{what} {f['key']} (seed {f['seed']}) failed: {f['error']}")
    return sweep.results


def bench_falls(runs: int = 20, seconds: float = 30.0, seed: int = 1, cases=None, progress=None,
                executor=None) -> dict:
    """`executor` (naokit.executor, default serial) runs the independent runs (robot seeds
    1000 x seed + i, i = 0..runs-1, the same in every case)."""
    from naokit.executor import Job

    cases = list(cases or FALL_CASES)
    jobs = [Job(f"{name}/{i}", _falls_run, (vx, vy, vt, seconds, seed * 1000 + i, CASE_PARAMS.get(name, ())),
                seed=seed * 1000 + i)
            for name, vx, vy, vt in cases for i in range(runs)]
    results = _sweep(jobs, executor, "falls run")
    rows = []
    for c, (name, _vx, _vy, _vt) in enumerate(cases):
        falls, at_post, errs, comp = 0, 0, [], []
        for i, (fell, err, frac, post) in enumerate(results[c * runs:(c + 1) * runs]):
            falls += fell
            at_post += post
            if not fell:
                errs.append(err)
            comp.append(frac)
            if progress:
                progress(f"{name} run {i + 1}/{runs}: fell={fell} speed error {err:+.1f} %")
        e = np.asarray(errs)
        rows.append({"case": name, "runs": runs, "seconds": seconds, "falls": falls, "falls_at_goal_post": at_post,
                     "speed_error_pct_mean": float(e.mean()) if len(e) else None,
                     "speed_error_pct_max_abs": float(np.abs(e).max()) if len(e) else None,
                     "compute_fraction_median": float(np.median(comp)),
                     "no_fall": falls == 0, "speed_within_10pct": bool(len(e) and np.abs(e).max() <= 10.0)})
    table = [[r["case"], r["runs"], r["seconds"], r["falls"], r["falls_at_goal_post"],
              None if r["speed_error_pct_mean"] is None else round(r["speed_error_pct_mean"], 1),
              None if r["speed_error_pct_max_abs"] is None else round(r["speed_error_pct_max_abs"], 1)] for r in rows]
    return {"benchmark": "falls", "target": "no fall in 20 runs of 30 s per case; achieved speed within 10 %",
            "rows": rows, "machine": _machine(), "seeds": f"robot seeds {seed * 1000}..{seed * 1000 + runs - 1}",
            "scene_set": "straight request walks from (-5, 3) facing +x (zero offsets); a walk that drifts 2 m "
                         "sideways reaches the far goal post (falls there are counted apart)",
            "tables": [{"name": "falls", "title": f"Falls and achieved speed (ground truth, steady state), {runs} runs "
                                                  f"of {seconds:.0f} s per case",
                        "columns": ["case", "runs", "seconds", "falls", "of which at a goal post",
                                    "speed error mean [%]", "speed error max |%|"],
                        "rows": table}]}


def _push_trial(speed, t, params, force_n, duration_s, direction, seed) -> bool:
    """One push trial (a job for naokit.executor): did the robot fall?"""
    from naokit.walk.run import walk_with_request

    return bool(walk_with_request(speed, 0.0, 0.0, t + 3.0, params=params, push_n=force_n, push_at_s=t,
                                  push_duration_s=duration_s, push_direction=direction, seed=seed).fell)


PUSH_DIRECTIONS = (("from the right", math.pi / 2), ("from the left", -math.pi / 2),
                   ("from behind", 0.0), ("from the front", math.pi))  # push direction rel. to the heading


EARLY_TOUCHDOWN_ACCEL = 3.0  # [m/s^2] the early touch-down's variant (tuned on robot seeds 301-312)


PUSH_VARIANTS = (("lateral + impulse recovery + tilt compensation + step adjustment (default)", True, True, True, True),
                 ("impulse recovery + tilt compensation + step adjustment (previous default)", True, True, True, False),
                 ("tilt compensation + step adjustment", True, True, False, False),
                 ("ankle gyro feedback only (reference)", False, False, False, False))


def _push_plan(trials: int, seed: int, dirs) -> list:
    """(push time, direction, robot seed) per trial: times 3.0-3.5 s after the request from rng(seed)."""
    rng = np.random.default_rng(seed)
    return [(3.0 + float(rng.uniform(0.0, 0.5)), dirs[i % len(dirs)], seed * 1000 + i) for i in range(trials)]


def _push_variant(plan, dirs, p, speed, force_n, duration_s, label, executor, progress) -> tuple[int, dict]:
    """Run one engine variant over a push plan: (survived, {direction: [survived, trials]})."""
    from naokit.executor import Job

    jobs = [Job(f"{label}/{k}", _push_trial, (speed, t, p, force_n, duration_s, d[1], s), seed=s)
            for k, (t, d, s) in enumerate(plan)]
    results = _sweep(jobs, executor, "push trial")
    survived = 0
    per_dir = {name: [0, 0] for name, _ in dirs}
    for k, ((_t, d, _s), fell) in enumerate(zip(plan, results, strict=True)):
        survived += not fell
        per_dir[d[0]][0] += not fell
        per_dir[d[0]][1] += 1
        if progress:
            progress(f"{label} trial {k + 1}/{len(plan)}: {d[0]} fell={fell}")
    return survived, per_dir


def bench_push(trials: int = 20, force_n: float = 20.0, duration_s: float = 0.1, speed: float = 0.30,
               seed: int = 1, progress=None, executor=None, directions: str = "all",
               params: WalkParams | None = None, variants: str = "all", also_seeds=None,
               also_trials: int | None = None) -> dict:
    """Pushes at random gait phases (3.0-3.5 s after the request), the directions in turn
    (`directions`: "all" = right, left, behind, front; "lateral" = right, left); robot seeds
    1000 x seed + k. `executor` (naokit.executor, default serial) runs the independent trials.
    `params`: the engine the variants start from (default: the defaults); `variants`: "all" (the
    default engine and the three earlier ones, same pushes) or "default" (the default engine only);
    `also_seeds`: further seed sets (`also_trials` pushes each, default `trials`) on which the default
    engine alone runs (the second table, `push_sets`, one row per seed set)."""
    dirs = PUSH_DIRECTIONS if directions == "all" else PUSH_DIRECTIONS[:2]
    plan = _push_plan(trials, seed, dirs)
    rows, table, sets = [], [], []
    chosen = PUSH_VARIANTS if variants == "all" else PUSH_VARIANTS[:1]
    for label, tilt_comp, step_adj, impulse, lateral in chosen:
        p = (params or WalkParams()).copy()
        p.balance.stepAdjustment = step_adj
        p.balance.swingTiltCompensation = tilt_comp
        p.balance.impulseRecovery = impulse
        p.balance.lateralRecovery = lateral
        survived, per_dir = _push_variant(plan, dirs, p, speed, force_n, duration_s, label, executor, progress)
        rows.append({"case": label, "trials": trials, "force_n": force_n, "duration_s": duration_s,
                     "survived": survived, "survival_pct": 100.0 * survived / trials,
                     "survived_by_direction": {n: f"{a}/{b}" for n, (a, b) in per_dir.items()}})
        table.append([label] + [f"{a}/{b}" for a, b in per_dir.values()] + [f"{survived}/{trials}"])
        if label == PUSH_VARIANTS[0][0]:
            sets.append([f"{seed * 1000}..{seed * 1000 + trials - 1}, rng({seed})"] + table[-1][1:])
    default = (params or WalkParams()).copy()
    for sd in also_seeds or []:
        n = also_trials or trials
        survived, per_dir = _push_variant(_push_plan(n, sd, dirs), dirs, default, speed, force_n, duration_s,
                                          f"seed set {sd}", executor, progress)
        rows.append({"case": f"{PUSH_VARIANTS[0][0]}, seed set {sd}", "trials": n, "force_n": force_n,
                     "duration_s": duration_s, "survived": survived, "survival_pct": 100.0 * survived / n,
                     "survived_by_direction": {k: f"{a}/{b}" for k, (a, b) in per_dir.items()}})
        sets.append([f"{sd * 1000}..{sd * 1000 + n - 1}, rng({sd})"] + [f"{a}/{b}" for a, b in per_dir.values()]
                    + [f"{survived}/{n}"])
    seeds = f"robot seeds {seed * 1000}..{seed * 1000 + trials - 1}, push times from rng({seed})" + "".join(
        f"; {sd * 1000}..{sd * 1000 + (also_trials or trials) - 1}, rng({sd})" for sd in also_seeds or [])
    title = f"{force_n:.0f} N / {duration_s:.1f} s pushes on the torso at {speed * 1000:.0f} mm/s"
    return {"benchmark": "push", "target": ">= 18/20 pushes of 20 N / 0.1 s survived at 300 mm/s (lateral and frontal)",
            "rows": rows, "machine": _machine(), "speed_mm_s": speed * 1000.0, "seeds": seeds,
            "scene_set": f"straight walks at {speed * 1000:.0f} mm/s from (-5, 3), one push per walk",
            "tables": [{"name": "push", "title": f"{title}: survived per direction",
                        "columns": ["engine"] + [n for n, _ in dirs] + ["all"], "rows": table},
                       {"name": "push_sets", "title": f"{title}, the default engine on each seed set: survived",
                        "columns": ["robot seeds, push times"] + [n for n, _ in dirs] + ["all"], "rows": sets}]}


def bench_deviation(runs: int = 10, speed_mm_s: float = 150.0, distance_mm: float = 2000.0, seed: int = 1,
                    progress=None, executor=None) -> dict:
    from naokit.walk.evaluation import evaluate_straight_walk

    rows = []
    for offsets in ("zero", "factory"):
        res = evaluate_straight_walk(speed_mm_s, distance_mm, runs, offsets, None, seed,
                                     progress=(lambda i, n, r, o=offsets: progress(f"{o} run {i}/{n}: {r.deviation_deg_per_mm:+.5f} deg/mm")) if progress else None,
                                     executor=executor)
        rows.append({"case": f"{offsets} offsets", "runs": runs, "falls": res.falls,
                     "mean_abs_deviation_deg_per_mm": res.mean_abs_deviation_deg_per_mm,
                     "deviations_deg_per_mm": [r.deviation_deg_per_mm for r in res.runs]})
    return {"benchmark": "deviation", "reference": "report Table 4.2 (factory calibration): 0.0118 deg/mm",
            "target": "zero offsets <= 0.001 deg/mm; factory offsets walk measurable curves", "rows": rows,
            "machine": _machine()}


def bench_odometry(runs: int = 5, distance_mm: float = 3000.0, speed_mm_s: float = 150.0, seed: int = 1,
                   progress=None, executor=None) -> dict:
    from naokit.walk.evaluation import evaluate_straight_walk

    rows = []
    for offsets in ("zero", "factory"):
        res = evaluate_straight_walk(speed_mm_s, distance_mm, runs, offsets, None, seed, start_mm=(-3500.0, 2000.0),
                                     heading=0.0, executor=executor)
        ok = [r for r in res.runs if not r.fell]
        d = [r.odometry_distance_error_pct for r in ok]
        h = [abs(r.odometry_heading_error_deg) for r in ok]
        rows.append({"case": f"{offsets} offsets", "runs": runs, "falls": res.falls,
                     "distance_error_pct_mean": float(np.mean(d)) if ok else None,
                     "distance_error_pct_max": float(np.max(d)) if ok else None,
                     "heading_error_deg_mean_abs": float(np.mean(h)) if ok else None,
                     "heading_error_deg_max_abs": float(np.max(h)) if ok else None})
        if progress:
            progress(f"{offsets}: {rows[-1]}")
    return {"benchmark": "odometry", "target": "zero offsets: <= 5 % distance and <= 5 deg heading after 3 m",
            "rows": rows, "machine": _machine()}


def bench_compute(seconds: float = 20.0, seed: int = 1) -> dict:
    """Engine CPU time per cycle (thread time, so other processes on the machine do not
    count), and the share of it spent in the robot package's leg IK."""
    from naokit.robot import ik as ik_module
    from naokit.walk import engine as engine_module
    from naokit.walk.run import walk_with_request

    rows = []
    for name, vx, vy, vt in (("forward 150 mm/s", 0.15, 0.0, 0.0), ("turning 60 deg/s", 0.0, 0.0, math.radians(60))):
        ik_times: list[float] = []
        orig = engine_module.leg_ik

        def timed(*a, _orig=orig, _times=ik_times, **k):
            t0 = time.thread_time()
            out = _orig(*a, **k)
            _times.append(time.thread_time() - t0)
            return out

        engine_module.leg_ik = timed
        try:
            r = walk_with_request(vx, vy, vt, seconds, seed=seed)
        finally:
            engine_module.leg_ik = orig
        n_cycles = max(1, len(ik_times) // 2)
        ik_per_cycle = 1000.0 * float(np.sum(ik_times)) / n_cycles
        rows.append({"case": name, "cycle_ms": r.cycle_ms, "compute_median_ms": r.compute_median_ms,
                     "compute_p95_ms": r.compute_p95_ms, "fraction_median": r.compute_median_ms / r.cycle_ms,
                     "leg_ik_ms_per_cycle_mean": ik_per_cycle,
                     "without_ik_fraction": max(0.0, r.compute_median_ms - ik_per_cycle) / r.cycle_ms})
    del ik_module
    return {"benchmark": "compute", "target": "median <= 10 % of the control cycle", "rows": rows,
            "machine": _machine()}


def run_on_executor(args, n_jobs: int, call) -> dict:
    """`call(executor)` on the executor the CLI options ask for (`--workers N`, `--ray`); the
    result gains `"executor": {"kind", "workers"}` and `"wall_seconds"`."""
    from naokit.executor import executor_from_args

    executor = executor_from_args(args, n_jobs)
    t0 = time.perf_counter()
    try:
        res = call(executor)
    finally:
        executor.close()
    return res | {"executor": {"kind": executor.kind, "workers": executor.workers},
                  "wall_seconds": round(time.perf_counter() - t0, 3)}


BENCHMARKS = {"falls": bench_falls, "push": bench_push, "deviation": bench_deviation,
              "odometry": bench_odometry, "compute": bench_compute}


def format_table(result: dict) -> str:
    rows = result["rows"]
    keys = list(rows[0].keys())
    keys = [k for k in keys if not isinstance(rows[0][k], list)]

    def fmt(v):
        if isinstance(v, float):
            return f"{v:.5f}" if abs(v) < 0.1 else f"{v:.2f}"
        return str(v)

    widths = [max(len(k), *(len(fmt(r[k])) for r in rows)) for k in keys]
    lines = [f"benchmark {result['benchmark']}: target {result['target']}"]
    if "reference" in result:
        lines.append(f"reference: {result['reference']}")
    lines.append("  ".join(k.ljust(w) for k, w in zip(keys, widths, strict=True)))
    for r in rows:
        lines.append("  ".join(fmt(r[k]).ljust(w) for k, w in zip(keys, widths, strict=True)))
    lines.append(f"machine: {result['machine']}")
    return "\n".join(lines)
