"""`naokit camera shoot | calibrate | bench`: the camera-matrix calibration of report 3.2.

    naokit camera shoot --sim --seed 3 --out shots/robot3        # simulated shot set
    naokit camera calibrate shots/robot3 --solver all            # LSQ, (1+1)-EA, CMA-ES side by side
    naokit camera calibrate shots/robot3 --json                  # one JSON object (least squares)
    naokit camera matrix-bench --robots 20 --seed 1 --json              # the benchmark of the issue's targets

Outputs of `calibrate` (folder `--out`, default DIR/calibration/): one overlay image per shot
(green circles = detected corners, red crosses = expected before, blue plus signs = after),
optionally `steps/` with one image per improving solver step, `report.json` with every number;
the calibration file (`--calibration`, default DIR/camera_calibration.toml) is written
atomically with the offsets of the chosen solver (`--solver all`: the one with the lowest RMS).
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import cv2
import numpy as np

from naokit import cli_common as cc
from naokit.cli import emit
from naokit.errors import InputError
from naokit.field.cli import add_field_argument
from naokit.fileio import atomic_write_bytes, atomic_write_json
from naokit.sim.realism import add_arguments as add_realism_args

MAX_STEP_IMAGES = 60


def register(csub) -> None:
    p = csub.add_parser("shoot", help="record a shot set (simulator: chessboards or field lines)")
    p.add_argument("--sim", action="store_true", required=True,
                   help="render the set in the simulator (the only source built in; a real robot's "
                        "set is recorded by the team, see the shots.yaml format in the README)")
    p.add_argument("--seed", type=cc.seed, default=1,
                   help="random seed: true offsets (unless --inject-offsets), placements, noise (default 1)")
    p.add_argument("--inject-offsets", type=cc.input_file, metavar="FILE", default=None,
                   help="true offsets from a file with a table offsets_deg (TOML/JSON/YAML)")
    p.add_argument("--max-offset-deg", type=cc.nonneg_float("deg", 45), default=3.0,
                   help="range of the random true offsets, +- this per parameter (default 3)")
    p.add_argument("--out", type=cc.output_dir, required=True, help="output folder of the shot set")
    p.add_argument("--resolution", choices=["1280x960", "640x480"], default=None,
                   help="camera resolution (chessboard default 1280x960, the NAO V5's; lines default 640x480; "
                        "640x480 keeps the field of view)")
    p.add_argument("--no-far", action="store_true",
                   help="only the report's <= 1 m boards (no standing boards at 1.3-1.8 m)")
    p.add_argument("--noise-dn", type=cc.nonneg_float("DN", 255), default=2.0, help="sensor read noise [8-bit levels] (default 2)")
    p.add_argument("--blur-px", type=cc.nonneg_float("px", 100), default=0.7, help="optical blur sigma [px] (default 0.7)")
    p.add_argument("--kind", choices=["chessboard", "lines"], default="chessboard",
                   help="chessboard = A4 boards around the robot (default); lines = field lines; both rendered by "
                        "MuJoCo from the simulated robot as it stands (honest shots)")
    p.add_argument("--renderer", choices=["mujoco", "homography"], default="mujoco",
                   help="--kind chessboard: mujoco = the boards in the MuJoCo scene in front of the standing robot "
                        "(default); homography = exact projection through the calibration's own chain (the floor)")
    p.add_argument("--placement", choices=["person", "exact"], default="person",
                   help="--kind chessboard --renderer mujoco: person = robot and boards placed with a person's errors "
                        "(3 mm / 0.3 deg robot, 2 mm / 0.3 deg per board; default), exact = placed exactly")
    add_field_argument(p, " (--kind lines)")
    p.add_argument("--sweep", choices=["planned", "bhuman5", "serpentine", "planned-flat"], default="planned",
                   help="--kind lines: head sweep (planned: 4 head-pitch rows x 5 yaws where the field model shows "
                        "lines, default; bhuman5: B-Human's 5 pans x 2 tilts; serpentine: NaoTH-style 9 x 4; "
                        "planned-flat: the planned rows at the nearest reachable pitch, for comparison)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    add_realism_args(p)
    p.set_defaults(func=_shoot)

    c = csub.add_parser("calibrate", help="calibrate the camera matrix from a shot set (chessboards or field lines)")
    c.add_argument("dir", type=cc.input_dir, help="shot-set folder (with shots.yaml/.yml/.json)")
    c.add_argument("--method", choices=["lines", "chessboard"], default=None,
                   help="calibration method (default: from the shot set's kind)")
    c.add_argument("--robot-pose", choices=["auto", "fit", "fixed"], default="auto",
                   help="chessboard: fit = the robot's pose on the floor fitted besides the offsets, fixed = the "
                        "report's model (the torso exactly where the set says); auto (default) = fit for sets a "
                        "standing robot recorded (capture times and torso offsets from the feet), else fixed")
    c.add_argument("--solver", choices=["lsq", "ea", "cma", "all"], default="lsq",
                   help="lsq = least squares (default), ea = the report's (1+1)-EA, cma = CMA-ES, all = side by side")
    c.add_argument("--params", default="auto",
                   help="chessboard: comma-separated offsets or auto (default: all the shots determine); "
                        "lines: bhuman6, hulks9 (default for lines), all, or comma-separated offsets")
    c.add_argument("--readings", choices=["modelled", "fixed"], default="modelled",
                   help="lines: fit every head pose's reading errors (HeadYaw/HeadPitch play, IMU) with their prior "
                        "(modelled, default) or take the recorded readings as exact (fixed, the previous model)")
    c.add_argument("--budget", type=cc.positive_int(10**8), default=None,
                   help="evaluations for ea/cma (default 6000), function evaluations for lsq (default 200)")
    c.add_argument("--plausible-px", type=cc.positive_float("px", 10000), default=3.0,
                   help="a shot whose RMS after calibration exceeds this is flagged and excluded (default 3)")
    c.add_argument("--calibration", type=cc.output_file, default=None, help="calibration file to write (default DIR/camera_calibration.toml)")
    c.add_argument("--out", type=cc.output_dir, default=None, help="folder for overlays and report.json (default DIR/calibration)")
    c.add_argument("--no-overlays", action="store_true", help="do not write overlay images")
    c.add_argument("--step-images", action="store_true",
                   help=f"also write an image per improving solver step (first shot, at most {MAX_STEP_IMAGES} per solver)")
    c.add_argument("--seed", type=cc.seed, default=1, help="random seed of the EA / CMA-ES (default 1)")
    c.add_argument("--json", action="store_true", help="print one JSON object (with --solver all: {\"solvers\": [...]})")
    c.set_defaults(func=_calibrate)

    b = csub.add_parser("matrix-bench", help="benchmark: seeded simulated robots, all solvers, the issue's targets")
    b.add_argument("--robots", type=cc.positive_int(10000), default=20, help="number of simulated robots (default 20)")
    b.add_argument("--seed", type=cc.seed, default=1, help="first seed; robot k uses seed+k (default 1)")
    b.add_argument("--solvers", type=cc.choice_list("lsq", "ea", "cma"), default="lsq,ea,cma", help="comma-separated solvers (default lsq,ea,cma)")
    b.add_argument("--report5", action="store_true",
                   help="also fit the report's parameterisation (no pan offsets) with least squares")
    b.add_argument("--out", type=cc.output_dir, default=None, help="keep the rendered shot sets under this folder")
    b.add_argument("--noise-dn", type=cc.nonneg_float("DN", 255), default=2.0, help="sensor read noise of the renders (default 2)")
    b.add_argument("--blur-px", type=cc.nonneg_float("px", 100), default=0.7, help="optical blur of the renders (default 0.7)")
    b.add_argument("--json", action="store_true", help="print one JSON object")
    b.set_defaults(func=_bench)


def _warn(msg: str) -> None:
    print(f"naokit: warning: {msg}", file=sys.stderr)


# ----------------------------------------------------------------------------- shoot

def _shoot(args) -> int:
    if args.kind == "lines":
        return _shoot_lines(args)
    if args.renderer == "mujoco":
        from naokit.vision.adapters.sim_board_shots import shoot_boards_cli

        return shoot_boards_cli(args)
    from naokit.vision.adapters.board_render import RenderOptions, random_offsets, shoot_sim
    from naokit.vision.matrix.camera_matrix import check_offsets, load_offsets_file
    from naokit.vision.matrix.camera_model import nao_v5_intrinsics

    if not (0.0 <= args.max_offset_deg <= 10.0):
        raise InputError(f"--max-offset-deg: {args.max_offset_deg} outside [0, 10]")
    if args.noise_dn < 0 or args.blur_px < 0:
        raise InputError("--noise-dn and --blur-px must not be negative")
    rng = np.random.default_rng(args.seed)
    truth = check_offsets(load_offsets_file(args.inject_offsets) if args.inject_offsets
                          else random_offsets(rng, args.max_offset_deg))
    w, h = (int(v) for v in (args.resolution or "1280x960").split("x"))
    opts = RenderOptions(noise_dn=args.noise_dn, blur_px=args.blur_px)
    ss = shoot_sim(args.out, rng, truth, nao_v5_intrinsics(w, h), opts, far=not args.no_far,
                   robot=f"sim-seed-{args.seed}", readings=_sensor_readings(args.seed))
    result = {"out": str(Path(args.out)), "shots": len(ss.shots), "images": [s.image for s in ss.shots],
              "true_offsets_deg": {k: round(math.degrees(v), 4) for k, v in truth.items()},
              "ground_truth": str(Path(args.out) / "ground_truth.json")}
    text = (f"{len(ss.shots)} shots rendered into {args.out}/ (shots.yaml, ground truth in ground_truth.json)\n"
            + "true offsets [deg]: " + ", ".join(f"{k} {math.degrees(v):+.2f}" for k, v in truth.items()))
    emit(result, args.json, text)
    return 0


def _sensor_readings(seed: int):
    """The recorded head/torso angles through the simulator's sensor model of --realism /
    --noise-scale (None under ideal x1: the shots record the true angles, as always)."""
    from naokit.sim.realism import current

    realism = current()
    if realism.is_ideal:
        return None
    import dataclasses

    from naokit.sim.realism_physics import configure
    from naokit.sim.robot import SimConfig
    from naokit.sim.sensors import StaticReadings

    sensors = StaticReadings(configure(SimConfig(), realism).sensors, seed)

    def read(shot):
        roll, pitch = sensors.torso(shot.torso_roll, shot.torso_pitch)
        return dataclasses.replace(shot, head_yaw=sensors.joint(shot.head_yaw), head_pitch=sensors.joint(shot.head_pitch),
                                   torso_roll=roll, torso_pitch=pitch)
    return read


# ----------------------------------------------------------------------------- calibrate

def result_json(result, report) -> dict:
    """The issue's machine-readable object for one solver."""
    names = result.names
    return {
        "method": "chessboard",
        "solver": report.run.solver,
        "offsets_deg": {n: round(math.degrees(report.offsets[n]), 5) for n in names},
        "true_offsets_deg": (None if result.true_offsets is None else
                             {n: round(math.degrees(result.true_offsets[n]), 5) for n in names}),
        "rms_px_before": _r(report.before.rms), "rms_px_after": _r(report.after.rms),
        "near_px_before": _r(report.before.near), "near_px_after": _r(report.after.near),
        "far_px_before": _r(report.before.far), "far_px_after": _r(report.after.far),
        "shots_used": result.shots_used,
        "shots_skipped": result.skipped,
        "robot_seconds": None,
        "observability": {n: {"std_deg_per_px": result.identifiability.std_deg_per_px.get(n)} for n in names},
    }


