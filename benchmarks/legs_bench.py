"""Leg-calibration benchmark: seeded simulated robots with factory offsets, every
calibration variant, offset errors against the injected truth, and the straight-walk deviation
of each calibration (report 4.3.6) next to factory and perfect calibrations in the same run.

    nice .venv/bin/python benchmarks/legs_bench.py --robots 10 --walks 3 [--results FILE] [--json]

Results per robot are appended to the results file (default OUT_DIR/results.json) as they finish,
so an interrupted run resumes where it stopped (`--resume`, same settings only); an existing
results file is not overwritten without `--resume` or `--force`. The summary table is printed at
the end (`--json`: the whole result as one JSON object, with the table under "tables":
`naokit bench legs_bench --args="--robots 4 --walks 2 --distance 1500"` -> results/legs_bench.json).

Every calibration is judged over ALL 11 leg motors and, beside that, over the joints its fixture
makes observable (`naokit legs observability`: 1 with the feet strapped, 5 with the torso clamped);
no method is told which joints are faulty. `+bent` adds the second posture (the torso template
with the knees bent 60 deg, `naokit.sim.bent_template`), where the two knee-bend patterns are
swept as a whole with matched currents; `+straight` is its equal-information control: exactly
the same sweeps (same measurements and robot time) in the straight template.
"""

from __future__ import annotations

import math
import os
import platform
import time
from pathlib import Path

import numpy as np

from naokit import cli_common as cc
from naokit.benchmark import run_script
from naokit.executor import Job, add_executor_options, executor_from_args, run_jobs

VARIANTS = [  # (name, method, fixture, gyro[, init])
    ("sensors/feet", "sensors", "feet", False),
    ("currents/feet", "currents", "feet", False),
    ("currents/feet+gyro", "currents", "feet", True),
    ("summed/feet", "summed", "feet", False),
    ("matched/feet+gyro", "matched", "feet", True),
    ("sensors/torso", "sensors", "torso", False),
    ("currents/torso", "currents", "torso", False),
    ("summed/torso", "summed", "torso", False),
    ("sensors>currents/torso", "currents", "torso", False, "sensors"),
    # the second posture (the day's default): the knee-bend patterns swept in the bent-knee template
    ("sensors>currents/torso+bent", "currents", "torso", False, "sensors", 60.0),
    # its equal-information control: the same pattern sweeps (same measurements, same robot time)
    # in the straight template
    ("sensors>currents/torso+straight", "currents", "torso", False, "sensors", 0.0),
]


def one_robot(seed: int, sigma_deg: float, walks: int, distance_mm: float, speed: float, variants: list[str],
              out_dir: str) -> dict:
    from naokit.calibrate.procedures import LEG_MOTORS, rms_error
    from naokit.calibrate.run import calibrate_sim, calibration_of, true_calibration
    from naokit.errors import SafetyStop
    from naokit.robot.calibration import JointCalibration, save_calibration
    from naokit.robot.port import JOINT_INDEX, JOINT_NAMES
    from naokit.sim import Faults
    from naokit.walk.evaluation import evaluate_straight_walk

    d = Path(out_dir) / f"robot{seed}"
    d.mkdir(parents=True, exist_ok=True)
    faults = Faults.from_seed(seed, sigma_encoder=math.radians(sigma_deg))
    truth = true_calibration(faults)
    offsets_file = d / "robot_offsets.toml"
    save_calibration(offsets_file, JointCalibration(np.array(faults.encoder_offsets)))
    perfect = np.zeros(len(JOINT_NAMES))
    for j in LEG_MOTORS:
        perfect[JOINT_INDEX[j]] = truth[j]
    perfect[JOINT_INDEX["RHipYawPitch"]] = perfect[JOINT_INDEX["LHipYawPitch"]]
    save_calibration(d / "perfect.toml", JointCalibration(perfect))

    def walk(cal: Path | None) -> tuple[float, int]:
        r = evaluate_straight_walk(speed_mm_s=speed, distance_mm=distance_mm, runs=walks, offsets=str(offsets_file),
                                   calibration=None if cal is None else str(cal), seed=seed)
        return r.mean_abs_deviation_deg_per_mm, r.falls

    rows = []
    dev, falls = walk(None)
    rows.append({"variant": "factory", "rms_all_deg": math.degrees(rms_error({j: 0.0 for j in LEG_MOTORS}, truth, LEG_MOTORS)),
                 "rms_observable_deg": None, "sim_s": 0.0, "wall_s": 0.0, "dev": dev, "falls": falls})
    for name, method, fixture, gyro, *extra in VARIANTS:
        if name not in variants:
            continue
        init = extra[0] if extra else "zero"
        second = math.radians(extra[1]) if len(extra) > 1 else None
        try:
            r = calibrate_sim(method, faults, seed=seed, fixture=fixture, gyro=gyro, init=init, second_knee=second)
        except SafetyStop as exc:  # e.g. a joint reached 80 degC: the report's abort, recorded as such
            rows.append({"variant": name, "safety_stop": str(exc)})
            continue
        p = d / f"{name.replace('/', '_').replace('+', '_').replace('>', '_')}.toml"
        save_calibration(p, calibration_of(r))
        dev, falls = walk(p)
        rows.append({"variant": name, "rms_all_deg": r.rms_all_deg, "rms_observable_deg": r.rms_error_deg,
                     "observable": r.observable_joints, "sim_s": r.sim_seconds, "wall_s": r.wall_seconds,
                     "dev": dev, "falls": falls,
                     "error_deg": {j: math.degrees(r.estimated[j] - truth[j]) for j in LEG_MOTORS}})
    dev, falls = walk(d / "perfect.toml")
    rows.append({"variant": "perfect", "rms_all_deg": 0.0, "rms_observable_deg": 0.0, "sim_s": 0.0, "wall_s": 0.0,
                 "dev": dev, "falls": falls})
    return {"seed": seed, "rows": rows}


