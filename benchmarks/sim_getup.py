"""Get-up and safe-fall benchmark on the MuJoCo NAO (naokit.sim.getup, naokit.motion).

Get-up: `--trials` trials from the front and from the back (`naokit sim getup`), trial k on
seed `--seed` + k: lying pose (heading, +-10 deg roll, +-8 deg pitch, one of three lying
postures, joints +-6 deg), encoder offsets and the realistic profile's physical variation
(turf friction/compliance, gear friction, battery, sensor noise) all drawn from the seed.
Success = torso upright (< 25 deg) above 0.27 m within 15 s, then standing for 2 s.
The key frames were tuned on seeds 1-30, 101-120 (the rock-back variants on 101-114, the back
motion on 1-12); the default seeds 201.. are held out.

Safe fall: a standing robot pushed over (25 N for 0.3 s, +-15 deg around each direction),
without and with the fall guard (naokit.motion.fall): fall counted, how long before the torso
reached the floor the guard acted, stiffness lowered before the impact, head impact force
(MuJoCo contact force on the head sphere).

    nice .venv/bin/python benchmarks/sim_getup.py [--trials 10] [--seed 201] [--falls 3] [--json]
"""

from __future__ import annotations

import os
import statistics
import warnings

from naokit import cli_common as cc
from naokit.benchmark import run_script

os.environ.setdefault("MUJOCO_GL", "egl")


def options(ap) -> None:
    ap.add_argument("--trials", type=cc.int_range(1, 1000), default=10, help="get-up trials per side (default: 10)")
    ap.add_argument("--falls", type=cc.int_range(0, 100), default=3, help="pushed falls per direction (default: 3)")
    ap.add_argument("--realism", choices=("ideal", "realistic"), default="realistic",
                    help="realism profile of the simulated robot (default: realistic)")


def run(a, progress) -> dict:
    from naokit.sim.getup import fall_trial, run_getup
    from naokit.sim.realism import Realism

    real = Realism(a.realism)
    rows, getups = [], {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        for side in ("front", "back"):
            progress(f"get-up from the {side}: {a.trials} trials ...")
            r = run_getup(side, a.trials, seed=a.seed, realism=real)
            getups[side] = r.to_json()
            med = r.median_time_s
            rows.append([side, r.trials, r.successes, "-" if med is None else med,
                         sum(1 for t in r.runs if t.detected == side), f"{a.seed}..{a.seed + a.trials - 1}"])
        falls, frows = [], []
        for direction in ("front", "back", "left", "right"):
            progress(f"safe fall {direction}: {a.falls} pushes ...")
            bare = [fall_trial(direction, False, a.seed + k, realism=real) for k in range(a.falls)]
            safe = [fall_trial(direction, True, a.seed + k, realism=real) for k in range(a.falls)]
            falls += [vars(t) for t in bare + safe]
            if not a.falls:
                continue
            lead = [t.detected_before_ground_s for t in safe if t.detected_before_ground_s is not None]
            frows.append([direction, a.falls, sum(t.falls_counted for t in safe),
                          "-" if not lead else round(statistics.median(lead), 2),
                          sum(1 for t in safe if t.soft_before_ground),
                          round(statistics.median(t.head_peak_force_n for t in bare), 1),
                          round(statistics.median(t.head_peak_force_n for t in safe), 1)])
    seeds = f"get-up {a.seed}..{a.seed + a.trials - 1}; falls {a.seed}..{a.seed + max(a.falls, 1) - 1}"
    return {
        "realism": a.realism, "seeds": seeds, "scene_set": "lying front/back on the hsl2026-small field; pushed falls",
        "target": ">= 9/10 from each side", "target_met": all(g["successes"] >= 0.9 * g["trials"] for g in getups.values()),
        "getup": getups, "falls": falls,
        "tables": [
            {"name": "getup", "title": f"Get-up in MuJoCo ({a.realism} profile, held-out seeds {a.seed}..{a.seed + a.trials - 1})",
             "columns": ["from", "trials", "successes", "median time [s]", "side read from the IMU", "seeds"],
             "rows": rows},
            {"name": "safe_fall", "title": f"Safe fall: pushed robots without and with the fall guard ({a.realism} profile)",
             "columns": ["fall", "pushes", "falls counted", "detected before the torso was down [s]",
                         "soft before the impact", "head peak force without [N]", "head peak force with [N]"],
             "rows": frows},
        ],
    }


def text(result: dict) -> str:
    out = []
    for t in result["tables"]:
        out += [t["title"], " | ".join(t["columns"])] + [" | ".join(str(v) for v in r) for r in t["rows"]] + [""]
    return "\n".join(out)


if __name__ == "__main__":
    raise SystemExit(run_script(__doc__, options, run, text, seed_default=201))