def _r(v):
    return None if v is None else round(float(v), 4)


def _calibrate(args) -> int:
    from naokit.vision.matrix.camera_matrix import save_camera_calibration
    from naokit.vision.matrix.shots import load_shot_set

    ss = load_shot_set(args.dir)
    method = args.method or ("lines" if ss.kind == "lines" else "chessboard")
    if method == "lines":
        return _calibrate_lines(args, ss)
    if ss.kind != "chessboard":
        raise InputError(f"{ss.source}: a {ss.kind} shot set has no chessboards; use --method lines")
    solvers = ("lsq", "ea", "cma") if args.solver == "all" else (args.solver,)
    params = None if args.params.strip() == "auto" else [p.strip() for p in args.params.split(",") if p.strip()]
    if args.plausible_px <= 0:
        raise InputError("--plausible-px must be positive")
    from naokit.vision.matrix.chessboard import calibrate_chessboard, robot_pose_mode

    res = calibrate_chessboard(ss, solvers, np.random.default_rng(args.seed), params, args.plausible_px, args.budget,
                               _warn, robot_pose_mode(ss, args.robot_pose))
    for note in res.notes:
        _warn(note)
    best = min(res.reports, key=lambda r: r.after.rms)
    cal_path = Path(args.calibration) if args.calibration else ss.folder / "camera_calibration.toml"
    save_camera_calibration(cal_path, best.offsets, res.names, {
        "solver": best.run.solver, "robot": ss.robot, "shot_set": str(ss.source),
        "rms_px_before": best.before.rms, "rms_px_after": best.after.rms,
        "shots_used": len(res.observations), "shots_flagged": [f["image"] for f in res.flagged]})
    out = Path(args.out) if args.out else ss.folder / "calibration"
    objs = [result_json(res, r) for r in res.reports]
    for o in objs:  # a set a standing robot recorded says how long it took
        o["robot_seconds"] = None if ss.robot_seconds is None else round(ss.robot_seconds, 2)
    from naokit.vision.matrix.chessboard import robot_pose_json

    full = {"solvers": objs, "fitted": list(res.names), "notes": res.notes, "flagged": res.flagged,
            "noise_px_per_coordinate": res.noise_px,
            "identifiability": res.identifiability.to_dict(),
            "robot_pose_correction": {r.run.solver: robot_pose_json(r.offsets) for r in res.reports},
            "per_shot": [{"image": o.shot.image, "camera": o.shot.camera,
                          **{f"{r.run.solver}_rms_px_before": _r(r.before.per_shot[k]) for r in res.reports},
                          **{f"{r.run.solver}_rms_px_after": _r(r.after.per_shot[k]) for r in res.reports}}
                         for k, o in enumerate(res.observations)],
            "runs": [{"solver": r.run.solver, "evaluations": r.run.evaluations, "seconds": r.run.seconds,
                      "stop_reason": r.run.stop_reason, "fitness_px_before": r.run.fitness_before,
                      "fitness_px_after": r.run.fitness_after} for r in res.reports],
            "calibration_file": str(cal_path)}
    atomic_write_json(out / "report.json", full)
    if not args.no_overlays:
        _write_overlays(res, ss, out, args.step_images)
    if args.json:
        emit(objs[0] if len(objs) == 1 else {"solvers": objs}, True)
    else:
        print(_text_report(res, cal_path, out))
    return 0