def summarise(results: list[dict]) -> list[dict]:
    names = []
    for r in results:
        for row in r["rows"]:
            if row["variant"] not in names:
                names.append(row["variant"])
    out = []
    for n in names:
        allrows = [row for r in results for row in r["rows"] if row["variant"] == n]
        rows = [row for row in allrows if "safety_stop" not in row]
        if not rows:
            out.append({"variant": n, "robots": 0, "safety_stops": len(allrows)})
            continue
        obs = [row["rms_observable_deg"] for row in rows if row["rms_observable_deg"] is not None
               and not (isinstance(row["rms_observable_deg"], float) and math.isnan(row["rms_observable_deg"]))]
        out.append({"variant": n, "robots": len(rows), "safety_stops": len(allrows) - len(rows),
                    "mean_abs_deviation_deg_per_mm": float(np.mean([row["dev"] for row in rows])),
                    "median_deviation_deg_per_mm": float(np.median([row["dev"] for row in rows])),
                    "falls": int(sum(row["falls"] for row in rows)),
                    "rms_all_deg": float(np.sqrt(np.mean([row["rms_all_deg"] ** 2 for row in rows]))),
                    "rms_observable_deg": float(np.sqrt(np.mean(np.square(obs)))) if obs else None,
                    "max_sim_s": float(max(row["sim_s"] for row in rows)),
                    "max_wall_s": float(max(row["wall_s"] for row in rows))})
    return out


LABELS = {"factory": "factory (none)", "sensors/feet": "sensors / feet (4.3.3.1)",
          "currents/feet": "currents / feet (4.3.3.2, the report's)", "currents/feet+gyro": "currents / feet + gyro",
          "summed/feet": "summed / feet (RoboCup 2012)", "matched/feet+gyro": "matched / feet + gyro (naokit)",
          "sensors/torso": "sensors / torso", "currents/torso": "currents / torso", "summed/torso": "summed / torso",
          "sensors>currents/torso": "sensors > currents / torso",
          "sensors>currents/torso+bent": "sensors > currents / torso + knee-bend sweeps, knees bent 60 deg (default)",
          "sensors>currents/torso+straight": "sensors > currents / torso + the same sweeps, legs straight (control)",
          "perfect": "perfect (the injected offsets)"}
OBSERVABLE = {"feet": 1, "torso": 5}  # observable joints per fixture (naokit legs observability)


def result_table(summary: list[dict], meta: dict, robots: int) -> dict:
    """The README/docs table: RMS offset error over all 11 joints always beside the observable ones."""
    def r(v, n):
        return None if v is None else round(float(v), n)

    rows = []
    for s in summary:
        v = s["variant"]
        fixture = v.split("/")[-1].split("+")[0] if "/" in v else None
        obs = "-" if fixture is None else f"{OBSERVABLE.get(fixture, '?')} of 11"
        if v.endswith("+bent"):
            obs = "11 of 11 (second posture)"
        if not s.get("robots"):
            rows.append([LABELS.get(v, v), 0, None, None, None, None, obs, f"{s['safety_stops']} of {s['safety_stops']}"])
            continue
        stops = "-" if v in ("factory", "perfect") else f"{s['safety_stops']} of {s['robots'] + s['safety_stops']}"
        rows.append([LABELS.get(v, v), s["robots"], r(s["mean_abs_deviation_deg_per_mm"], 5), s["falls"],
                     r(s["rms_all_deg"], 3), r(s["rms_observable_deg"], 3) if v != "factory" else None, obs, stops])
    return {"name": "variants", "title": f"{robots} seeded robots, factory offsets sigma {meta['sigma_deg']:g} deg, "
                                         f"{meta['walks']} walks of {meta['distance_mm']:.0f} mm at "
                                         f"{meta['speed_mm_s']:.0f} mm/s per calibration",
            "columns": ["calibration (method / fixture)", "robots", "mean |dev| [deg/mm]", "falls",
                        "RMS offset error, all 11 joints [deg]", "RMS offset error, observable joints [deg]",
                        "observable joints", "80 degC stops"],
            "rows": rows}


