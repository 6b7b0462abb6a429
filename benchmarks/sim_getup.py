"""Get-up and safe-fall benchmark on the MuJoCo NAO (naokit.sim.getup, naokit.motion).

Get-up: `--trials` trials from each start of `--from` (default front, back, left, right; `naokit
sim getup`), trial k on seed `--seed` + k: lying pose (heading, +-10 deg roll, +-8 deg pitch, one of
three lying postures - two on a side -, joints +-6 deg), encoder offsets and the realistic profile's physical variation
(turf friction/compliance, gear friction, battery, sensor noise) all drawn from the seed.
Success = torso upright (< 25 deg) above 0.27 m within 15 s, then standing for 2 s (the whole
get-up counts: recoveries from a side or from sitting and retries included). On a side the NAO is
unstable: a robot laid on its side may roll onto its back or front while it settles (the table
says how many still lay so when the get-up began) - the target (>= 9/10) is for front and back.
The seeds tuned on or looked at are `TUNING_SEEDS` (also in the JSON); a headline set must avoid them.

Safe fall: a standing robot pushed over (25 N for 0.3 s, +-15 deg around each direction),
without and with the fall guard (naokit.motion.fall): fall counted, how long before the torso
reached the floor the guard acted, stiffness lowered before the impact, head impact force
(MuJoCo contact force on the head sphere).

    nice .venv/bin/python benchmarks/sim_getup.py [--trials 10] [--seed 201] [--falls 3]
        [--from front,back,left,right] [--split N] [--also-seed N[,M...]] [--also-from SIDES] [--json]
"""

from __future__ import annotations

import os
import statistics

from naokit import cli_common as cc
from naokit.benchmark import run_script, tables_text

os.environ.setdefault("MUJOCO_GL", "egl")


STARTS = ("front", "back", "left", "right")
# every seed the get-up's figures were chosen or diagnosed on (docs/getup-world.md); a headline set must avoid them
TUNING_SEEDS = ("1-40, 101-129, 400-449, 500-549; diagnosed in 301-330: 301, 303, 307, 325, 327; 701-730 looked at "
                "(the failures of its first run: 717, 720, 728); 601-602 seen in a smoke run of the bench")
GETUP_COLUMNS = ["laid down on", "trials", "successes", "median time [s]", "still so when the get-up began",
                 "needed a side roll (stood)", "needed a sitting recovery (stood)", "fell again after standing (stood)",
                 "more than one attempt", "seeds"]


def _seed_list(text: str) -> list[int]:
    """argparse type: comma-separated first seeds (whole numbers in [1, 10**6])."""
    one = cc.int_range(1, 10**6)
    parts = [p.strip() for p in text.split(",") if p.strip()]
    if not parts:
        import argparse

        raise argparse.ArgumentTypeError(f"expected comma-separated seeds, got {text!r}")
    return [one(p) for p in parts]


_seed_list.naokit_kind = "list"


def _suffix(i: int) -> str:
    """Table/JSON suffix of the i-th (0-based) --also-seed set: "", "2", "3", ..."""
    return "" if i == 0 else str(i + 1)


def options(ap) -> None:
    ap.add_argument("--trials", type=cc.int_range(1, 1000), default=10, help="get-up trials per start (default: 10)")
    ap.add_argument("--from", dest="starts", type=cc.choice_list(*STARTS), default=list(STARTS),
                    help="how the robot is laid down, a comma list (default: front,back,left,right)")
    ap.add_argument("--split", type=cc.int_range(0, 1000), default=0,
                    help="also count the first N seeds and the rest apart (table getup_split; default: 0 = off)")
    ap.add_argument("--also-seed", dest="also_seed", type=_seed_list, default=[],
                    help="also run the get-up trials on seeds N..N+trials-1 for each N of a comma list, each set "
                         "reported apart (tables getup_also, getup_also2, ... and, with --split, getup_also_split, "
                         "getup_also2_split, ...), e.g. earlier sessions' held-out sets for continuity (default: off)")
    ap.add_argument("--also-from", dest="also_starts", type=cc.choice_list(*STARTS), default=None,
                    help="how the robot is laid down in the --also-seed sets, a comma list (default: as --from)")
    ap.add_argument("--falls", type=cc.int_range(0, 100), default=3, help="pushed falls per direction (default: 3)")
    ap.add_argument("--realism", choices=("ideal", "realistic"), default="realistic",
                    help="realism profile of the simulated robot (default: realistic)")
    from naokit.executor import add_executor_options

    add_executor_options(ap)  # --workers N (default: the cores), --ray [ADDRESS]; results do not depend on them


