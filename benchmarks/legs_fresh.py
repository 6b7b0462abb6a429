"""The day's leg calibration on fresh robots: the second posture's methods compared.

Per robot (the day's simulated robot of that seed, `naokit.day.robots.SimDayRobot`: its encoder
offsets N(0, 1 deg), realism as the day's, default realistic): the first posture exactly as the
day runs it (the current method in the torso-clamped straight template, warm start from the
sensor method), then from that same result the second posture (knees bent 60 deg,
`naokit.calibrate.run.second_posture`) in the variants asked for:

- `loads` (the day's default): where the soles unload (FSR) along the legs' opposite and common
  knee-bend patterns, against calibrated reference robots (`naokit.calibrate.loads`);
- `soft/robot` (the earlier default) and, by name, `soft/model`, `rigid/robot`, `rigid/model`:
  the two knee-bend patterns swept with currents matched to a reference robot's ("robot") or the
  nominal model's ("model"), the clamps MuJoCo's default weld softness ("soft") or as stiff as a
  metal template ("rigid", `naokit.sim.bent_template.CLAMP_SOLIMP`).

`--realism-off SOURCE ...` switches realism sources off (how the tuning seed was diagnosed).
Errors against the injected encoder offsets over ALL 11 leg motors, and along each leg's
knee-bend pattern (hip -a, knee +2a, ankle -a; unit length), split into the two legs' common
(symmetric) and opposite (antisymmetric) parts. Tuning seeds: 24 (the clamp/reference diagnosis),
34 and 35 (the loads method); 25-28 were measured with the earlier default; 36-41 were never used
while building.

    naokit bench legs_fresh --args="--seeds 36 37 38 39 40 41 --jobs 2"
"""

from __future__ import annotations

import math
import time

import numpy as np

from naokit import cli_common as cc
from naokit.benchmark import run_script, tables_text
from naokit.executor import Job, add_executor_options, executor_from_args, run_jobs

# name -> (description, second-posture mode, clamp, reference)
VARIANTS = {"loads": ("soles' loads (FSR) vs reference robots, soft clamp (the day's default)", "loads", "soft", "robot"),
            "soft/robot": ("currents along the patterns, soft clamp, reference robot (the earlier default)",
                           "pattern", "soft", "robot"),
            "soft/model": ("currents, soft clamp, model reference", "pattern", "soft", "model"),
            "rigid/robot": ("currents, rigid clamp, reference robot", "pattern", "rigid", "robot"),
            "rigid/model": ("currents, rigid clamp, model reference (the fix tried on seed 24)", "pattern", "rigid", "model")}
DEFAULT_VARIANTS = ["loads", "soft/robot"]
TARGET_DEG = 0.25
TUNING_SEEDS = [24, 34, 35]  # 24: the clamp/reference diagnosis; 34, 35: the loads method (its thresholds, steps)
KNEE_DEG = 60.0


def _errors(est: dict, truth: dict) -> dict:
    from naokit.calibrate.procedures import LEG_MOTORS

    err = {j: math.degrees(est[j] - truth[j]) for j in LEG_MOTORS}
    kb = {s: (-err[f"{s}HipPitch"] + 2 * err[f"{s}KneePitch"] - err[f"{s}AnklePitch"]) / math.sqrt(6.0) for s in "LR"}
    return {"rms_all_deg": float(np.sqrt(np.mean(np.square(list(err.values()))))),
            "max_deg": float(max(abs(v) for v in err.values())), "error_deg": err,
            "knee_bend_deg": kb, "knee_bend_common_deg": (kb["L"] + kb["R"]) / math.sqrt(2.0),
            "knee_bend_opposite_deg": (kb["L"] - kb["R"]) / math.sqrt(2.0)}


def one_robot(seed: int, realism: str, variants: list[str], off: list[str] | None = None) -> dict:
    from naokit.calibrate.config import load_config
    from naokit.calibrate.run import calibrate_sim, second_posture
    from naokit.day.robots import SimDayRobot
    from naokit.errors import SafetyStop
    from naokit.sim.realism import parse, use

    with use(parse(realism, off)):
        faults = SimDayRobot(seed).faults
        t0 = time.process_time()
        first = calibrate_sim("currents", faults, seed=seed, fixture="torso", init="sensors")
        rows = {"straight": {**_errors(first.estimated, first.true), "sim_s": first.sim_seconds,
                             "cpu_s": time.process_time() - t0}}
        for v in variants:
            _, mode, clamp, reference = VARIANTS[v]
            t0 = time.process_time()
            try:
                r = second_posture(faults, seed, dict(first.estimated), load_config(), math.radians(KNEE_DEG),
                                   clamp=clamp, reference=reference, mode=mode)
            except SafetyStop as exc:  # the procedure refused (e.g. unloaded soles): a hard case, on record
                rows[v] = {"safety_stop": str(exc), "cpu_s": time.process_time() - t0}
                continue
            rows[v] = {**_errors(r.offsets, first.true), "sim_s": first.sim_seconds + r.sim_seconds,
                       "cpu_s": rows["straight"]["cpu_s"] + time.process_time() - t0}
    return {"seed": seed, "realism": parse(realism, off).label(), "true_deg": {j: math.degrees(v) for j, v in first.true.items()},
            "variants": rows}


