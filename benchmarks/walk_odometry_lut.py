"""The report's odometry correction table (4.1) on simulated robots, and why it does or does not
halve the heading error: per robot (factory encoder offsets of robot seed S) survey walks
(run seed S) build the table (`naokit walk odometry --out`, default fit `auto`), held-out walks
of the same robot (run seed S + 10000) measure the mean |heading error| of the odometry after
1 m without the table, with it, and with the cause corrected instead (the robot's true joint
offsets as its calibration: the best any leg calibration can do). Same as `naokit walk
odometry ... --out lut.json` then `... --apply-lut lut.json`, per robot.

Besides the headline it splits the held-out error into its systematic part (the signed mean
per speed, with its standard error) and the run-to-run scatter (std, and the scatter floor: what
a table that knew the held-out walks' own mean would leave), predicts from the survey alone
the best ratio any per-speed table can reach (`best_ratio`; above 0.5 = a hard case: the
systematic error is small against the scatter, halving is out of reach), compares the fits
(speed = the report's per-speed table, linear, constant, auto) and survey sizes (the first 3,
6, ... survey walks), and correlates the corrected error with what the table does not index
(achieved speed, duration, true heading change).

The same walks also carry the engine's default odometry, whose rotation comes from the gyro
(`naokit.walk.odometry_gyro`: yaw rate about the vertical, zero-rate bias estimated at the
standstill before each walk): tables `rotation_summary` / `rotation` put the report's odometry,
its table, the gyro rotation, the gyro with its own table (built from the survey walks' gyro
errors) and the cause corrected side by side; `r gyro` is the gyro error's correlation with the
walk's true heading change (the turn the legs do not see).

`--cache FILE` keeps each finished robot's walks (JSON lines) and reuses them when the same
command runs again, so an interrupted run resumes.

Run: nice .venv/bin/python benchmarks/walk_odometry_lut.py [--robots 1,2,3,4,5] [--runs 12]
     [--survey-runs 12] [--oracle-runs 6] [--speeds 100,200,300] [--workers N] [--json]
"""

from __future__ import annotations

import json
import statistics
from pathlib import Path

from naokit import cli_common as cc
from naokit.benchmark import run_script, tables_text
from naokit.errors import InputError
from naokit.executor import add_executor_options
from naokit.sim.realism import add_arguments, context_from_args, from_args
from naokit.walk.bench import run_on_executor
from naokit.walk.odometry_experiment import (
    GYRO,
    HELDOUT_RUN_SEED,
    correlations,
    heldout_walks,
    judge,
    pairs,
    survey_walks,
)
from naokit.walk.odometry_lut import build_lut, evaluate

HARD_RATIO = 0.5  # best_ratio above this: not even a perfect per-speed table can halve the error