def _write_overlays(res, ss, out: Path, steps: bool) -> None:
    from naokit.vision.matrix.chessboard import draw_overlay, make_problem

    last = res.reports[-1] if len(res.reports) == 1 else min(res.reports, key=lambda r: r.after.rms)
    problem = make_problem(res.observations, last.run.names)
    before = problem.predict(problem.offsets(np.zeros(len(problem.names))))
    after = problem.predict(last.offsets)
    for k, o in enumerate(res.observations):
        img = cv2.imread(str(ss.image_path(o.shot)), cv2.IMREAD_COLOR)
        text = (f"{o.shot.image}: RMS {last.before.per_shot[k]:.2f} px before, "
                f"{last.after.per_shot[k]:.3f} px after ({last.run.solver})")
        ov = draw_overlay(img, o.detected, before[k], after[k], text)
        ok, png = cv2.imencode(".png", ov)
        atomic_write_bytes(out / f"overlay_{Path(o.shot.image).stem}.png", png.tobytes())
    if not steps:
        return
    o = res.observations[0]
    img = cv2.imread(str(ss.image_path(o.shot)), cv2.IMREAD_COLOR)
    for r in res.reports:
        imps = r.run.improvements
        if len(imps) > MAX_STEP_IMAGES:
            pick = np.unique(np.round(np.linspace(0, len(imps) - 1, MAX_STEP_IMAGES)).astype(int))
            imps = [imps[i] for i in pick]
        for j, imp in enumerate(imps):
            sub = make_problem([o], r.run.names)
            pred = sub.predict(sub.offsets(np.asarray(imp.x)))[0]
            text = f"{r.run.solver} step {j + 1}: evaluation {imp.evaluation}, fitness {imp.value:.3f} px"
            ov = draw_overlay(img, o.detected, before[0], pred, text)
            ok, png = cv2.imencode(".png", ov)
            atomic_write_bytes(out / "steps" / f"{r.run.solver}_step_{j + 1:03d}.png", png.tobytes())


