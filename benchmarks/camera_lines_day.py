"""The day's camera stages alone on the day's simulated robots: per robot seed, `naokit day --robot sim
--robot-seed S --only camera-settings camera-matrix --json` in a fresh folder (the same robot, lighting,
camera settings and field-line shots as the whole day, which `benchmarks/day_bench.py` runs), and the
camera-matrix stage's errors against the day's target: every camera offset <= 0.1 deg.

    naokit bench camera_lines_day --args="--seeds 1 2 3"
    naokit bench camera_lines_day --args="--seeds 1 2 3 21 22 23 --jobs 2"   # + the day bench's robots
    naokit bench camera_lines_day --args="--seeds 1 2 3 21 22 23 36 37 38 39 40 41 --jobs 2"
    naokit bench camera_lines_day --args="--seeds 1 21 --jobs 2 --work out/camdays"   # resumable

Robot seeds 1-3 are the day's (held out: the sweep and the solver were chosen on robots 3, 5, 7 of
`camera_lines_bench`, a different robot family); `DAY_SEEDS` (1-3, 21-23) are the robots this
benchmark reported before (their pan errors - robots 1 and 21 - motivated the per-pose readings
model: they are no longer held out for it), every other seed is reported as "fresh" (36-41: day
robots no benchmark had used). Beside the day's estimate (readings modelled, the default) the same
images are refitted by `naokit camera calibrate DIR --readings fixed` (the previous model) - the
before/after on identical shots - and each camera pan's correlation with the robot's yaw is shown
for both. Hard robots (a camera mounting offset above `HARD_DEG`) are tabulated apart. Errors are against the truth in the fitted
parameterisation (`naokit.vision.matrix.lines.equivalent_line_truth`: the mounting faults plus what
BodyRoll/BodyTilt also carry - the accelerometer bias's tilt and a HeadYaw offset on the leaning
torso); the column "mounting only" judges the same estimate against the mounting faults alone, to
show how much of the old 0.3-0.8 deg was the truth's bookkeeping. The machine is shared and loaded:
wall times are not comparable between runs (CPU seconds beside).
"""

from __future__ import annotations

import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from naokit import cli_common as cc
from naokit.benchmark import run_script, tables_text


def _options(ap) -> None:
    ap.add_argument("--seeds", type=cc.seed, nargs="+", default=[1, 2, 3], help="robot seeds (default: 1 2 3)")
    ap.add_argument("--realism", choices=("ideal", "realistic"), default="realistic",
                    help="the simulated robot's realism (default: realistic, the day's default)")
    ap.add_argument("--jobs", type=cc.positive_int(2), default=1, help="robots at a time (processes, at most 2)")
    ap.add_argument("--work", type=cc.output_dir, default=None, metavar="DIR",
                    help="keep each robot's day folder in DIR/robot-S; a rerun reuses a robot whose camera-matrix "
                         "stage finished there (resumable; default: temporary folders)")


DAY_SEEDS = (1, 2, 3, 21, 22, 23)
HARD_DEG = 4.0  # as camera_lines_bench: a camera mounting offset above this is the tail of real heads


def _finished(day: Path) -> subprocess.CompletedProcess | None:
    """A robot whose camera-matrix stage finished in `day` (a kept folder): its stages as `naokit day
    --json` prints them."""
    stages = []
    for name in ("camera-settings", "camera-matrix"):
        f = day / "stages" / f"{name}.json"
        try:
            st = json.loads(f.read_text())
        except (OSError, json.JSONDecodeError):
            return None
        if st.get("status") != "ok":
            return None
        stages.append({"name": st["name"], "status": st["status"], "wall_seconds": st.get("wall_seconds"),
                       "cpu_seconds": st.get("cpu_seconds"), "summary": st.get("summary"), **(st.get("numbers") or {})})
    return subprocess.CompletedProcess([], 0, json.dumps({"stages": stages, "reused": str(day)}), "")


def _day(seed: int, realism: str, progress, work: str | None = None) -> tuple:
    progress(f"camera stages of robot seed {seed} ...")
    with tempfile.TemporaryDirectory(prefix="naokit-cam-") as tmp:
        base = Path(work) / f"robot-{seed}" if work else Path(tmp)
        base.mkdir(parents=True, exist_ok=True)
        t0 = time.perf_counter()
        day = base / "day"
        proc = _finished(day) if work else None
        if proc is None:
            proc = subprocess.run([sys.executable, "-m", "naokit", "day", "--robot", "sim", "--robot-seed", str(seed),
                                   "--realism", realism, "--out", str(day), "--only",
                                   "camera-settings", "camera-matrix", "--json"], capture_output=True, text=True)
        wall = time.perf_counter() - t0
        shots = day / "camera-matrix" / "shots"
        fixed = None
        kept = base / "fixed.json"
        if work and kept.is_file():
            fixed = json.loads(kept.read_text())
        elif proc.returncode == 0 and shots.is_dir():  # the previous model on the same images
            f = subprocess.run([sys.executable, "-m", "naokit", "camera", "calibrate", str(shots), "--readings", "fixed",
                                "--params", "hulks9", "--calibration", str(base / "fixed.toml"),
                                "--out", str(base / "fixed"), "--no-overlays", "--json"],
                               capture_output=True, text=True)
            try:
                fixed = json.loads(f.stdout) if f.returncode == 0 else {"error": (f.stderr.strip().splitlines() or ["?"])[-1]}
            except json.JSONDecodeError:
                fixed = {"error": "no JSON"}
            if work and "error" not in fixed:
                from naokit.fileio import atomic_write_json

                atomic_write_json(kept, fixed)
        return proc, wall, fixed


