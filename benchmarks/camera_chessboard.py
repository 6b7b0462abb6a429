"""Chessboard on honest MuJoCo shots vs field lines vs the report's 5-parameter EA, same robots.

Per robot seed s (201-210, the robots of `camera_lines_bench`; see "Tuning seeds" below), with
the faults `sim_shots.draw_real_faults(rng [s, 31])` (HULKs-like camera
corrections, IMU mounting error, encoder offsets N(0, 1 deg) of every joint):

* field lines: `shoot_lines` (B-Human 5-pan sweep) + `calibrate_lines(hulks9)` (vision's public API);
* chessboard, MuJoCo shots (`naokit.vision.adapters.sim_board_shots.shoot_boards`: the boards in
  the MuJoCo scene in front of the robot as the physics stands it, measured head angles and IMU,
  blur and noise), placed by a person (robot 3 mm / 0.3 deg, each board 2 mm / 0.3 deg), fitted
  with the robot's pose on the floor (`--robot-pose fit`, the default for such sets) and with the
  report's fixed chain (`--robot-pose fixed`);
* the same with exact placement (the physics' own floor: settling, turning on the feet, leg
  encoder offsets in the leg FK, IMU, rendering);
* the report's 5-parameter (1+1)-EA (`camera_matrix.REPORT_PARAMS`, no pans) on the person-placed
  MuJoCo shots;
* chessboard on homography shots (exact projection through the solver's own chain: the old floor).

Errors: over the 8 camera/body offsets every method estimates (BodyRoll, BodyTilt, roll/tilt/pan of
each camera: `lines.PARAM_SETS["hulks9"]`), the tilts as CameraTilt + HeadTilt where HeadTilt is
fitted apart (`equivalent_line_truth`), pans as 0 for the report's 5-parameter model (it has none).
HeadPan is left out of the comparison: every method's HeadPan (or robot yaw) carries the robot's
own yaw on its feet. A refused calibration counts as not calibrated (column "calibrated").

Tuning seeds: the shot plan (second head pitch per camera, board distances), the standing boards'
light and the robot-pose nuisance were chosen looking at robot seeds 201 and 202 (exact
placement); no setting was chosen on 203-210 - the table gives those apart as well. With hand-placed
boards a robot's set is often refused (too few usable shots determine a pan or roll), so the median
over the calibrated robots needs many robots: with 4, which two pass decides the row.

    naokit bench camera_chessboard --args="--jobs 2"
"""

from __future__ import annotations

import math
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from naokit import cli_common as cc
from naokit.benchmark import run_script, tables_text

SEEDS = list(range(201, 211))
TUNING_SEEDS = (201, 202)
METHODS = [("lines", "field lines, hulks9 (vision's default), MuJoCo shots"),
           ("cb_fit", "chessboard, MuJoCo shots, person-placed, robot pose fitted (default)"),
           ("cb_fixed", "chessboard, MuJoCo shots, person-placed, report's fixed chain"),
           ("cb_exact", "chessboard, MuJoCo shots, exact placement, robot pose fitted (physics floor)"),
           ("report5", "report's 5-parameter (1+1)-EA, MuJoCo shots, person-placed"),
           ("homography", "chessboard LSQ, homography shots (old floor, not honest)")]


def _options(ap) -> None:
    ap.add_argument("--seeds", type=cc.seed, nargs="+", default=SEEDS, help="robot seeds (default 201-210)")
    ap.add_argument("--jobs", type=cc.positive_int(2), default=1, help="robots at a time (processes, at most 2)")


def _common(names_est: dict, truth: dict, sensor: dict | None = None) -> tuple[dict, float, float]:
    """Errors [deg] over the 8 camera/body offsets; `names_est` maps the fitted names to rad.

    Estimate and truth are both brought into the 8-offset parameterisation by the same exact
    re-decomposition (`equivalent_line_truth`): a fitted HeadTilt goes into the camera
    rotations, and the truth is what the method's own chain needs - minus the accelerometer's
    tilt error (`sensor["imu_tilt_error"]`) in BodyRoll/BodyTilt, and, where the method does not
    fit HeadPan, the true HeadPan on the leaning torso (`sensor["torso_attitude"]`)."""
    from naokit.vision.matrix.lines import PARAM_SETS, equivalent_line_truth

    common = PARAM_SETS["hulks9"]
    sensor = sensor or {}
    names = tuple(common) + (("HeadPan",) if "HeadPan" in names_est else ())
    eq = equivalent_line_truth(truth, names, sensor.get("torso_attitude"), sensor.get("imu_tilt_error"))
    est = equivalent_line_truth(names_est, names)
    err = {n: math.degrees(est[n] - eq[n]) for n in common}
    e = np.array(list(err.values()))
    return {k: round(v, 4) for k, v in err.items()}, float(np.sqrt(np.mean(e ** 2))), float(np.max(np.abs(e)))