def options(ap) -> None:
    ap.add_argument("--seeds", type=cc.seed, nargs="+", default=[36, 37, 38, 39, 40, 41],
                    help="robot seeds (default 36-41: held out; 24, 34 and 35 were tuning seeds, 25-28 measured before)")
    ap.add_argument("--realism", choices=("ideal", "realistic"), default="realistic",
                    help="the simulated robot's realism (default: realistic, as the day)")
    ap.add_argument("--realism-off", nargs="+", default=None, metavar="SOURCE",
                    help="switch realism sources off (naokit.sim.realism.SOURCES), e.g. battery temperature")
    ap.add_argument("--variants", nargs="+", choices=list(VARIANTS), default=DEFAULT_VARIANTS,
                    help=f"second-posture variants (default: {' '.join(DEFAULT_VARIANTS)})")
    ap.add_argument("--jobs", type=cc.positive_int(2), default=None, help="same as --workers (at most 2)")
    add_executor_options(ap)


def _cell(g: dict) -> str:
    if "safety_stop" in g:
        return "stopped: " + g["safety_stop"].split(" - ")[0]
    return f"{g['rms_all_deg']:.3f}" + (" *" if g["rms_all_deg"] > TARGET_DEG else "")


def _rms(v) -> float:
    return round(float(np.sqrt(np.mean(np.square(v)))), 3)


def run(a, progress) -> dict:
    if len(set(a.seeds)) != len(a.seeds):
        from naokit.errors import InputError

        raise InputError("--seeds: a seed appears twice")
    from naokit.sim.realism import parse

    label = parse(a.realism, a.realism_off).label()  # validates the sources
    if a.workers is None:
        a.workers = a.jobs if a.jobs is not None else 1
    executor = executor_from_args(a, len(a.seeds))
    done: list[dict] = []
    sweep = run_jobs([Job(f"robot={s}", one_robot, (s, a.realism, a.variants, a.realism_off), seed=s) for s in a.seeds], executor,
                     on_result=lambda job, row: (done.append(row), progress(f"robot {row['seed']} done")),
                     progress=True)
    for f in sweep.failures:
        progress(f"robot {f['seed']} FAILED: {f['error']}")
    done.sort(key=lambda r: r["seed"])
    seeds = [r["seed"] for r in done]
    names = {"straight": "straight template only", **{v: VARIANTS[v][0] for v in a.variants}}
    rows = []
    for v, name in names.items():
        every = [r["variants"][v] for r in done]
        got = [g for g in every if "safety_stop" not in g]
        if not got:
            rows.append([name, 0, None, None, f"0 of {len(every)} ({len(every)} stopped)", None, None, None])
            continue
        ok = sum(1 for g in got if g["rms_all_deg"] <= TARGET_DEG)
        stops = len(every) - len(got)
        rows.append([name, len(got), _rms([g["rms_all_deg"] for g in got]),
                     round(max(g["rms_all_deg"] for g in got), 3),
                     f"{ok} of {len(every)}" + (f" ({stops} stopped)" if stops else ""),
                     _rms([g["knee_bend_common_deg"] for g in got]), _rms([g["knee_bend_opposite_deg"] for g in got]),
                     round(float(np.mean([g["sim_s"] for g in got])), 0)])
    summary = {"name": "variants",
               "title": f"the day's leg calibration on {len(done)} fresh robots (seeds {', '.join(map(str, seeds))}; "
                        f"held out, tuning seeds {', '.join(map(str, TUNING_SEEDS))}), realism {label}, knees bent {KNEE_DEG:.0f} deg in the second "
                        f"posture; target <= {TARGET_DEG} deg RMS over all 11",
               "columns": ["calibration", "robots", "RMS error, all 11 [deg]", "worst robot [deg]",
                           f"robots <= {TARGET_DEG} deg", "knee-bend error, both legs in common [deg]",
                           "knee-bend error, legs opposite [deg]", "robot seconds"],
               "rows": rows}
    per = {"name": "robots",
           "title": "per robot: RMS error over all 11 [deg] (hard cases: above the target, marked *, or stopped)",
           "columns": ["robot seed", *names.values()],
           "rows": [[r["seed"], *(_cell(r["variants"][v]) for v in names)] for r in done]}
    return {"seeds": seeds, "scene_set": "the day's simulated robots (factory encoder offsets N(0, 1 deg)), "
                                         "torso-clamped templates straight and with the knees bent",
            "tuning_seeds": TUNING_SEEDS, "realism": label, "robots": done, "failures": sweep.failures,
            "tables": [summary, per]}


if __name__ == "__main__":
    raise SystemExit(run_script(__doc__, options, run, tables_text, seed_default=None))