def _pan_corr(d: dict) -> float | None:
    c = d.get("pan_yaw_correlation") or {}
    return round(max(abs(v) for v in c.values()), 3) if c else None


def run(args, progress) -> dict:
    from concurrent.futures import ThreadPoolExecutor

    rows, stages, summary_in = [], [], []
    with ThreadPoolExecutor(args.jobs) as pool:  # each robot's day is its own process
        days = list(pool.map(lambda s: _day(s, args.realism, progress, args.work), args.seeds))
    for seed, (proc, wall, fixed) in sorted(zip(args.seeds, days, strict=True), key=lambda t: t[0]):
        try:
            day = json.loads(proc.stdout)
        except json.JSONDecodeError:
            day = {"error": (proc.stderr.strip().splitlines() or ["no output"])[-1]}
        cm = next((s for s in day.get("stages", []) if s.get("name") == "camera-matrix"), {})
        cm = {**cm, "seed": seed, "bench_wall_seconds": round(wall, 1), "fixed_readings": fixed}
        stages.append(cm)
        group = "day" if seed in DAY_SEEDS else "fresh"
        if "offset_error_deg" not in cm:
            rows.append([seed, group, cm.get("status", "failed"), day.get("error", cm.get("error", "-")),
                         "", "", "", "", "", "", ""])
            continue
        err = cm["offset_error_deg"]
        mount = max(abs(cm["estimated_deg"][n] - cm["mounting_deg"][n]) for n in err)
        worst = max(err, key=lambda n: abs(err[n]))
        hard = max(abs(v) for n, v in cm["mounting_deg"].items() if n.startswith("Camera")) > HARD_DEG
        fixed_worst = None
        if fixed and "offsets_deg" in fixed and fixed.get("true_offsets_deg"):
            fixed_worst = round(max(abs(fixed["offsets_deg"][n] - fixed["true_offsets_deg"][n]) for n in fixed["params"]), 3)
        corr = _pan_corr(cm)
        if corr is None:  # a result of the previous code: the strongest partner's correlation
            corr = round(max(abs(cm["observability"][n]["correlation"]) for n in err if "Pan" in n), 3)
        rows.append([seed, group + (", hard" if hard else ""), round(cm["max_offset_error_deg"], 3),
                     f"{worst} {err[worst]:+.3f}", round(cm["rms_offset_error_deg"], 3), round(mount, 3), fixed_worst,
                     corr, _pan_corr(fixed or {}), round(cm["robot_seconds"], 1), len(cm.get("shots_without_lines", []))])
        summary_in.append((group, hard, cm["max_offset_error_deg"], fixed_worst))
    table = {"name": "day_camera", "title": f"The day's camera-matrix stage (field lines, hulks9, planned sweep, per-pose "
             f"readings modelled) on the day's robots {', '.join(map(str, sorted(args.seeds)))} (realism {args.realism}; "
             "target: every offset <= 0.1 deg); 'readings fixed' = the previous model refitted on the same images",
             "columns": ["robot seed", "set", "worst offset error [deg]", "worst parameter", "RMS error [deg]",
                         "worst vs mounting only [deg]", "worst, readings fixed [deg]",
                         "max |corr(pan, robot yaw)|", "max |corr(pan, robot yaw)|, readings fixed", "robot seconds",
                         "images without lines"],
             "rows": rows}
    srows = []
    for group in ("day", "fresh"):
        for hard in (False, True):
            sel = [r for r in summary_in if r[0] == group and r[1] == hard]
            if not sel:
                continue
            fx = [r[3] for r in sel if r[3] is not None]
            srows.append([group, "hard" if hard else "easy", len(sel), round(max(r[2] for r in sel), 3),
                          f"{sum(1 for r in sel if r[2] <= 0.1)}/{len(sel)}",
                          round(max(fx), 3) if fx else None, f"{sum(1 for v in fx if v <= 0.1)}/{len(fx)}" if fx else None])
    summary = {"name": "day_camera_summary", "title": "The day's camera-matrix stage per robot set (day: robots "
               f"{', '.join(map(str, DAY_SEEDS))} reported before; fresh: never used before; hard: a camera offset > "
               f"{HARD_DEG:g} deg)",
               "columns": ["robots", "case", "count", "worst offset error [deg]", "every offset <= 0.1 deg",
                           "worst, readings fixed [deg]", "every offset <= 0.1 deg, readings fixed"],
               "rows": srows}
    return {"command": "naokit bench camera_lines_day --args=\"--seeds " + " ".join(map(str, sorted(args.seeds))) + "\"",
            "seeds": sorted(args.seeds), "realism": args.realism,
            "scene_set": "the day's simulated robots (SimDayRobot: venue light, camera offsets uniform +-3 deg, "
                         "encoder offsets N(0, 1 deg)), hsl2026-small, standard pose", "stages": stages,
            "day_seeds": list(DAY_SEEDS), "tables": [table, summary]}


if __name__ == "__main__":
    raise SystemExit(run_script(__doc__, _options, run, tables_text, seed_default=None))