def _ints(text: str) -> list[int]:
    try:
        v = [int(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise ValueError(f"expected comma-separated integers, got {text!r}") from None
    if not v:
        raise ValueError("expected at least one value")
    return v


def options(ap) -> None:
    ap.add_argument("--robots", type=_ints, default=[1, 2, 3, 4, 5], help="robot seeds (factory offsets), comma-separated")
    ap.add_argument("--runs", type=cc.positive_int(1000), default=12, help="held-out walks per speed")
    ap.add_argument("--survey-runs", type=cc.positive_int(1000), default=12, help="survey walks per speed")
    ap.add_argument("--oracle-runs", type=cc.positive_int(1000), default=6,
                    help="held-out walks per speed with the true offsets as calibration (the first of --runs)")
    ap.add_argument("--speeds", type=_ints, default=[100, 200, 300], help="walking speeds [mm/s], comma-separated")
    ap.add_argument("--distance", type=cc.positive_float("mm", 10000), default=1000.0, help="walk length [mm]")
    ap.add_argument("--tuning-robots", type=_ints, default=[1, 2],
                    help="robots whose walks were looked at while the method was chosen: reported apart")
    ap.add_argument("--legs-runs", type=cc.nonneg_int(1000), default=5,
                    help="held-out walks per speed with the robot's leg calibration (`naokit legs`, --legs-method; "
                         "0 = none)")
    ap.add_argument("--legs-method", choices=["sensors", "currents", "summed", "matched"], default="sensors",
                    help="leg calibration method for that column (torso template; default sensors: cheap)")
    ap.add_argument("--cache", type=cc.output_file_with_suffix(".jsonl"), default=None,
                    help="keep finished robots' walks here and reuse them (resume)")
    add_executor_options(ap)
    add_arguments(ap, default="realistic")


def _key(a, robot: int) -> dict:
    return {"records": 2, "robot": robot, "speeds": a.speeds, "runs": a.runs, "survey_runs": a.survey_runs,
            "oracle_runs": a.oracle_runs, "distance": a.distance, "realism": from_args(a).to_json()}


def _legs_key(a, robot: int) -> dict:
    return _key(a, robot) | {"legs_runs": a.legs_runs, "legs_method": a.legs_method}


def _cached(a) -> tuple[dict[int, tuple], dict[int, dict]]:
    """(robot -> (survey, held-out walks), robot -> leg-calibration entry) from `--cache`."""
    walks, legs = {}, {}
    if not a.cache or not Path(a.cache).exists():
        return walks, legs
    for line in Path(a.cache).read_text().splitlines():
        try:
            e = json.loads(line)
        except json.JSONDecodeError:
            continue  # a line cut by an interrupted write
        if not isinstance(e, dict) or not isinstance(e.get("key"), dict):
            continue
        robot = e["key"].get("robot")
        if e.get("kind") == "legs" and e["key"] == _legs_key(a, robot):
            legs[robot] = {"rms_all_deg": e["rms_all_deg"], "held": {float(k): v for k, v in e["held"].items()}}
        elif "survey" in e and e["key"] == _key(a, robot):
            walks[robot] = {float(k): v for k, v in e["survey"].items()}, \
                {lab: {float(k): v for k, v in d.items()} for lab, d in e["held"].items()}
    return walks, legs


def legs_walks(a, robot: int, executor) -> dict:
    """The robot calibrated by `naokit legs` (method `--legs-method`, torso template) and walked on
    the held-out run seeds: the cause corrected by a real estimate instead of the true offsets."""
    from naokit.calibrate.run import calibrate_sim, calibration_of
    from naokit.walk import simio
    from naokit.walk.odometry_experiment import walks

    cal = calibrate_sim(a.legs_method, simio.faults_for("factory", robot), seed=robot, fixture="torso")
    obj = calibration_of(cal)
    held = {float(v): walks(v, a.legs_runs, a.distance, "factory", robot, None, robot + HELDOUT_RUN_SEED,
                            calibration_obj=obj, executor=executor) for v in a.speeds}
    return {"rms_all_deg": cal.rms_all_deg, "held": held}


def _r(x, n=2):
    return round(x, n) if x is not None else None


def _survey_subset(survey: dict, k: int) -> dict:
    return {v: pairs(rs[:k]) for v, rs in survey.items()}


def robot_result(a, robot: int, survey: dict, held: dict) -> dict:
    sp = {v: pairs(rs) for v, rs in survey.items()}
    lut = build_lut(sp, robot=f"simulated NAO, seed {robot}", offsets="factory")
    res = judge(lut, held, survey)
    plain = {v: pairs(rs) for v, rs in held["plain"].items()}
    variants = {}
    for m in ("speed", "linear", "constant"):
        try:
            variants[m] = evaluate(build_lut(sp, model=m), plain)["heading_error_after_deg"]
        except InputError:  # e.g. a linear fit through one speed
            variants[m] = None
    sizes = sorted({k for k in (3, 6, a.survey_runs) if k <= a.survey_runs})
    by_size = {k: evaluate(build_lut(_survey_subset(survey, k)), plain)["heading_error_after_deg"] for k in sizes}
    ach = {kind: {v: statistics.fmean([r["achieved_speed_mm_s"] for r in rs if not r["fell"]] or [0.0])
                  for v, rs in d.items()} for kind, d in (("survey", survey), ("heldout", held["plain"]))}
    sv = {}
    for v, rs in survey.items():
        e = [x for x, _ in pairs(rs)]
        sv[v] = (statistics.fmean(e), statistics.stdev(e) / len(e) ** 0.5) if len(e) > 1 else (None, None)
    glut = build_lut({v: pairs(rs, GYRO) for v, rs in survey.items()}, robot=f"simulated NAO, seed {robot}",
                     offsets="factory", rotation="gyro")
    gyro = {"lut": glut.to_json(), "heldout": judge(glut, held, survey, key=GYRO),
            "correlations": correlations(glut, held["plain"], GYRO),
            "fallbacks": sum(r.get("gyro_fallback", False) for d in held.values() for rs in d.values() for r in rs)}
    return {"robot": robot, "lut": lut.to_json(), "heldout": res, "survey_mean_se_deg": sv, "variants_after_deg": variants,
            "survey_size_after_deg": by_size, "correlations": correlations(lut, held["plain"]), "gyro": gyro,
            "achieved_speed_mm_s": ach, "walks": {"survey": survey, "heldout": held}}


def bench(a, executor, progress) -> dict:
    cache, legs_cache = _cached(a)
    per_robot = []
    for robot in a.robots:
        if robot in cache:
            survey, held = cache[robot]
            progress(f"robot {robot}: walks from {a.cache}")
        else:
            progress(f"robot {robot}: {a.survey_runs} survey + {a.runs} held-out + {a.oracle_runs} calibrated walks per speed")
            survey = survey_walks(a.speeds, a.survey_runs, a.distance, "factory", robot, executor=executor)
            held = heldout_walks(a.speeds, a.runs, a.distance, "factory", robot, oracle_runs=a.oracle_runs, executor=executor)
            if a.cache:
                with open(a.cache, "a") as f:  # one line per robot; a cut line is skipped when read
                    f.write(json.dumps({"key": _key(a, robot), "survey": survey, "held": held}) + "\n")
        legs = None
        if a.legs_runs:
            legs = legs_cache.get(robot)
            if legs is None:
                progress(f"robot {robot}: leg calibration ({a.legs_method}) + {a.legs_runs} walks per speed")
                legs = legs_walks(a, robot, executor)
                if a.cache:
                    with open(a.cache, "a") as f:
                        f.write(json.dumps({"key": _legs_key(a, robot), "kind": "legs"} | legs) + "\n")
            held = held | {"calibration": legs["held"]}
        per_robot.append(robot_result(a, robot, survey, held) | ({"legs_rms_offset_error_deg": legs["rms_all_deg"]}
                                                                 if legs else {}))
    return _report(a, per_robot)


def _report(a, per_robot: list[dict]) -> dict:
    heading, scatter, variants, terms, zs = [], [], [], [], []
    for p in per_robot:
        h, robot = p["heldout"], p["robot"]
        b, f, o, br = (h["heading_error_before_deg"], h["heading_error_after_deg"],
                       h.get("heading_error_oracle_calibration_deg"), h.get("best_ratio_from_survey"))
        lg = h.get("heading_error_calibration_deg")
        dev = [s["path_deviation_deg_per_mm"] for s in h["speeds"] if s.get("path_deviation_deg_per_mm") is not None]
        devo = [s["path_deviation_oracle_deg_per_mm"] for s in h["speeds"] if s.get("path_deviation_oracle_deg_per_mm") is not None]
        p["hard"] = br is None or br > HARD_RATIO
        heading.append([robot, _r(b), _r(f), _r(o), _r(lg), _r(f / b) if b and f is not None else None, _r(br),
                        "hard" if p["hard"] else "easy", p["lut"]["model"],
                        _r(statistics.fmean(dev), 5) if dev else None, _r(statistics.fmean(devo), 5) if devo else None,
                        h["falls"]])
        for s in h["speeds"]:
            if s.get("runs"):
                sm, sse = p["survey_mean_se_deg"][s["speed_mm_s"]]
                z = (s["mean_before_deg"] - sm) / (sse ** 2 + s["se_mean_deg"] ** 2) ** 0.5 if sm is not None and sse else None
                if z is not None:
                    zs.append(z)
                scatter.append([robot, s["speed_mm_s"], s["runs"], _r(sm), _r(s["mean_before_deg"]), _r(z),
                                _r(s["mean_after_deg"]), _r(s["se_mean_deg"]), _r(s["std_deg"]), _r(s["scatter_floor_deg"]),
                                _r(s["heading_error_before_deg"]), _r(s["heading_error_after_deg"])])
        v, z = p["variants_after_deg"], p["survey_size_after_deg"]
        variants.append([robot, _r(b), _r(v["speed"]), _r(v["linear"]), _r(v["constant"]), _r(f)]
                        + [_r(z[k]) for k in sorted(z)] + [_r(h["scatter_floor_deg"])])
        c, ach = p["correlations"], p["achieved_speed_mm_s"]
        terms.append([robot, _r(c["achieved_speed_mm_s"]), _r(c["duration_s"]), _r(c["true_heading_change_deg"]), c["walks"],
                      " / ".join(f"{ach['survey'][s]:.0f}, {ach['heldout'][s]:.0f}" for s in sorted(ach["survey"]))])
    summary = []
    tuning = [p for p in per_robot if p["robot"] in a.tuning_robots]
    fresh = [p for p in per_robot if p["robot"] not in a.tuning_robots]
    for name, group in (("held-out robots, easy (best ratio <= 0.5)", [p for p in fresh if not p["hard"]]),
                        ("held-out robots, hard (best ratio > 0.5)", [p for p in fresh if p["hard"]]),
                        ("held-out robots, all", fresh), ("tuning robots", tuning)):
        if not group:
            continue
        h = [p["heldout"] for p in group]
        bs = [x["heading_error_before_deg"] for x in h]
        fs = [x["heading_error_after_deg"] for x in h]
        ratios = [f / b for b, f in zip(bs, fs, strict=True) if b]

        def med(key, h=h):
            v = [x.get(key) for x in h if x.get(key) is not None]
            return _r(statistics.median(v)) if v else None

        summary.append([name, ", ".join(str(p["robot"]) for p in group), _r(statistics.median(bs)),
                        _r(statistics.median(fs)), _r(statistics.median(ratios)), med("scatter_floor_deg"),
                        med("heading_error_oracle_calibration_deg"), med("heading_error_calibration_deg"),
                        f"{sum(r <= 0.5 for r in ratios)}/{len(ratios)}"])
    rot_rows, rot_summary = _rotation_tables(per_robot, tuning, fresh)
    sizes = sorted(per_robot[0]["survey_size_after_deg"]) if per_robot else []
    walks = f"{a.survey_runs} survey + {a.runs} held-out walks per speed and robot"
    for p in per_robot:  # keys to strings for strict JSON
        p["survey_size_after_deg"] = {str(k): v for k, v in p["survey_size_after_deg"].items()}
        p["survey_mean_se_deg"] = {str(k): v for k, v in p["survey_mean_se_deg"].items()}
    return {
        "benchmark": "walk_odometry_lut",
        "seeds": {"robots": a.robots, "survey runs": "robot seed", "held-out runs": f"robot seed + {HELDOUT_RUN_SEED}",
                  "tuning robots": a.tuning_robots},
        "tuning": "the table has no tuned constant; the fits, the auto rule and the hard-case rule (best ratio > 0.5) "
                  "were chosen looking at the tuning robots' walks only (reported apart)",
        "scene_set": f"{a.distance / 1000:.0f} m straight walks from the penalty mark towards the centre at "
                     f"{', '.join(map(str, a.speeds))} mm/s, factory encoder offsets",
        "robots": per_robot, "realism": from_args(a).to_json(),
        # rms of z = (held-out mean - survey mean) / combined standard error over robots x speeds:
        # about 1 when the survey and held-out walks differ by chance only
        "survey_heldout_rms_z": _r((statistics.fmean([z * z for z in zs])) ** 0.5) if zs else None,
        "tables": [
            {"name": "rotation_summary", "title": f"Heading error after {a.distance / 1000:.0f} m on held-out walks, "
                                                  "medians over the robots: the report's odometry (rotation from the "
                                                  "legs), its table, the rotation from the gyro (the default), and the "
                                                  "cause corrected",
             "columns": ["robots", "seeds", "odometry (legs) [deg]", "+ table [deg]", "gyro rotation [deg]",
                         "gyro + table [deg]", "true offsets as calibration [deg]",
                         f"legs calibration ({a.legs_method}) [deg]", "table / odometry", "gyro / odometry",
                         "table halved", "gyro halved"], "rows": rot_summary},
            {"name": "rotation", "title": "Per robot: the same walks, each odometry's mean |heading error| [deg] "
                                          "(r = within-speed correlation of the error with the walk's true heading "
                                          "change: the turn the odometry does not see)",
             "columns": ["robot seed", "case", "odometry (legs)", "+ table", "gyro rotation", "gyro + table",
                         "true offsets as calibration", f"legs calibration ({a.legs_method})",
                         f"gyro, legs calibration ({a.legs_method})", "r legs + table", "r gyro",
                         "gyro fallbacks"], "rows": rot_rows},
            {"name": "heading", "title": f"Odometry heading error after {a.distance / 1000:.0f} m on held-out walks "
                                         f"({walks}; {a.oracle_runs} calibrated): table vs correcting the cause",
             "columns": ["robot seed", "without table [deg]", "with table [deg]", "true offsets as calibration [deg]",
                         f"legs calibration ({a.legs_method}) [deg]", "with / without", "best ratio (survey)", "case", "fit", "path deviation [deg/mm]",
                         "path deviation calibrated [deg/mm]", "falls"], "rows": heading},
            {"name": "summary", "title": "Medians over the robots, hard cases apart (hard: even a perfect per-speed "
                                         "table cannot halve the error, predicted from the survey alone)",
             "columns": ["robots", "seeds", "without table [deg]", "with table [deg]", "with / without",
                         "scatter floor [deg]", "true offsets as calibration [deg]",
                         f"legs calibration ({a.legs_method}) [deg]", "halved"], "rows": summary},
            {"name": "scatter", "title": "Systematic part vs scatter of the held-out heading error per speed "
                                         "(signed means; se = standard error of the held-out mean; z = held-out minus "
                                         "survey mean over their combined standard error)",
             "columns": ["robot seed", "speed [mm/s]", "walks", "survey mean [deg]", "mean before [deg]",
                         "z held-out vs survey", "mean after [deg]", "se [deg]", "std [deg]", "scatter floor [deg]", "|error| before [deg]", "|error| after [deg]"], "rows": scatter},
            {"name": "variants", "title": "Held-out |heading error| [deg] by fit and by survey size (auto fit)",
             "columns": ["robot seed", "without table", "speed (report)", "linear", "constant", "auto (default)"]
                        + [f"auto, {k} survey walks" for k in sizes] + ["scatter floor"], "rows": variants},
            {"name": "terms", "title": "What the table does not index: correlation of the corrected error with per-walk "
                                       "quantities (within speeds), and the achieved speeds",
             "columns": ["robot seed", "r achieved speed", "r duration", "r true heading change", "walks",
                         "achieved speed survey, held-out [mm/s] per speed"], "rows": terms},
        ],
    }


def _rotation_tables(per_robot: list[dict], tuning: list[dict], fresh: list[dict]) -> tuple[list, list]:
    """The rotation comparison: per robot, and medians per group (hard cases apart)."""
    def cols(p):
        h, g = p["heldout"], p["gyro"]["heldout"]
        return (h["heading_error_before_deg"], h["heading_error_after_deg"], g["heading_error_before_deg"],
                g["heading_error_after_deg"], h.get("heading_error_oracle_calibration_deg"),
                h.get("heading_error_calibration_deg"), g.get("heading_error_calibration_deg"))

    rows = []
    for p in per_robot:
        c = cols(p)
        rows.append([p["robot"], "hard" if p["hard"] else "easy"] + [_r(x) for x in c]
                    + [_r(p["correlations"]["true_heading_change_deg"]),
                       _r(p["gyro"]["correlations"]["true_heading_change_deg"]), p["gyro"]["fallbacks"]])
    summary = []
    for name, group in (("held-out robots, easy (best ratio <= 0.5)", [p for p in fresh if not p["hard"]]),
                        ("held-out robots, hard (best ratio > 0.5)", [p for p in fresh if p["hard"]]),
                        ("held-out robots, all", fresh), ("tuning robots", tuning)):
        if not group:
            continue
        cs = [cols(p) for p in group]

        def med(i, cs=cs):
            v = [c[i] for c in cs if c[i] is not None]
            return _r(statistics.median(v)) if v else None

        rt = [c[1] / c[0] for c in cs if c[0] and c[1] is not None]
        rg = [c[2] / c[0] for c in cs if c[0] and c[2] is not None]
        summary.append([name, ", ".join(str(p["robot"]) for p in group)] + [med(i) for i in range(6)]
                       + [_r(statistics.median(rt)) if rt else None, _r(statistics.median(rg)) if rg else None,
                          f"{sum(r <= 0.5 for r in rt)}/{len(rt)}", f"{sum(r <= 0.5 for r in rg)}/{len(rg)}"])
    return rows, summary


def _main(a, progress) -> dict:
    with context_from_args(a):
        return run_on_executor(a, a.runs * len(a.speeds), lambda ex: bench(a, ex, progress))


if __name__ == "__main__":
    raise SystemExit(run_script(__doc__, options, _main, tables_text))