def _text_report(res, cal_path: Path, out: Path) -> str:
    lines = []
    hdr = f"{'offset [deg]':<20}" + "".join(f"{r.run.solver:>10}" for r in res.reports)
    if res.true_offsets is not None:
        hdr += f"{'true':>10}"
    noise = res.noise_px or 0.0
    hdr += f"{'+-1 sigma':>11}"
    lines.append(hdr)
    for n in res.names:
        row = f"{n:<20}" + "".join(f"{math.degrees(r.offsets[n]):>10.3f}" for r in res.reports)
        if res.true_offsets is not None:
            row += f"{math.degrees(res.true_offsets[n]):>10.3f}"
        row += f"{res.identifiability.std_deg_per_px[n] * noise:>11.4f}"
        lines.append(row)
    lines.append(f"(+-1 sigma: linearised standard error at the estimated corner noise {noise:.3f} px per coordinate)")

    def fmt(v):
        return f"{v:>10.3f}" if v is not None else f"{'-':>10}"

    for label, get in (("RMS px before", lambda r: r.before.rms), ("RMS px after", lambda r: r.after.rms),
                       ("near px before", lambda r: r.before.near), ("near px after", lambda r: r.after.near),
                       ("far px before", lambda r: r.before.far), ("far px after", lambda r: r.after.far),
                       ("evaluations", lambda r: float(r.run.evaluations)), ("seconds", lambda r: r.run.seconds)):
        lines.append(f"{label:<20}" + "".join(fmt(get(r)) for r in res.reports))
    lines.append("")
    lines.append(f"{'shot':<24}{'camera':>8}" + "".join(f"{r.run.solver + ' after':>12}" for r in res.reports)
                 + f"{'before':>10}")
    for k, o in enumerate(res.observations):
        lines.append(f"{o.shot.image:<24}{o.shot.camera:>8}"
                     + "".join(f"{r.after.per_shot[k]:>12.3f}" for r in res.reports)
                     + f"{res.reports[0].before.per_shot[k]:>10.2f}")
    for s in res.skipped:
        lines.append(f"skipped {s['image']}: {s['reason']}")
    lines.append(f"\ncalibration written to {cal_path}; overlays and report.json in {out}/")
    return "\n".join(lines)


