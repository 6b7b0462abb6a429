"""The calibration day on simulated robots: per robot seed, `naokit day --robot sim --robot-seed S
--json` in a fresh folder, and the day's key numbers against the issue's targets (camera settings
>= 95 % of the reference optimum, camera offsets <= 0.1 deg, leg offsets <= 0.25 deg RMS over all
11, straight-walk deviation after <= 0.002 deg/mm and below before).

    nice .venv/bin/python benchmarks/day_bench.py [--seeds 1 2 3] [--json]

Held-out seeds: robot seed 2 was used while building the legs' second posture (knee angle, range,
averaging), so the headline runs on seeds never used for any setting of the day (21-23;
`--seeds 21 22 23`); seeds 1-3 are the earlier runs. `--jobs 2` runs two days at a time (each
in its own process; at most 2). The walk column gives the mean absolute deviation
over the day's runs per case and, after the calibration, its run-to-run standard deviation and
worst run. The last row is the total wall time of all days (the machine is shared and loaded:
wall times are not comparable between runs; CPU seconds are given beside).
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
    ap.add_argument("--jobs", type=cc.positive_int(2), default=1, help="days run at the same time (default 1, at most 2)")
    ap.add_argument("--realism", choices=("ideal", "realistic"), default="realistic",
                    help="the simulated robot's realism (default: realistic, the day's default)")


def _stage(day: dict, name: str) -> dict:
    return next((s for s in day.get("stages", []) if s.get("name") == name), {})


def _fmt(v, spec: str):
    return format(v, spec) if isinstance(v, int | float) else "-"


def _one_day(seed: int, realism: str) -> dict:
    with tempfile.TemporaryDirectory(prefix="naokit-day-") as tmp:
        t0 = time.perf_counter()
        proc = subprocess.run([sys.executable, "-m", "naokit", "day", "--robot", "sim", "--robot-seed", str(seed),
                               "--realism", realism, "--out", str(Path(tmp) / "day"), "--json"],
                              capture_output=True, text=True)
        wall = time.perf_counter() - t0
    try:
        day = json.loads(proc.stdout)
    except json.JSONDecodeError:
        day = {"error": (proc.stderr.strip().splitlines() or ["no output"])[-1]}
    day["seed"], day["bench_wall_seconds"] = seed, round(wall, 1)
    return day


def run(args, progress) -> dict:
    from concurrent.futures import ThreadPoolExecutor

    rows = []
    progress(f"days of robot seeds {' '.join(map(str, args.seeds))} ({args.jobs} at a time) ...")
    with ThreadPoolExecutor(max_workers=min(2, args.jobs)) as pool:  # each day is its own process
        days = list(pool.map(lambda s: _one_day(s, args.realism), args.seeds))
    for day in days:
        seed = day["seed"]
        cs, cm, legs, walk = (_stage(day, n) for n in ("camera-settings", "camera-matrix", "legs", "walk-check"))
        rows.append([seed, _fmt(day.get("wall_seconds"), ".0f"), _fmt(day.get("cpu_seconds"), ".0f"),
                     _fmt(100 * cs["fraction_of_optimum"], ".1f") + " %" if "fraction_of_optimum" in cs else "-",
                     _fmt(cm.get("max_offset_error_deg"), ".3f"), _fmt(legs.get("rms_all_deg"), ".2f"),
                     _fmt(legs.get("max_error_deg"), ".2f"),
                     f"{_fmt(walk.get('deviation_before_deg_per_mm'), '.4f')} -> {_fmt(walk.get('deviation_after_deg_per_mm'), '.4f')}"
                     f" (std {_fmt(walk.get('deviation_after_std_deg_per_mm'), '.4f')}, worst "
                     f"{_fmt(walk.get('deviation_after_max_deg_per_mm'), '.4f')}; {walk.get('runs_per_case', '-')} runs)",
                     ", ".join(f"{s.get('name')}: {s.get('status')}" for s in day.get("stages", []) if s.get("status") != "ok")
                     or ("all ok" if day.get("stages") else day.get("error", "failed"))])
    walls = [d.get("wall_seconds") for d in days if isinstance(d.get("wall_seconds"), int | float)]
    cpus = [d.get("cpu_seconds") for d in days if isinstance(d.get("cpu_seconds"), int | float)]
    rows.append(["all", _fmt(sum(walls), ".0f"), _fmt(sum(cpus), ".0f"), "", "", "", "", "", f"{len(days)} days"])
    table = {"name": "day", "title": f"The calibration day on simulated robots (realism {args.realism}; targets: "
             ">= 95 %, <= 0.1 deg, <= 0.25 deg RMS over all 11, <= 0.002 deg/mm)",
             "columns": ["robot seed", "wall [s]", "CPU [s]", "camera settings: of optimum",
                         "camera offsets: worst error [deg]", "leg offsets: RMS all 11 [deg]",
                         "leg offsets: worst [deg]", "walk deviation before -> after [deg/mm]", "stages"],
             "rows": rows}
    return {"seeds": list(args.seeds), "scene_set": "simulated robots (hidden factory errors from the seed), held out",
            "realism": args.realism, "days": days, "tables": [table]}


if __name__ == "__main__":
    raise SystemExit(run_script(__doc__, _options, run, tables_text, seed_default=None))
