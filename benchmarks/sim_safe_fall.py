"""Safe-fall benchmark on the MuJoCo NAO (naokit.motion.fall, the trials of naokit.sim.getup and
naokit.sim.fall_trials).

Pushed falls: a standing robot pushed over (25 N for 0.3 s, +-15 deg around each direction;
`naokit.sim.getup.fall_trial`, the same trial as the get-up benchmark's safe_fall table), push k on
seed `--seed` + k, `--falls` pushes per direction, each seed three times: without a guard, with the
fall guard (default, the gyro look-ahead `PREDICT_S`) and with the previous guard (tilt thresholds
only, ``predict_s=0``). Per direction: falls counted, how long before the torso was down (torso
origin below 0.12 m) and before the first floor contact of anything but the feet (MuJoCo contacts)
the guard detected the fall and had every joint soft, and the head's peak contact force.

False detections: the detector (`FallGuard.check`, both variants) watches `--walks` straight walks
for 8 s in each case of `WALK_CASES` - 300 and 400 mm/s without a push, 300 mm/s with a 20 N or a
25 N / 0.1 s push at 3.0-3.5 s from the right, left, behind and front in turn (seeds `--seed` + k;
no encoder offsets); a detection in a walk that did not fall (MuJoCo: torso low or tilted, watched
1.5 s longer) is a false detection.

    nice .venv/bin/python benchmarks/sim_safe_fall.py [--falls 10] [--walks 10] [--seed 950]
        [--tuning-seed 900] [--realism realistic] [--workers 2] [--json]

The held-out set (`--seed`, default 950) is the headline; the tuning set (`--tuning-seed`, default 900,
the seeds `PREDICT_S` / `PREDICT_RATE` were chosen on) is reported apart.
"""

from __future__ import annotations

import math
import os
import statistics

from naokit import cli_common as cc
from naokit.benchmark import run_script, tables_text

os.environ.setdefault("MUJOCO_GL", "egl")

DIRECTIONS = ("front", "back", "left", "right")
VARIANTS = (("none", False, None), ("guard", True, None), ("previous", True, 0.0))
WALK_S = 8.0
PUSH_S = 0.1
# (row label, job prefix, speed [m/s], push [N]); 25 N topples about half of the walks: the survivors are near-falls
WALK_CASES = (("walk 300 mm/s, no push", "walk", 0.3, 0.0), ("walk 400 mm/s, no push", "fast", 0.4, 0.0),
              ("walk 300 mm/s, 20 N / 0.1 s push", "push", 0.3, 20.0),
              ("walk 300 mm/s, 25 N / 0.1 s push", "hard", 0.3, 25.0))
PUSH_DIRS = (("right", math.pi / 2), ("left", -math.pi / 2), ("behind", 0.0), ("front", math.pi))
# the seeds PREDICT_S / PREDICT_RATE were chosen on (pushed falls and walks); a headline set must avoid them
TUNING_SEEDS = ("900-909 (falls and walks); 801-803 looked at (the get-up bench's safe_fall table); 920-929 looked at "
                "(walks at 400 mm/s and with 25 N pushes, before they became walk cases)")


def options(ap) -> None:
    ap.add_argument("--falls", type=cc.int_range(1, 200), default=10, help="pushed falls per direction (default: 10)")
    ap.add_argument("--walks", type=cc.int_range(0, 200), default=10,
                    help="walks per walk case (default: 10; 0 = no false-detection table)")
    ap.add_argument("--tuning-seed", dest="tuning_seed", type=cc.int_range(0, 10**6), default=900,
                    help="also run the same trials on the tuning seeds N.. and report them apart (tables safe_fall_tuning, "
                         "false_detections_tuning; default: 900 = the seeds the look-ahead was chosen on; 0 = off)")
    ap.add_argument("--realism", choices=("ideal", "realistic"), default="realistic",
                    help="realism profile of the simulated robot (default: realistic)")
    from naokit.executor import add_executor_options

    add_executor_options(ap)  # --workers N (default: the cores), --ray [ADDRESS]; results do not depend on them


def _med(values, digits=2):
    v = [x for x in values if x is not None]
    return "-" if not v else round(statistics.median(v), digits)


def _min(values, digits=2):
    v = [x for x in values if x is not None]
    return "-" if not v else round(min(v), digits)


def _jobs(a, first: int) -> list:
    from naokit.executor import Job
    from naokit.sim.fall_trials import walk_watch_job
    from naokit.sim.getup import fall_job

    jobs = [Job(f"fall-{d}-{v}-{s}", fall_job, (d, g, s, a.realism, ps), seed=s)
            for d in DIRECTIONS for v, g, ps in VARIANTS for s in range(first, first + a.falls)]
    for _label, prefix, speed, push_n in WALK_CASES:
        for k, s in enumerate(range(first, first + a.walks)):
            at = 3.0 + 0.5 * ((s * 0.618034) % 1.0)  # spread over the gait phase
            jobs.append(Job(f"{prefix}-{s}", walk_watch_job, (speed, WALK_S, s, a.realism, push_n, at,
                                                              PUSH_DIRS[k % len(PUSH_DIRS)][1], PUSH_S), seed=s))
    return jobs