# ----------------------------------------------------------------------------- bench

def _bench(args) -> int:
    from naokit.vision.matrix.day import format_bench, run_benchmark

    solvers = tuple(args.solvers)
    if args.robots < 1:
        raise InputError("--robots must be at least 1")
    if args.noise_dn < 0 or args.blur_px < 0:
        raise InputError("--noise-dn and --blur-px must not be negative")
    bench = run_benchmark(args.robots, args.seed, solvers, keep=args.out, report5=args.report5,
                          noise_dn=args.noise_dn, blur_px=args.blur_px)
    emit(bench, args.json, format_bench(bench))
    return 0


# ----------------------------------------------------------------------------- field lines

def _shoot_lines(args) -> int:
    from naokit.vision.adapters.sim_shots import LineShootConfig, shoot_lines

    w, h = (int(v) for v in (args.resolution or "640x480").split("x"))
    cfg = LineShootConfig(field=args.field, sweep=args.sweep, width=w, height=h, noise_dn=args.noise_dn,
                          blur_px=args.blur_px)
    ss, truth = shoot_lines(args.out, args.seed, cfg)
    result = {"out": str(Path(args.out)), "kind": "lines", "field": ss.field_name, "sweep": ss.sweep,
              "shots": len(ss.shots), "robot_seconds": round(ss.robot_seconds, 2),
              "robot_pose": {"x_m": ss.robot_pose[0], "y_m": ss.robot_pose[1], "yaw_deg": math.degrees(ss.robot_pose[2])},
              "true_offsets_deg": {k: round(math.degrees(v), 4) for k, v in truth.items()},
              "ground_truth": str(Path(args.out) / "ground_truth.json")}
    text = (f"{len(ss.shots)} field-line images ({ss.sweep} sweep, {ss.robot_seconds:.1f} s robot time) rendered by "
            f"MuJoCo into {args.out}/ on {ss.field_name}\n"
            + "true offsets [deg]: " + ", ".join(f"{k} {math.degrees(v):+.2f}" for k, v in truth.items()))
    emit(result, args.json, text)
    return 0


