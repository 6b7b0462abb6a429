"""The day's camera stages alone on the day's simulated robots: per robot seed, `naokit day --robot sim
--robot-seed S --only camera-settings camera-matrix --json` in a fresh folder (the same robot, lighting,
camera settings and field-line shots as the whole day, which `benchmarks/day_bench.py` runs), and the
camera-matrix stage's errors against the day's target: every camera offset <= 0.1 deg.

    naokit bench camera_lines_day --args="--seeds 1 2 3"
    naokit bench camera_lines_day --args="--seeds 1 2 3 21 22 23 --jobs 2"   # + the day bench's robots

Robot seeds 1-3 are the day's (held out: the sweep and the solver were chosen on robots 3, 5, 7 of
`camera_lines_bench`, a different robot family). Errors are against the truth in the fitted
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
from naokit.benchmark import run_script


def _options(ap) -> None:
    ap.add_argument("--seeds", type=cc.seed, nargs="+", default=[1, 2, 3], help="robot seeds (default: 1 2 3)")
    ap.add_argument("--realism", choices=("ideal", "realistic"), default="realistic",
                    help="the simulated robot's realism (default: realistic, the day's default)")
    ap.add_argument("--jobs", type=cc.positive_int(2), default=1, help="robots at a time (processes, at most 2)")


def _day(seed: int, realism: str, progress) -> tuple:
    progress(f"camera stages of robot seed {seed} ...")
    with tempfile.TemporaryDirectory(prefix="naokit-cam-") as tmp:
        t0 = time.perf_counter()
        proc = subprocess.run([sys.executable, "-m", "naokit", "day", "--robot", "sim", "--robot-seed", str(seed),
                               "--realism", realism, "--out", str(Path(tmp) / "day"), "--only",
                               "camera-settings", "camera-matrix", "--json"], capture_output=True, text=True)
        return proc, time.perf_counter() - t0


def run(args, progress) -> dict:
    from concurrent.futures import ThreadPoolExecutor

    rows, stages = [], []
    with ThreadPoolExecutor(args.jobs) as pool:  # each robot's day is its own process
        days = list(pool.map(lambda s: _day(s, args.realism, progress), args.seeds))
    for seed, (proc, wall) in zip(args.seeds, days, strict=True):
        try:
            day = json.loads(proc.stdout)
        except json.JSONDecodeError:
            day = {"error": (proc.stderr.strip().splitlines() or ["no output"])[-1]}
        cm = next((s for s in day.get("stages", []) if s.get("name") == "camera-matrix"), {})
        cm = {**cm, "seed": seed, "bench_wall_seconds": round(wall, 1)}
        stages.append(cm)
        if "offset_error_deg" not in cm:
            rows.append([seed, cm.get("status", "failed"), day.get("error", cm.get("error", "-")), "", "", "", "", ""])
            continue
        err = cm["offset_error_deg"]
        mount = max(abs(cm["estimated_deg"][n] - cm["mounting_deg"][n]) for n in err)
        worst = max(err, key=lambda n: abs(err[n]))
        pans = [n for n in err if "Pan" in n]
        corr = max(abs(cm["observability"][n]["correlation"]) for n in pans)
        rows.append([seed, round(cm["max_offset_error_deg"], 3), f"{worst} {err[worst]:+.3f}",
                     round(cm["rms_offset_error_deg"], 3), round(mount, 3), round(corr, 3),
                     round(cm["robot_seconds"], 1), len(cm.get("shots_without_lines", []))])
    table = {"name": "day_camera", "title": f"The day's camera-matrix stage (field lines, hulks9, planned sweep) on "
             f"the day's robots {', '.join(map(str, args.seeds))} (realism {args.realism}; target: every offset "
             "<= 0.1 deg)",
             "columns": ["robot seed", "worst offset error [deg]", "worst parameter", "RMS error [deg]",
                         "worst vs mounting only [deg]", "max |corr(pan, robot yaw)|", "robot seconds",
                         "images without lines"],
             "rows": rows}
    return {"command": "naokit bench camera_lines_day --args=\"--seeds " + " ".join(map(str, args.seeds)) + "\"",
            "seeds": list(args.seeds), "realism": args.realism,
            "scene_set": "the day's simulated robots (SimDayRobot: venue light, camera offsets uniform +-3 deg, "
                         "encoder offsets N(0, 1 deg)), hsl2026-small, standard pose", "stages": stages,
            "tables": [table]}


def _text(res: dict) -> str:
    t = res["tables"][0]
    return "\n".join([t["title"], " | ".join(t["columns"]), *(" | ".join(map(str, r)) for r in t["rows"])])


if __name__ == "__main__":
    raise SystemExit(run_script(__doc__, _options, run, _text, seed_default=None))