def run(a, progress) -> dict:
    from naokit.errors import InputError
    from naokit.executor import Job, executor_from_args
    from naokit.sim.getup import fall_job, run_trial_jobs, trial_job

    seeds = range(a.seed, a.seed + a.trials)
    also_starts = a.also_starts or a.starts
    taken = set(seeds)
    for first in a.also_seed:
        also = set(range(first, first + a.trials))
        if taken & also:
            raise InputError(f"--also-seed: seeds {first}..{first + a.trials - 1} overlap another set "
                             f"(the main set is {a.seed}..{a.seed + a.trials - 1})")
        taken |= also
    dirs = ("front", "back", "left", "right")
    jobs = [Job(f"getup-{side}-{s}", trial_job, (side, s, a.realism), seed=s) for side in a.starts for s in seeds]
    jobs += [Job(f"getup-{side}-{s}", trial_job, (side, s, a.realism), seed=s) for first in a.also_seed
             for side in also_starts for s in range(first, first + a.trials)]
    jobs += [Job(f"fall-{d}-{int(g)}-{a.seed + k}", fall_job, (d, g, a.seed + k, a.realism), seed=a.seed + k)
             for d in dirs for g in (False, True) for k in range(a.falls)]
    progress(f"{len(jobs)} jobs: get-up from {', '.join(a.starts)} ({a.trials} trials each"
             + (f"; also {', '.join(also_starts)} on {len(a.also_seed)} more seed set(s)" if a.also_seed else "") + "), "
             f"{a.falls} pushed falls per direction without/with the guard ...")
    out, executor_info = run_trial_jobs(jobs, executor_from_args(a, len(jobs)), progress)
    getups, rows, split_rows = _getup_tables(a, out, a.seed, a.starts)
    also = [(first, _suffix(i), *_getup_tables(a, out, first, also_starts)) for i, first in enumerate(a.also_seed)]
    falls, frows = [], []
    for direction in dirs:
        bare = [out[f"fall-{direction}-0-{a.seed + k}"] for k in range(a.falls)]
        safe = [out[f"fall-{direction}-1-{a.seed + k}"] for k in range(a.falls)]
        falls += bare + safe
        if not a.falls:
            continue
        lead = [t["detected_before_ground_s"] for t in safe if t["detected_before_ground_s"] is not None]
        frows.append([direction, a.falls, sum(t["falls_counted"] for t in safe),
                      "-" if not lead else round(statistics.median(lead), 2),
                      sum(1 for t in safe if t["soft_before_ground"]),
                      round(statistics.median(t["head_peak_force_n"] for t in bare), 1),
                      round(statistics.median(t["head_peak_force_n"] for t in safe), 1)])
    seeds = f"get-up {a.seed}..{a.seed + a.trials - 1}; falls {a.seed}..{a.seed + max(a.falls, 1) - 1}"
    also_tables, also_out = [], {}
    for lo, suf, also_json, also_rows, also_split in also:
        hi = lo + a.trials - 1
        seeds += f"; get-up also on {lo}..{hi} (tables getup_also{suf}, getup_also{suf}_split)"
        also_tables.append({"name": f"getup_also{suf}",
                            "title": f"Get-up in MuJoCo ({a.realism} profile, earlier held-out seeds {lo}..{hi})",
                            "columns": GETUP_COLUMNS, "rows": also_rows})
        if also_split:
            also_tables.append({"name": f"getup_also{suf}_split",
                                "title": f"Get-up successes by seed block ({a.realism} profile, earlier held-out seeds {lo}..{hi})",
                                "columns": ["laid down on", f"seeds {lo}..{lo + a.split - 1}", f"seeds {lo + a.split}..{hi}",
                                            f"all {a.trials}"], "rows": also_split})
        also_out[f"getup_also{suf}"] = also_json
        also_out[f"target_met_also{suf}"] = all(also_json[k]["successes"] >= 0.9 * also_json[k]["trials"]
                                                for k in ("front", "back") if k in also_json)
    return {
        "realism": a.realism, "seeds": seeds, "scene_set": "lying front/back/left/right on the hsl2026-small field; pushed falls",
        "target": ">= 9/10 from the front and from the back",
        "tuning_seeds": TUNING_SEEDS,
        "target_met": all(getups[k]["successes"] >= 0.9 * getups[k]["trials"] for k in ("front", "back") if k in getups)
        if any(k in getups for k in ("front", "back")) else None,
        "getup": getups, "falls": falls, "executor": executor_info,
        **also_out,
        "tables": [
            {"name": "getup", "title": f"Get-up in MuJoCo ({a.realism} profile, held-out seeds {a.seed}..{a.seed + a.trials - 1})",
             "columns": GETUP_COLUMNS, "rows": rows},
            {"name": "safe_fall", "title": f"Safe fall: pushed robots without and with the fall guard ({a.realism} profile)",
             "columns": ["fall", "pushes", "falls counted", "detected before the torso was down [s]",
                         "soft before the impact", "head peak force without [N]", "head peak force with [N]"],
             "rows": frows},
        ] + ([{"name": "getup_split", "title": f"Get-up successes by seed block ({a.realism} profile, held-out seeds)",
               "columns": ["laid down on", f"seeds {a.seed}..{a.seed + a.split - 1}",
                           f"seeds {a.seed + a.split}..{a.seed + a.trials - 1}", f"all {a.trials}"],
               "rows": split_rows}] if split_rows else []) + also_tables,
    }