def _sensor(ss) -> dict | None:
    """The shot set's sensor truth (torso attitude, IMU tilt error) from its ground truth."""
    import json

    from naokit.vision.matrix.lines import line_truth

    if not ss.ground_truth:
        return None
    path = Path(ss.folder) / ss.ground_truth
    t = line_truth(json.loads(path.read_text()))
    return {"torso_attitude": t["torso_attitude"], "imu_tilt_error": t["imu_tilt_error"]}


def _px(before, after) -> dict:
    return {"near_px_before": before.near, "near_px_after": after.near,
            "far_px_before": before.far, "far_px_after": after.far, "px_after": after.rms}


def _chessboard(ss, truth: dict, mode: str, seed: int) -> dict:
    from naokit.vision.matrix.chessboard import calibrate_chessboard, robot_pose_json

    t0 = time.process_time()
    try:
        res = calibrate_chessboard(ss, ("lsq",), np.random.default_rng(seed), robot_pose=mode)
    except Exception as exc:  # a refused calibration is a result of the benchmark
        return {"error": str(exc), "cpu_s": time.process_time() - t0}
    rep = res.reports[0]
    errs, rms, worst = _common({n: rep.offsets[n] for n in res.names}, truth, _sensor(ss))
    out = {"rms_deg": rms, "worst_deg": worst, "errors_deg": errs, **_px(rep.before, rep.after),
           "fitted": list(res.names), "shots_used": len(res.observations), "shots_skipped": len(res.skipped),
           "noise_px": res.noise_px, "robot_pose": robot_pose_json(rep.offsets), "cpu_s": time.process_time() - t0}
    missing = [c for c in ("top", "bottom") if f"CameraRoll_{c}" not in res.names]
    if missing:  # a camera no usable shot showed keeps its old (here: zero) offsets - not a calibrated robot
        out["error"] = f"{' and '.join(missing)} camera not calibrated (no usable shot of it)"
    return out


def one_robot(seed: int) -> dict:
    from naokit.vision.adapters.board_render import shoot_sim
    from naokit.vision.adapters.sim_board_shots import BoardShootConfig, shoot_boards
    from naokit.vision.adapters.sim_shots import (
        LineShootConfig,
        draw_real_faults,
        shoot_lines,
        true_offsets,
    )
    from naokit.vision.matrix import camera_matrix as cm
    from naokit.vision.matrix.lines import calibrate_lines

    faults = draw_real_faults(np.random.default_rng([seed, 31]))
    truth = true_offsets(faults)
    row: dict = {"seed": seed, "true_offsets_deg": {k: round(math.degrees(v), 3) for k, v in truth.items()}}
    with tempfile.TemporaryDirectory(prefix="naokit-cb-") as tmp:
        folder = Path(tmp)
        t0 = time.process_time()
        ls, _ = shoot_lines(folder / "lines", seed, LineShootConfig(), faults=faults)
        try:
            r = calibrate_lines(ls, "hulks9")
            errs, rms, worst = _common({n: r.offsets[n] for n in r.names}, truth, _sensor(ls))  # fitted only
            row["lines"] = {"rms_deg": rms, "worst_deg": worst, "errors_deg": errs, "px_after": r.rms_px_after,
                            "near_px_before": r.near_px_before, "near_px_after": r.near_px_after,
                            "far_px_before": r.far_px_before, "far_px_after": r.far_px_after}
        except Exception as exc:
            row["lines"] = {"error": str(exc)}
        row["lines"].update(robot_seconds=ls.robot_seconds, cpu_s=time.process_time() - t0)
        person, _ = shoot_boards(folder / "person", seed, BoardShootConfig(), faults=faults)
        exact, _ = shoot_boards(folder / "exact", seed, BoardShootConfig().exact(), faults=faults)
        for key, ss, mode in (("cb_fit", person, "fit"), ("cb_fixed", person, "fixed"), ("cb_exact", exact, "fit")):
            row[key] = {**_chessboard(ss, truth, mode, seed), "robot_seconds": ss.robot_seconds}
        t0 = time.process_time()
        obs, _ = cm.build_observations(person)
        p5 = cm.CalibrationProblem(obs, cm.REPORT_PARAMS)
        run5 = cm.solve(p5, "ea", np.random.default_rng(seed))
        off5 = p5.offsets(run5.x)
        errs, rms, worst = _common({n: off5[n] for n in cm.REPORT_PARAMS}, truth, _sensor(person))
        zero = cm.split_errors(p5, p5.offsets(np.zeros(len(cm.REPORT_PARAMS))))
        row["report5"] = {"rms_deg": rms, "worst_deg": worst, "errors_deg": errs,
                          **_px(zero, cm.split_errors(p5, off5)), "robot_seconds": person.robot_seconds,
                          "cpu_s": time.process_time() - t0}
        hs = shoot_sim(folder / "homography", np.random.default_rng([seed, 41]), truth, robot=f"sim-{seed}")
        row["homography"] = _chessboard(hs, truth, "fixed", seed)
    return row


