"""Leg calibration with a second posture, against its equal-information control.

The day's legs stage: the current method in the torso-clamped straight template (warm start from
the sensor method), then the two knee-bend patterns swept in a second posture - the same template
with the knees bent 60 deg (`naokit.sim.bent_template`) - with currents matched to a calibrated
robot's. The control spends exactly the same sweeps (same measurements, same robot time) in the
straight template instead; the baseline stops after the straight template. Per robot: offset
errors against the injected truth over ALL 11 leg motors, the error left along each leg's
knee-bend pattern, and the straight-walk deviation of each calibration (report 4.3.6).

Robots: seeded factory offsets N(0, 1 deg), seeds from --first-seed (default 11: held out - the
second posture's knee angle, range and averaging were chosen on robot seed 2).

    naokit bench legs_postures --args="--robots 3 --walks 2"
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

from legs_bench import one_robot  # noqa: E402  (the leg benchmark's per-robot run)
from naokit import cli_common as cc  # noqa: E402
from naokit.benchmark import run_script, tables_text  # noqa: E402

VARIANTS = {"sensors>currents/torso": "straight template only",
            "sensors>currents/torso+straight": "+ knee-bend sweeps, legs straight (equal-information control)",
            "sensors>currents/torso+bent": "+ knee-bend sweeps, knees bent 60 deg (second posture, the day's)"}


def _knee_bend(err: dict) -> float:
    """RMS over both legs of the error along the unit knee-bend pattern [deg]."""
    v = [(-err[f"{s}HipPitch"] + 2 * err[f"{s}KneePitch"] - err[f"{s}AnklePitch"]) / math.sqrt(6.0) for s in "LR"]
    return float(np.sqrt(np.mean(np.square(v))))


def options(ap) -> None:
    ap.add_argument("--robots", type=cc.positive_int(1000), default=3)
    ap.add_argument("--first-seed", type=cc.seed, default=11)
    ap.add_argument("--walks", type=cc.positive_int(100), default=2, help="straight walks per calibration and robot")
    ap.add_argument("--distance", type=cc.positive_float("mm", 100000), default=1500.0, help="[mm]")
    ap.add_argument("--out-dir", type=cc.output_dir, default="out/legs_postures")


def run(a, progress) -> dict:
    seeds = list(range(a.first_seed, a.first_seed + a.robots))
    robots = []
    for s in seeds:
        progress(f"robot {s} ...")
        robots.append(one_robot(s, 1.0, a.walks, a.distance, 150.0, list(VARIANTS), str(a.out_dir)))
    rows = []
    for v, label in [("factory", "factory (none)"), *VARIANTS.items()]:
        got = [row for r in robots for row in r["rows"] if row["variant"] == v and "safety_stop" not in row]
        if not got:
            rows.append([label, 0, None, None, None, None, None])
            continue
        kb = [_knee_bend(row["error_deg"]) for row in got if "error_deg" in row]
        rows.append([label, len(got), round(float(np.sqrt(np.mean([row["rms_all_deg"] ** 2 for row in got]))), 3),
                     round(float(np.sqrt(np.mean(np.square(kb)))), 3) if kb else None,
                     round(float(max(row["rms_all_deg"] for row in got)), 3),
                     round(float(np.mean([row["dev"] for row in got])), 5),
                     round(float(np.mean([row["sim_s"] for row in got])), 0)])
    table = {"name": "postures", "title": f"leg offsets with a second posture vs the same measurements in the straight "
                                          f"template: {len(robots)} robots (seeds {seeds[0]}-{seeds[-1]}, held out), "
                                          f"factory offsets sigma 1 deg, {a.walks} walks of {a.distance:.0f} mm per "
                                          "calibration; target <= 0.25 deg RMS over all 11",
             "columns": ["calibration", "robots", "RMS error, all 11 joints [deg]",
                         "RMS error along the knee-bend patterns [deg]", "worst robot, RMS all 11 [deg]",
                         "mean |dev| [deg/mm]", "robot seconds"],
             "rows": rows}
    return {"seeds": seeds, "scene_set": "seeded simulated robots (factory encoder offsets), template fixtures",
            "robots": robots, "tables": [table]}


if __name__ == "__main__":
    raise SystemExit(run_script(__doc__, options, run, tables_text, seed_default=None))