def _tables(a, out: dict, first: int, suffix: str, what: str) -> tuple[list, list, list]:
    """The safe_fall and false_detections tables of seeds first.. (`suffix` on the names)."""
    seeds = range(first, first + a.falls)
    rows, falls = [], []
    for d in DIRECTIONS:
        bare = [out[f"fall-{d}-none-{s}"] for s in seeds]
        falls += bare
        for v, _g, _ps in VARIANTS[1:]:
            t = [out[f"fall-{d}-{v}-{s}"] for s in seeds]
            falls += t
            rows.append([d, "fall guard (default)" if v == "guard" else "previous guard (predict_s=0)", a.falls,
                         sum(x["falls_counted"] for x in t),
                         _med(x["detected_before_ground_s"] for x in t), _min(x["detected_before_ground_s"] for x in t),
                         sum(1 for x in t if x["soft_before_ground"]),
                         _med(x["detected_before_contact_s"] for x in t),
                         sum(1 for x in t if x["soft_before_contact_s"] is not None and x["soft_before_contact_s"] > 0),
                         _min(x["soft_before_contact_s"] for x in t),
                         _med((x["head_peak_force_n"] for x in bare), 1), _med((x["head_peak_force_n"] for x in t), 1),
                         max(x["head_peak_force_n"] for x in t)])
    tables = [{"name": f"safe_fall{suffix}", "title": f"Safe fall: pushed robots without and with the fall guard ({a.realism} "
                                                      f"profile, {what} seeds {first}..{first + a.falls - 1})",
               "columns": ["fall", "guard", "pushes", "falls counted", "detected before the torso was down, median [s]",
                           "min [s]", "soft before the torso was down", "detected before the first body contact, median [s]",
                           "soft before the first body contact", "soft before the first body contact, min [s]",
                           "head peak force without, median [N]", "with, median [N]", "with, max [N]"],
               "rows": rows}]
    walks = []
    if a.walks:
        walk_seeds = range(first, first + a.walks)
        wrows = []
        for label, prefix, _speed, _push in WALK_CASES:
            w = [out[f"{prefix}-{s}"] for s in walk_seeds]
            walks += w
            stood = [x for x in w if not x["fell"]]
            fell = [x for x in w if x["fell"]]
            for name, key in (("fall guard (default)", "detected_at_s"), ("previous guard (predict_s=0)", "previous_detected_at_s")):
                lead = [x["fell_at_s"] - x[key] for x in fell if x[key] is not None]
                wrows.append([label, name, len(w), len(fell), sum(1 for x in stood if x[key] is not None),
                              f"{sum(1 for x in fell if x[key] is not None)}/{len(fell)}", _med(lead)])
        tables.append({"name": f"false_detections{suffix}",
                       "title": f"False detections while walking ({a.realism} profile, {what} seeds "
                                f"{first}..{first + a.walks - 1})",
                       "columns": ["walk", "guard", "walks", "fell (MuJoCo)", "detections in walks that did not fall",
                                   "falls detected", "detected before the fall, median [s]"],
                       "rows": wrows})
    return tables, falls, walks


def run(a, progress) -> dict:
    from naokit.errors import InputError
    from naokit.executor import executor_from_args
    from naokit.sim.getup import run_trial_jobs

    n = max(a.falls, a.walks)
    if a.tuning_seed and a.tuning_seed < a.seed + n and a.seed < a.tuning_seed + n:
        raise InputError(f"--tuning-seed: seeds {a.tuning_seed}..{a.tuning_seed + n - 1} overlap the held-out "
                         f"seeds {a.seed}..{a.seed + n - 1}")
    sets = [(a.seed, "", "held-out")] + ([(a.tuning_seed, "_tuning", "tuning")] if a.tuning_seed else [])
    from naokit.executor import Job

    jobs = [Job(f"set{first}.{j.key}", j.fn, j.args, j.kwargs, j.seed) for first, _suf, _what in sets for j in _jobs(a, first)]
    progress(f"{len(jobs)} jobs on {len(sets)} seed set(s): {a.falls} pushed falls per direction x {len(VARIANTS)} "
             f"variants, {a.walks} walks in each of {len(WALK_CASES)} walk cases ...")
    results, executor_info = run_trial_jobs(jobs, executor_from_args(a, len(jobs)), progress)
    from naokit.motion.fall import PREDICT_RATE, PREDICT_S

    result = {"realism": a.realism, "scene_set": "pushed standing robots (25 N / 0.3 s); straight walks at 300/400 mm/s "
                                                 "from (-3, 3), at 300 mm/s with a 20 or 25 N / 0.1 s push",
              "tuning_seeds": TUNING_SEEDS, "guard": {"predict_s": PREDICT_S, "predict_rate": PREDICT_RATE},
              "executor": executor_info, "tables": []}
    seeds = []
    for first, suffix, what in sets:
        out = {k.split(".", 1)[1]: v for k, v in results.items() if k.startswith(f"set{first}.")}
        tables, falls, walks = _tables(a, out, first, suffix, what)
        result["tables"] += tables
        result[f"falls{suffix}"], result[f"walks{suffix}"] = falls, walks
        seeds.append(f"{what}: falls {first}..{first + a.falls - 1}, walks {first}..{first + a.walks - 1}")
    result["seeds"] = "; ".join(seeds)
    return result


if __name__ == "__main__":
    raise SystemExit(run_script(__doc__, options, run, tables_text, seed_default=950))