def _med(vals):
    v = [x for x in vals if isinstance(x, int | float)]
    return round(float(np.median(v)), 3) if v else None


def _table(rows: list[dict], name: str, title: str) -> dict:
    out = []
    for key, label in METHODS:
        ok = [r[key] for r in rows if "error" not in r[key]]
        out.append([label, f"{len(ok)} of {len(rows)}",
                    _med([v["rms_deg"] for v in ok]), round(max(v["rms_deg"] for v in ok), 3) if ok else None,
                    round(max(v["worst_deg"] for v in ok), 3) if ok else None,
                    f"{_med([v['near_px_before'] for v in ok])} -> {_med([v['near_px_after'] for v in ok])}",
                    f"{_med([v['far_px_before'] for v in ok])} -> {_med([v['far_px_after'] for v in ok])}",
                    _med([r[key].get("robot_seconds") for r in rows])])
    return {"name": name, "title": title,
            "columns": ["method", "calibrated", "median RMS error [deg]", "max RMS error [deg]",
                        "worst offset error [deg]", "near px before -> after (median)",
                        "far px before -> after (median)", "robot seconds"],
            "rows": out}


def run(args, progress) -> dict:
    from concurrent.futures import ProcessPoolExecutor

    seeds = list(args.seeds)
    progress(f"robots {' '.join(map(str, seeds))} ({args.jobs} at a time) ...")
    if args.jobs > 1:
        with ProcessPoolExecutor(max_workers=min(2, args.jobs)) as pool:
            rows = list(pool.map(one_robot, seeds))
    else:
        rows = [one_robot(s) for s in seeds]
    span = f"{seeds[0]}-{seeds[-1]}" if seeds == list(range(seeds[0], seeds[-1] + 1)) else " ".join(map(str, seeds))
    tables = [_table(rows, "methods", f"camera-matrix offsets error on robots {span} (8 camera/body offsets; "
                                      f"tuning seeds {TUNING_SEEDS[0]}, {TUNING_SEEDS[1]})")]
    held = [r for r in rows if r["seed"] not in TUNING_SEEDS]
    if held and len(held) < len(rows):
        tables.append(_table(held, "held_out", "the same on the robots no setting was chosen on ("
                             + ", ".join(str(r["seed"]) for r in held) + ")"))
    return {"seeds": seeds, "tuning_seeds": list(TUNING_SEEDS),
            "scene_set": "simulated NAOs with real-robot-like camera offsets; chessboards: hsl2026-small, robot on the "
                         "T-junction of side line and centre line, 15 shots (3 head directions x 5 boards); lines: "
                         "standard pose 1.5 m out from the goal-area corner",
            "per_robot": rows, "tables": tables}


if __name__ == "__main__":
    sys.exit(run_script(__doc__, _options, run, tables_text, seed_default=None))