def options(ap) -> None:
    ap.add_argument("--robots", type=cc.positive_int(10000), default=10)
    ap.add_argument("--first-seed", type=cc.seed, default=1)
    ap.add_argument("--sigma-deg", type=cc.nonneg_float("deg", 45), default=1.0)
    ap.add_argument("--walks", type=cc.positive_int(1000), default=3, help="straight walks per calibration and robot")
    ap.add_argument("--distance", type=cc.positive_float("mm", 100000), default=2000.0, help="[mm]")
    ap.add_argument("--speed", type=cc.positive_float("mm/s", 1000), default=150.0, help="[mm/s]")
    ap.add_argument("--variants", nargs="+", choices=[v[0] for v in VARIANTS], default=[v[0] for v in VARIANTS],
                    help="(default: all)")
    ap.add_argument("--jobs", type=cc.positive_int(64), default=None, help="same as --workers (default 2)")
    add_executor_options(ap)
    ap.add_argument("--out-dir", type=cc.output_dir, default="out/legs_bench")
    ap.add_argument("--results", type=cc.output_file, default=None,
                    help="results file, also the resume file (default: OUT_DIR/results.json)")
    ap.add_argument("--resume", action="store_true", help="continue the run saved in the results file")
    ap.add_argument("--force", action="store_true", help="start afresh over an existing results file")


def run(a, progress) -> dict:
    from naokit.fileio import atomic_write_json, read_json

    t0 = time.perf_counter()
    res_file = Path(a.results or Path(a.out_dir) / "results.json")
    cc.check_state_path(res_file, resume=a.resume, force=a.force, what="--results")
    meta = {"machine": platform.platform(), "cpus": os.cpu_count(), "sigma_deg": a.sigma_deg, "walks": a.walks,
            "distance_mm": a.distance, "speed_mm_s": a.speed}
    done: list[dict] = []
    if a.resume:
        saved = read_json(res_file)
        cc.check_resume_matches(saved.get("meta", {}), {k: meta[k] for k in ("sigma_deg", "walks", "distance_mm",
                                                                              "speed_mm_s")}, str(res_file))
        done = saved.get("robots", [])
    seeds = [s for s in range(a.first_seed, a.first_seed + a.robots) if s not in {r["seed"] for r in done}]
    if a.workers is None:
        a.workers = a.jobs if a.jobs is not None else 2
    executor = executor_from_args(a, len(seeds))

    def finished(job, row) -> None:  # in the driver: saved once per robot, atomically (the resume file)
        done.append(row)
        progress(f"robot {row['seed']} done ({time.perf_counter() - t0:.0f} s)")
        atomic_write_json(res_file, {"meta": meta, "robots": done, "summary": summarise(done)})

    sweep = run_jobs([Job(f"robot={s}", one_robot, (s, a.sigma_deg, a.walks, a.distance, a.speed, a.variants,
                                                     str(a.out_dir)), seed=s) for s in seeds],
                     executor, on_result=finished, progress=True)
    for f in sweep.failures:
        progress(f"robot {f['seed']} FAILED: {f['error']}")
    done.sort(key=lambda r: r["seed"])
    summary = summarise(done)
    result = {"meta": meta, "robots": done, "summary": summary, "wall_seconds": time.perf_counter() - t0,
              "executor": sweep.executor, "failures": sweep.failures,
              "seeds": [r["seed"] for r in done], "tables": [result_table(summary, meta, len(done))]}
    atomic_write_json(res_file, result)
    return result | {"results_file": str(res_file)}


def text(result: dict) -> str:
    meta, summary = result["meta"], result["summary"]
    lines = [f"leg calibration benchmark: {len(result['robots'])} robots, factory sigma {meta['sigma_deg']} deg, "
             f"{meta['walks']} walks of {meta['distance_mm']:.0f} mm at {meta['speed_mm_s']:.0f} mm/s per calibration "
             f"({meta['machine']})",
             f"{'variant':<22}{'mean|dev| deg/mm':>17}{'median':>9}{'falls':>6}{'RMS all':>9}{'RMS obs':>9}{'sim s':>7}"
             f"{'wall s':>7}{'stops':>6}"]
    for s in summary:
        if not s["robots"]:
            lines.append(f"{s['variant']:<22}{'(every run stopped for safety)':>50}{s['safety_stops']:>13}")
            continue
        ro = "-" if s["rms_observable_deg"] is None else f"{s['rms_observable_deg']:.3f}"
        lines.append(f"{s['variant']:<22}{s['mean_abs_deviation_deg_per_mm']:17.5f}{s['median_deviation_deg_per_mm']:9.5f}"
                     f"{s['falls']:6d}{s['rms_all_deg']:9.3f}{ro:>9}{s['max_sim_s']:7.0f}{s['max_wall_s']:7.1f}"
                     f"{s['safety_stops']:6d}")
    lines.append(f"results: {result['results_file']}")
    return "\n".join(lines)


if __name__ == "__main__":
    raise SystemExit(run_script(__doc__, options, run, text, seed_default=None))
