"""The planned field-line sweep's rows inside the head's anti-collision range: rows that keep their
pitch and narrow in yaw (`planned`, the default: a pose may leave its row's pitch by at most
`naokit.vision.matrix.sweep.MAX_PITCH_SHIFT`) against rows flattened to the nearest reachable
pitch at every yaw (`planned-flat`), same robots, same faults.

Per robot seed (the same set as `naokit camera shoot --sim --seed S --kind lines`: faults drawn
like real robots, the simulated robot's own joint play and encoder quantum, MuJoCo renders) both
sweeps are shot and fitted (`calibrate_lines`, hulks9, readings modelled). Judged on the
simulator's truth: the RMS of the offsets against the truth in the fitted parameterisation
(`equivalent_line_truth`), and how well the fit's per-pose reading errors follow the true ones
(the correlation over the poses of fitted and true HeadYaw / HeadPitch reading errors, true =
true joint angle - recorded reading, both without their mean: the constant part is the encoder
offset). Seeds 1-7 are the ones the row rule was chosen on (tuning seeds of the sweep, said in
docs/camera-matrix.md); the held-out robots of the line calibration are 201-210
(`camera_lines_bench`).

    naokit bench camera_lines_rows --args="--seeds 1-7 --workers 2"
"""

from __future__ import annotations

import math
import statistics
import tempfile
from pathlib import Path

import numpy as np

from naokit.benchmark import run_script, tables_text
from naokit.errors import InputError
from naokit.executor import Job, add_executor_options, executor_from_args, run_jobs

SWEEPS = ("planned", "planned-flat")


def _seeds(text: str) -> list[int]:
    out: list[int] = []
    try:
        for part in text.split(","):
            a, _, b = part.partition("-")
            out += list(range(int(a), int(b) + 1)) if b else [int(a)]
    except ValueError:
        raise InputError(f"--seeds: {text!r} (use e.g. 1-7 or 1,3,5)") from None
    if not out or min(out) < 0 or len(out) > 200:
        raise InputError(f"--seeds: {text!r} (1 to 200 seeds >= 0)")
    return out


def _corr(a: np.ndarray, b: np.ndarray) -> float | None:
    if len(a) < 3 or float(np.std(a)) == 0.0 or float(np.std(b)) == 0.0:
        return None
    return float(np.corrcoef(a, b)[0, 1])


def one(seed: int, sweep: str, folder: str) -> dict:
    from naokit.vision.adapters.sim_shots import LineShootConfig, shoot_lines
    from naokit.vision.matrix.lines import calibrate_lines, equivalent_line_truth, line_truth

    ss, _ = shoot_lines(Path(folder) / f"lines{seed}_{sweep}", seed, LineShootConfig(sweep=sweep))
    gt = ss.read_ground_truth()
    res = calibrate_lines(ss, "hulks9")
    lt = line_truth(gt)
    eq = equivalent_line_truth(lt["offsets"], res.names, lt["torso_attitude"], lt["imu_tilt_error"])
    err = [math.degrees(res.offsets[n] - eq[n]) for n in res.names]
    truth = {s["image"]: s["head_true_rad"] for s in gt["shots"]}
    recorded = {s.image: (s.head_yaw, s.head_pitch) for s in ss.shots}
    fitted = np.array([r[:2] for _, r in res.pose_readings])
    true = np.array([[math.degrees(truth[imgs[0]][i] - recorded[imgs[0]][i]) for i in range(2)]
                     for imgs, _ in res.pose_readings])
    true -= true.mean(axis=0)
    pitches = [s.head_pitch for s in ss.shots]
    return {"seed": seed, "sweep": sweep, "poses": len(res.pose_readings), "robot_seconds": ss.robot_seconds,
            "head_pitch_span_deg": math.degrees(max(pitches) - min(pitches)),
            "rms_deg": math.sqrt(float(np.mean(np.square(err)))), "worst_deg": float(np.max(np.abs(err))),
            "corr_head_yaw": _corr(fitted[:, 0], true[:, 0]), "corr_head_pitch": _corr(fitted[:, 1], true[:, 1])}


def _mean(v):
    v = [x for x in v if x is not None]
    return round(statistics.fmean(v), 3) if v else None


def run(a, progress) -> dict:
    seeds = _seeds(a.seeds)
    jobs = [(s, w) for s in seeds for w in SWEEPS]
    executor = executor_from_args(a, len(jobs))
    with tempfile.TemporaryDirectory(prefix="naokit_rows_") as tmp:
        sweep = run_jobs([Job(f"seed={s} {w}", one, (s, w, tmp), seed=s) for s, w in jobs], executor, progress=True)
    if sweep.failures:
        raise InputError(f"camera_lines_rows: {sweep.failures[0]['key']} failed: {sweep.failures[0]['error']}")
    rows = sweep.results
    by = {w: [r for r in rows if r["sweep"] == w] for w in SWEEPS}
    summary = [[w, len(by[w]), round(statistics.fmean(r["head_pitch_span_deg"] for r in by[w]), 1),
                _mean([r["corr_head_yaw"] for r in by[w]]), _mean([r["corr_head_pitch"] for r in by[w]]),
                round(float(np.median([r["rms_deg"] for r in by[w]])), 3), round(max(r["rms_deg"] for r in by[w]), 3),
                sum(r["worst_deg"] <= 0.1 for r in by[w])] for w in SWEEPS]
    per_seed = [[s, *[v for w in SWEEPS for r in by[w] if r["seed"] == s
                      for v in (None if r["corr_head_yaw"] is None else round(r["corr_head_yaw"], 2),
                                round(r["rms_deg"], 3))]] for s in seeds]
    seed_text = a.seeds
    return {"command": f"naokit bench camera_lines_rows --args=\"--seeds {seed_text}\"", "seeds": seeds,
            "scene_set": "hsl2026-small, standard pose, robots as `camera shoot --sim --seed S --kind lines`; "
                         "seeds the row rule was chosen on (tuning)",
            "robots": rows,
            "tables": [
                {"name": "summary", "title": f"Planned sweep rows inside the head limits: kept (planned) vs flattened "
                 f"(planned-flat), seeds {seed_text} (tuning seeds of the row rule)",
                 "columns": ["sweep", "robots", "head pitch span [deg]", "corr per-pose HeadYaw (mean)",
                             "corr per-pose HeadPitch (mean)", "median offset RMS [deg]", "worst offset RMS [deg]",
                             "robots with every offset <= 0.1 deg"], "rows": summary},
                {"name": "per_seed", "title": "Per robot: per-pose HeadYaw correlation and offset RMS [deg]",
                 "columns": ["seed", *[f"{w} {c}" for w in SWEEPS for c in ("corr HeadYaw", "RMS [deg]")]],
                 "rows": per_seed}]}


def _options(p) -> None:
    p.add_argument("--seeds", default="1-7", help="robot seeds, e.g. 1-7 or 1,3,5 (default 1-7)")
    add_executor_options(p)


if __name__ == "__main__":
    raise SystemExit(run_script(__doc__, _options, run, tables_text, seed_default=None))