def _getup_tables(a, out: dict, first: int, starts) -> tuple[dict, list, list]:
    """The get-up results of seeds first..first+trials-1 from `starts`: JSON per start, the getup table's rows,
    the split rows."""
    from naokit.sim.getup import GetupTrial, summarize

    seeds = range(first, first + a.trials)
    rows, getups = [], {}
    for side in starts:
        r = summarize(side, [GetupTrial(**out[f"getup-{side}-{s}"]) for s in seeds], first, a.realism)
        getups[side] = r.to_json()
        med = r.median_time_s
        # hard cases apart: trials that needed a recovery from a side or from sitting, and how many of those stood
        rolled = [t for t in r.runs if t.side_rolls]
        sat = [t for t in r.runs if t.sit_ups]
        fell = [t for t in r.runs if t.relapses]
        rows.append([side, r.trials, r.successes, "-" if med is None else med,
                     sum(1 for t in r.runs if t.detected == side),
                     f"{len(rolled)} ({sum(t.success for t in rolled)} stood)",
                     f"{len(sat)} ({sum(t.success for t in sat)} stood)",
                     f"{len(fell)} ({sum(t.success for t in fell)} stood)",
                     sum(1 for t in r.runs if t.attempts > 1), f"{first}..{first + a.trials - 1}"])
    split_rows = []
    if 0 < a.split < a.trials:
        blocks = ((first, first + a.split - 1), (first + a.split, first + a.trials - 1), (first, first + a.trials - 1))
        for side in starts:
            runs = getups[side]["runs"]
            split_rows.append([side] + [f"{sum(t['success'] for t in runs if lo <= t['seed'] <= hi)}/{hi - lo + 1}"
                                        for lo, hi in blocks])
    return getups, rows, split_rows


if __name__ == "__main__":
    raise SystemExit(run_script(__doc__, options, run, tables_text, seed_default=201))