def lines_result_json(ss, res, truth: dict | None) -> dict:
    """The issue's machine-readable object for a field-line calibration."""
    names = res.names
    return {
        "method": "lines",
        "params": list(names),
        "offsets_deg": {n: round(math.degrees(res.offsets[n]), 5) for n in names},
        "true_offsets_deg": None if truth is None else {n: round(math.degrees(truth[n]), 5) for n in names},
        "rms_px_before": _r(res.rms_px_before), "rms_px_after": _r(res.rms_px_after),
        "near_px_before": _r(res.near_px_before), "near_px_after": _r(res.near_px_after),
        "far_px_before": _r(res.far_px_before), "far_px_after": _r(res.far_px_after),
        "robot_seconds": None if ss.robot_seconds is None else round(ss.robot_seconds, 2),
        "observability": res.observability.to_dict(), "condition": round(res.observability.condition, 2),
        "pose_correction": {"x_m": round(res.pose_correction[0], 4), "y_m": round(res.pose_correction[1], 4),
                            "yaw_deg": round(math.degrees(res.pose_correction[2]), 4),
                            "height_m": round(res.height_error, 5),
                            "yaw_drift_deg_per_s": None if res.yaw_drift is None else round(math.degrees(res.yaw_drift), 5)},
        "points_used": res.points_used, "shots_used": res.shots_used,
        "shots_without_lines": res.shots_without_lines,
        "readings": res.readings,
        "reading_rms_deg": None if res.reading_rms_deg is None else {k: round(v, 4) for k, v in res.reading_rms_deg.items()},
        "pan_yaw_correlation": {k: round(v, 4) for k, v in res.pan_yaw_correlation.items()},
    }


def _calibrate_lines(args, ss) -> int:
    from naokit.vision.matrix.camera_matrix import save_camera_calibration
    from naokit.vision.matrix.lines import (
        DEFAULT_PARAM_SET,
        calibrate_lines,
        equivalent_line_truth,
        line_truth,
    )

    if ss.kind != "lines":
        raise InputError(f"{ss.source}: a {ss.kind} shot set has no field-line information (field, robot_pose); "
                         "use --method chessboard")
    params = DEFAULT_PARAM_SET if args.params.strip() == "auto" else args.params
    res = calibrate_lines(ss, params, readings=args.readings)  # raises InputError before anything is written
    truth = None
    gt = ss.read_ground_truth()
    if gt is not None:
        t = line_truth(gt)
        truth = equivalent_line_truth(t["offsets"], res.names, t["torso_attitude"], t["imu_tilt_error"])
    obj = lines_result_json(ss, res, truth)
    cal_path = Path(args.calibration) if args.calibration else ss.folder / "camera_calibration.toml"
    save_camera_calibration(cal_path, res.offsets, res.names, {
        "solver": "lines-lsq", "robot": ss.robot, "shot_set": str(ss.source),
        "rms_px_before": res.rms_px_before, "rms_px_after": res.rms_px_after, "shots_used": res.shots_used})
    out = Path(args.out) if args.out else ss.folder / "calibration"
    atomic_write_json(out / "report.json", {**obj, "calibration_file": str(cal_path)})
    if args.json:
        emit(obj, True)
        return 0
    lines = [f"field-line calibration ({', '.join(res.names)}) on {ss.field_name}: {res.points_used} line points "
             f"in {res.shots_used} images, {ss.robot_seconds or 0:.1f} s robot time",
             f"RMS {res.rms_px_before:.2f} px before -> {res.rms_px_after:.3f} px after "
             f"(near {_fmt(res.near_px_before)} -> {_fmt(res.near_px_after)}, far {_fmt(res.far_px_before)} -> "
             f"{_fmt(res.far_px_after)})"]
    ob = res.observability
    for n in res.names:
        t = "" if truth is None else f"   true {math.degrees(truth[n]):+7.3f}"
        partner, corr = ob.correlated_with[n]
        lines.append(f"  {n:<18} {math.degrees(res.offsets[n]):+7.3f} deg   std {ob.std_deg[n]:.3f}   "
                     f"corr {corr:+.2f} with {partner}{t}")
    lines.append(f"observability: std at the measured point noise ({ob.noise_px:.2f} px; a lower bound), "
                 f"condition {ob.condition:.1f} (unit-norm columns)")
    lines.append(f"calibration -> {cal_path}, report -> {out / 'report.json'}")
    print("\n".join(lines))
    return 0


def _fmt(v) -> str:
    return "-" if v is None else f"{v:.2f}"
