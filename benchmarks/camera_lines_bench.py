"""Camera-matrix calibration on simulated robots with real-robot-like camera offsets: field lines
(MuJoCo-rendered honest shots) vs chessboard vs the report's 5-parameter model, same robots.

Per robot (seed s; held out: the method's settings - solver, sweep rows - were chosen on seeds 3, 5, 7
and on the dense head grids of seeds 201/203 (an exploration; 201/203 stay in the headline, reported
per robot), the robot under `--realism` (default realistic: IMU biases, joint play, set-down error)):
  1. faults drawn like real robots (`naokit.vision.adapters.sim_shots.draw_real_faults`: HULKs-like
     camera corrections, IMU mounting error, encoder offsets N(0, 1 deg));
  2. field lines: `shoot_lines` with the `--sweep` (default `planned`, 4 head-pitch rows) and, for the
     comparison, `--compare-sweep` (default `bhuman5`, B-Human's 2 pitches), both cameras, MuJoCo render
     of the robot as it stands; `calibrate_lines` with `hulks9` (default) and `bhuman6` (per-pose
     readings modelled, the default) and, on the same images, `hulks9` with the readings fixed (the
     previous model: the recorded head angles / IMU taken as exact);
  3. chessboard: the same true offsets rendered by the homography renderer (exact projection through
     the solver's own chain - NOT honest shots: the floor of that method) and fitted by least squares
     (all determined offsets) and by the report's (1+1)-EA on the report's 5 parameters per camera.
Errors are against the truth in each fitted parameterisation (`equivalent_line_truth`: with the
torso's lean and the IMU's bias tilt from the shot set's ground truth / `camera_matrix.equivalent_truth`);
RMS and worst over the fitted camera/body offsets. Hard robots (a true camera offset above
`HARD_DEG`, the tail of real heads) are tabulated apart from the easy ones.

    naokit bench camera_lines_bench --args="--robots 10 --workers 2"
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

FIRST_SEED = 201
HARD_DEG = 4.0
TUNING_SEEDS = (3, 5, 7)
# the sweep's pitch rows were explored on dense head grids of these robots (the rows, not the
# robots' errors, were looked at); they stay in the headline and are also left out in "untouched"
EXPLORED_SEEDS = (201, 203)


def _errors(est: dict, truth: dict, names) -> tuple[float, float]:
    e = np.array([math.degrees(est[n] - truth[n]) for n in names])
    return float(np.sqrt(np.mean(e**2))), float(np.max(np.abs(e)))


def _lines(ss, truth: dict, lt: dict, ps: str, observations, readings: str = "modelled") -> dict:
    from naokit.vision.matrix.lines import calibrate_lines, equivalent_line_truth

    t0 = time.process_time()
    try:
        r = calibrate_lines(ss, ps, observations=observations, readings=readings)
    except Exception as exc:  # a refused calibration is a result of the benchmark
        return {"error": str(exc)}
    eq = equivalent_line_truth(truth, r.names, lt["torso_attitude"], lt["imu_tilt_error"])
    rms, worst = _errors(r.offsets, eq, r.names)
    ob = r.observability
    return {"rms_deg": rms, "worst_deg": worst, "px_after": r.rms_px_after,
            "near_px_before": r.near_px_before, "near_px_after": r.near_px_after,
            "far_px_before": r.far_px_before, "far_px_after": r.far_px_after,
            "cpu_s": time.process_time() - t0, "shots_used": r.shots_used,
            "shots_without_lines": len(r.shots_without_lines), "condition": ob.condition,
            "observability": ob.to_dict(), "pan_yaw_correlation": r.pan_yaw_correlation,
            "errors_deg": {n: round(math.degrees(r.offsets[n] - eq[n]), 4) for n in r.names}}


def one_robot(seed: int, folder: str, chessboard: bool, sweeps: list[str], realism: str) -> dict:
    from naokit.sim.realism import parse, use
    from naokit.vision.adapters.sim_shots import (
        LineShootConfig,
        draw_real_faults,
        shoot_lines,
        true_offsets,
    )
    from naokit.vision.matrix import camera_matrix as cm
    from naokit.vision.matrix.lines import build_line_observations, line_truth

    cpu0 = time.process_time()

    folder = Path(folder)
    faults = draw_real_faults(np.random.default_rng([seed, 31]))
    truth = true_offsets(faults)
    row: dict = {"seed": seed, "true_offsets_deg": {k: round(math.degrees(v), 3) for k, v in truth.items()},
                 "hard": bool(max(abs(math.degrees(v)) for k, v in truth.items() if k.startswith("Camera")) > HARD_DEG),
                 "explored": seed in EXPLORED_SEEDS}
    for k, sweep in enumerate(sweeps):
        t0 = time.process_time()
        with use(parse(realism)):
            ss, _ = shoot_lines(folder / f"lines{seed}_{sweep}", seed, LineShootConfig(sweep=sweep), faults=faults)
        lt = line_truth(ss.read_ground_truth())  # + the torso's lean and the IMU's bias tilt (simulator truth)
        res = {"robot_seconds": ss.robot_seconds, "render_cpu_s": time.process_time() - t0, "images": len(ss.shots),
               "imu_tilt_error_deg": [round(math.degrees(v), 4) for v in lt["imu_tilt_error"]],
               "torso_attitude_deg": [round(math.degrees(v), 4) for v in lt["torso_attitude"]]}
        t1 = time.process_time()
        obs, _ = build_line_observations(ss)  # detected once, fitted with each parameter set
        res["detect_cpu_s"] = time.process_time() - t1
        for ps in (("hulks9", "bhuman6") if k == 0 else ("hulks9",)):
            res[f"lines_{ps}"] = _lines(ss, truth, lt, ps, obs)
        if k == 0:  # the previous model on the same images: the recorded readings taken as exact
            res["lines_hulks9_fixed"] = _lines(ss, truth, lt, "hulks9", obs, readings="fixed")
        row[sweep] = res
    if chessboard:
        from naokit.vision.adapters.board_render import shoot_sim

        try:
            cs = shoot_sim(folder / f"board{seed}", np.random.default_rng([seed, 41]), truth, robot=f"sim-{seed}")
            res = cm.calibrate(cs, ("lsq",), np.random.default_rng(seed))
            rep = res.reports[0]
            rms, worst = _errors(rep.offsets, cm.equivalent_truth(truth, res.names), res.names)
            row["chessboard_lsq"] = {"rms_deg": rms, "worst_deg": worst, "px_after": rep.after.rms,
                                     "near_px_before": rep.before.near, "near_px_after": rep.after.near,
                                     "far_px_before": rep.before.far, "far_px_after": rep.after.far}
            p5 = cm.CalibrationProblem(res.observations, cm.REPORT_PARAMS)
            run5 = cm.solve(p5, "ea", np.random.default_rng(seed))
            off5 = p5.offsets(run5.x)
            rms, worst = _errors(off5, cm.equivalent_truth(truth, cm.REPORT_PARAMS), cm.REPORT_PARAMS)
            after5 = cm.split_errors(p5, off5)
            row["report5_ea"] = {"rms_deg": rms, "worst_deg": worst, "px_after": after5.rms,
                                 "near_px_after": after5.near, "far_px_after": after5.far}
        except Exception as exc:
            row["chessboard_lsq"] = row["report5_ea"] = {"error": str(exc)}
    row["cpu_s"] = time.process_time() - cpu0
    return row


def _get(row: dict, key: tuple[str, ...]):
    v = row
    for k in key:
        v = v.get(k, {}) if isinstance(v, dict) else {}
    return v if v else None


def _summary(title: str, rows: list[dict], key: tuple[str, ...], seconds_key: tuple[str, ...] | None) -> list | None:
    ok = [(_get(r, key), r) for r in rows]
    ok = [(v, r) for v, r in ok if v is not None and "error" not in v]
    if not ok:
        return None
    rms = [v["rms_deg"] for v, _ in ok]
    worst = [v["worst_deg"] for v, _ in ok]
    secs = [_get(r, seconds_key) for _, r in ok] if seconds_key else []
    return [title, f"{len(ok)}/{len(rows)}", round(float(np.median(rms)), 3), round(float(np.max(rms)), 3),
            round(float(np.max(worst)), 3), sum(1 for w in worst if w <= 0.1),
            round(float(np.median([v["px_after"] for v, _ in ok])), 3),
            round(float(np.median(secs)), 1) if secs else None]


def main(argv: list[str] | None = None) -> int:
    from naokit.errors import InputError
    from naokit.executor import Job, ResultStore, make_executor, run_jobs
    from naokit.vision.adapters.sim_shots import SWEEPS

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--robots", type=int, default=10)
    p.add_argument("--first-seed", type=int, default=FIRST_SEED)
    p.add_argument("--sweep", choices=SWEEPS, default="planned", help="head sweep of the headline (default: planned)")
    p.add_argument("--compare-sweep", choices=(*SWEEPS, "none"), default="bhuman5",
                   help="second sweep on the same robots for the comparison (default: bhuman5; none: skip)")
    p.add_argument("--realism", choices=("ideal", "realistic"), default="realistic",
                   help="the simulated robots' realism (default: realistic, the day's default)")
    p.add_argument("--workers", type=int, default=1, help="processes, at most 2 (default: 1)")
    p.add_argument("--store", default=None, metavar="DIR",
                   help="keep each robot's result in DIR; a rerun with the same DIR skips finished robots")
    p.add_argument("--no-chessboard", action="store_true")
    p.add_argument("--json", action="store_true")
    a = p.parse_args(argv)
    try:
        if not 1 <= a.robots <= 100 or not 1 <= a.workers <= 2:
            raise InputError("--robots: 1..100, --workers: 1 or 2")
        if a.compare_sweep == a.sweep:
            raise InputError("--compare-sweep: choose a sweep other than --sweep (or none)")
    except InputError as exc:
        print(json.dumps({"error": str(exc)}) if a.json else f"error: {exc}", file=sys.stdout if a.json else sys.stderr)
        return 2
    sweeps = [a.sweep] + ([] if a.compare_sweep == "none" else [a.compare_sweep])
    seeds = list(range(a.first_seed, a.first_seed + a.robots))
    t0, c0 = time.perf_counter(), time.process_time()
    with tempfile.TemporaryDirectory() as tmp:
        store = ResultStore(Path(a.store) / f"{a.realism}-{'-'.join(sweeps)}-{'no' if a.no_chessboard else ''}cb") \
            if a.store else None
        sweep = run_jobs([Job(f"seed={s}", one_robot, (s, tmp, not a.no_chessboard, sweeps, a.realism), seed=s)
                          for s in seeds], make_executor(workers=a.workers), store=store, progress=True)
    if sweep.failures:
        f = sweep.failures[0]
        print(json.dumps({"error": f"robot {f['seed']}: {f['error']}"}) if a.json else f"error: robot {f['seed']}: {f['error']}",
              file=sys.stdout if a.json else sys.stderr)
        return 1
    rows = sweep.results
    main_s = sweeps[0]
    methods = [((main_s, "lines_hulks9"), f"field lines, hulks9 (default), {main_s} sweep, MuJoCo shots"),
               ((main_s, "lines_hulks9_fixed"), f"field lines, hulks9, readings fixed (before), {main_s} sweep, MuJoCo shots"),
               ((main_s, "lines_bhuman6"), f"field lines, bhuman6, {main_s} sweep, MuJoCo shots")]
    if len(sweeps) > 1:
        methods.append(((sweeps[1], "lines_hulks9"), f"field lines, hulks9, {sweeps[1]} sweep (before), MuJoCo shots"))
    methods += [(("chessboard_lsq",), "chessboard LSQ, homography shots (floor, not honest)"),
                (("report5_ea",), "report's 5-parameter (1+1)-EA, homography shots")]
    cols = ["method", "robots", "median RMS error [deg]", "max RMS error [deg]", "worst offset error [deg]",
            "robots with every offset <= 0.1 deg", "median px after", "robot seconds"]
    tables = []
    untouched = [r for r in rows if r["seed"] not in EXPLORED_SEEDS]
    for name, sel, label in (("methods", rows, "all robots"),
                             ("easy", [r for r in rows if not r["hard"]], f"easy robots (every camera offset <= {HARD_DEG:g} deg)"),
                             ("hard", [r for r in rows if r["hard"]], f"hard robots (a camera offset > {HARD_DEG:g} deg)"),
                             ("untouched", untouched, "robots no setting was looked at (without the sweep-exploration "
                              f"robots {', '.join(map(str, EXPLORED_SEEDS))})")):
        trs = [t for t in (_summary(title, sel, key, (key[0], "robot_seconds") if key[0] in sweeps else None)
                           for key, title in methods) if t is not None]
        tables.append({"name": name, "title": f"camera-matrix offset errors, {label}: robots {seeds[0]}-{seeds[-1]} "
                       f"(realism {a.realism}); target field lines <= 0.1 deg RMS, <= 0.25 deg worst",
                       "columns": cols, "rows": trs})
    # observability per parameter: median std and median |correlation| with its strongest partner
    obs_rows = []
    params = list(next((r[main_s]["lines_hulks9"]["observability"] for r in rows
                        if "observability" in r[main_s]["lines_hulks9"]), {}))
    for n in params:
        line = [n]
        for sw in sweeps:
            ob = [r[sw]["lines_hulks9"]["observability"][n] for r in rows if "observability" in r[sw]["lines_hulks9"]]
            partners = [o["correlated_with"] for o in ob]
            line += [round(float(np.median([o["std_deg"] for o in ob])), 4),
                     round(float(np.median([abs(o["correlation"]) for o in ob])), 3),
                     max(set(partners), key=partners.count)]
        obs_rows.append(line)
    cond = ["condition (unit-norm columns)"]
    for sw in sweeps:
        cs = [r[sw]["lines_hulks9"]["condition"] for r in rows if "condition" in r[sw]["lines_hulks9"]]
        cond += [round(float(np.median(cs)), 1), "", ""]
    obs_rows.append(cond)
    tables.append({"name": "observability", "title": "hulks9 observability per parameter (median over the robots; "
                   "std at the measured point noise - a lower bound, neighbouring points are not independent; "
                   "PoseX/Y/Z in m)",
                   "columns": ["parameter"] + [f"{sw}: {c}" for sw in sweeps for c in ("std [deg]", "|corr|", "partner")],
                   "rows": obs_rows})
    per = [[r["seed"], ("hard" if r["hard"] else "easy") + (", sweep explored" if r["seed"] in EXPLORED_SEEDS else "")]
           + [round(_get(r, (sw, "lines_hulks9", "worst_deg")) or float("nan"), 3) for sw in sweeps]
           + [max(_get(r, (main_s, "lines_hulks9", "errors_deg")) or {"-": 0}, key=lambda n, r=r: abs(
               r[main_s]["lines_hulks9"].get("errors_deg", {}).get(n, 0)))] for r in rows]
    tables.append({"name": "per_robot", "title": "worst offset error per robot [deg], hulks9",
                   "columns": ["seed", "case"] + [f"{sw} sweep" for sw in sweeps] + [f"worst parameter ({main_s})"],
                   "rows": per})
    result = {"command": "naokit bench camera_lines_bench --args=\"" + " ".join(argv if argv is not None else sys.argv[1:])
                         .replace(" --json", "").replace("--json", "").strip() + "\"",
              "seeds": seeds, "tuning_seeds": list(TUNING_SEEDS), "explored_seeds": list(EXPLORED_SEEDS),
              "realism": a.realism, "sweeps": sweeps, "executor": sweep.to_json().get("executor"),
              "cpu_seconds_robots": round(sum(r.get("cpu_s", 0.0) for r in rows), 1),
              "scene_set": "simulated NAOs with real-robot-like camera offsets, hsl2026-small, "
                           "standard pose 1.5 m out from the goal-area corner",
              "wall_seconds": time.perf_counter() - t0, "cpu_seconds_main": time.process_time() - c0,
              "machine": "2 shared cores, loaded by other work: wall times are not comparable between runs",
              "tables": tables, "per_robot": rows}
    if a.json:
        print(json.dumps(result, indent=2, default=float))
    else:
        for t in tables:
            print(t["title"])
            for r in t["rows"]:
                print("  ", r)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
