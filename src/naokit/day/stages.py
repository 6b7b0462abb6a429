"""The five stages of the calibration day (report chapters 3 and 4, in the order a team works):

    camera-settings -> camera-matrix -> legs -> walk-check -> export

| stage           | requires                                   | provides          |
| --------------- | ------------------------------------------ | ----------------- |
| camera-settings | -                                          | CameraSettings    |
| camera-matrix   | CameraSettings                             | CameraCalibration |
| legs            | -                                          | JointCalibration  |
| walk-check      | JointCalibration                           | WalkReport        |
| export          | CameraSettings, CameraCalibration, JointCalibration | Exports  |

Each stage uses naokit's best method by default (the report's variants stay available in the
area commands): camera settings by the low-budget tuner (100 evaluations, f1 in YUV), the camera
matrix from field lines (head sweep at the calibration pose, images taken with the tuned
settings: `naokit camera calibrate SHOTS --method lines`), the legs by
the current method in the torso fixture warm-started from the sensor method, the walk check by
straight walks across the field before and after applying the given leg calibration.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from naokit.day.artefacts import (
    CameraCalibration,
    CameraSettings,
    Exports,
    JointCalibration,
    WalkReport,
)
from naokit.day.pipeline import Stage, StageOutput

# camera settings: the low-budget tuner (see `naokit camera tune`, benchmarks/camera_lowbudget.py)
TUNER, TUNER_FITNESS, TUNER_SPACE, TUNER_STEPS = "cobyqa", "f1", "yuv", 100
# legs: the variant benchmarks/legs_bench.py found best (README / docs/legs.md)
LEGS_METHOD, LEGS_FIXTURE, LEGS_INIT = "currents", "torso", "sensors"
# walk check: the report's straight walk across the field (4.3.6); on the simulator enough runs
# per case to see the run-to-run spread, on a real robot 3 (each is carried back to the start)
WALK_RUNS, WALK_RUNS_REAL, WALK_DISTANCE_MM, WALK_SPEED_MM_S = 8, 3, 1500.0, 150.0
# legs: the second posture (bent knees, naokit.sim.bent_template) on the simulator
LEGS_SECOND_KNEE_DEG = 60.0
# what a real robot's day cannot see (only the straight template exists there)
UNOBSERVED_REAL = ("each leg's knee-bend pattern (hip pitch -a, knee +2a, ankle pitch -a), invisible to the "
                   "straight template; the bent-knee second posture exists only in the simulator")


@dataclass
class DayContext:
    robot: Any  # SimDayRobot | LolaDayRobot
    root: Path
    progress: Any = None

    def say(self, msg: str) -> None:
        if self.progress:
            self.progress(msg)

    def folder(self, name: str) -> Path:
        p = self.root / name
        p.mkdir(parents=True, exist_ok=True)
        return p

    @property
    def sim(self) -> bool:
        return getattr(self.robot, "kind", "") == "sim"


# ---------------------------------------------------------------------------- camera-settings
def camera_settings(ctx: DayContext, inputs) -> StageOutput:
    from naokit.fileio import atomic_write_json
    from naokit.vision.settings.cli import plot_tune
    from naokit.vision.settings.tuner import TuneConfig, tune, tuned_space

    d = ctx.folder("camera-settings")
    cam = ctx.robot.camera()
    regions = ctx.robot.regions()
    regions.save(d / "camera_regions.json")
    start = cam.settings()
    ctx.say(f"   tuning {TUNER} ({TUNER_STEPS} evaluations, {TUNER_FITNESS} in {TUNER_SPACE.upper()}) ...")
    res = tune(cam, regions, TuneConfig(TUNER, TUNER_FITNESS, TUNER_SPACE, TUNER_STEPS),
               np.random.default_rng([ctx.robot.seed or 0, 14, 10]))
    plot_tune(res, d / "tune.png")
    settings = {**cam.settings(), **res.best_settings}
    record = {"algorithm": res.algorithm, "evaluations": res.evaluations, "fitness_history": res.fitness_history,
              "best_history": res.best_history, "start_settings": start, "best_settings": res.best_settings}
    numbers = {"algorithm": res.algorithm, "evaluations": res.evaluations, "fitness": TUNER_FITNESS,
               "space": TUNER_SPACE, "best_fitness": res.best_fitness, "camera_minutes": res.camera_seconds / 60.0,
               "settings": settings, "plot": "camera-settings/tune.png"}
    summary = f"{res.algorithm} {res.evaluations} evaluations: best {TUNER_FITNESS} {res.best_fitness:.1f}"
    if ctx.sim:  # the reference optimum by a global search needs the simulated camera
        from naokit.vision.adapters.sim_quality import QualityEvaluator, reference_optimum

        ev = QualityEvaluator(ctx.robot.camera(1), regions, TUNER_FITNESS, TUNER_SPACE)
        ctx.say("   reference optimum by global search (simulator only) ...")
        ref = reference_optimum(ev, tuned_space(cam.controls()), np.random.default_rng([ctx.robot.seed, 14, 11]),
                                maxiter=40)
        quality, q_start = ev.settings_value(res.best_settings), ev.settings_value(start)
        ref_value = max(ref.value, quality)  # a tuner may beat the global search: take the better
        record.update(reference_settings=ref.settings, reference_optimum=ref_value)
        frac = quality / ref_value
        numbers.update(quality=quality, quality_before=q_start, reference_optimum=ref_value, fraction_of_optimum=frac,
                       fraction_before=q_start / ref_value)
        summary = (f"{res.algorithm} {res.evaluations} evaluations: {frac:.1%} of the reference optimum "
                   f"(start {q_start / ref_value:.1%})")
    atomic_write_json(d / "tune.json", record)
    summary += f", {res.camera_seconds / 60:.1f} robot-minutes"
    return StageOutput([CameraSettings(settings, res.algorithm, TUNER_FITNESS, TUNER_SPACE, ctx.robot.kind)],
                       summary, numbers)


# ---------------------------------------------------------------------------- camera-matrix
def camera_matrix(ctx: DayContext, inputs) -> StageOutput:
    """Field lines with the tuned camera settings (`naokit.day.camera_stage`)."""
    from naokit.day.camera_stage import camera_matrix as run

    return run(ctx, inputs)


# ---------------------------------------------------------------------------- legs
def _legs_real(ctx: DayContext) -> StageOutput:
    """A real robot (LoLA) standing in the template: the same procedures on the Robot port -
    sensor method as the warm start, then the current method; resumable through its state file."""
    from naokit.calibrate.config import load_config
    from naokit.calibrate.procedures import (
        CalibrationState,
        Template,
        current_method,
        sensor_method,
    )
    from naokit.calibrate.run import template_posture
    from naokit.robot.calibration import JointCalibration as JC
    from naokit.robot.port import JOINT_INDEX, JOINT_NAMES

    d = ctx.folder("legs")
    ctx.say("   the robot must stand in the calibration template (feet strapped, torso clamped) ...")
    state = d / "state.json"
    resume = CalibrationState.load(state) if state.exists() else None
    if resume is not None and resume.finished:
        resume = None
    with ctx.robot.connect("hold") as port:
        tpl = Template(port, template_posture().angles, load_config())
        initial = sensor_method(tpl) if resume is None else None
        res = current_method(tpl, state=resume, initial=initial, state_file=state)
    off = np.zeros(len(JOINT_NAMES))
    for j, v in res.offsets.items():
        off[JOINT_INDEX[j]] = v
    numbers = {"method": LEGS_METHOD, "init": LEGS_INIT, "estimated_deg": {j: math.degrees(v) for j, v in res.offsets.items()},
               "evaluations": res.evaluations, "sim_seconds": res.sim_seconds, "unobserved": UNOBSERVED_REAL}
    return StageOutput([JointCalibration(JC(off), comment="naokit day: legs currents (real robot)")],
                       f"{LEGS_METHOD} method on the robot: {res.evaluations} measurements; NOT observed: "
                       f"{UNOBSERVED_REAL}", numbers)


def legs(ctx: DayContext, inputs) -> StageOutput:
    if not ctx.sim:
        return _legs_real(ctx)
    from naokit.calibrate.procedures import LEG_MOTORS, rms_error
    from naokit.calibrate.run import calibrate_sim, calibration_of, plot_sweeps
    from naokit.fileio import atomic_write_json

    d = ctx.folder("legs")
    faults = ctx.robot.template_faults()
    last = {"joint": None}

    def progress(p) -> None:
        if p.joint != last["joint"]:
            last["joint"] = p.joint
            ctx.say(f"   round {p.round + 1} {p.joint:<13} range +-{math.degrees(p.range):.2f} deg, "
                    f"sim {p.sim_time:.0f} s")

    ctx.say(f"   {LEGS_METHOD} method, {LEGS_FIXTURE} fixture, warm start from the {LEGS_INIT} method, then the "
            f"knee-bend patterns from the soles' loads in the template with the knees bent {LEGS_SECOND_KNEE_DEG:.0f} deg ...")
    res = calibrate_sim(LEGS_METHOD, faults, seed=ctx.robot.seed, fixture=LEGS_FIXTURE, init=LEGS_INIT,
                        state_file=d / "state.json", resume=True, progress=progress,
                        second_knee=math.radians(LEGS_SECOND_KNEE_DEG))
    plot_sweeps(res.sweeps, d / "currents.png")
    atomic_write_json(d / "sweeps.json", [s.__dict__ for s in res.sweeps])
    factory_all = math.degrees(rms_error(dict.fromkeys(LEG_MOTORS, 0.0), res.true, LEG_MOTORS))
    # The straight template cannot see each leg's knee-bend pattern (hip -a, knee +2a, ankle -a:
    # a first-order free motion of the straight closed chain, `naokit legs observability`); the
    # second posture (knees bent) strains it. Report how much error remains along it.
    err = {j: math.degrees(res.estimated[j] - res.true[j]) for j in LEG_MOTORS}
    knee_bend = {}
    for side in "LR":
        u = {f"{side}HipPitch": -1.0, f"{side}KneePitch": 2.0, f"{side}AnklePitch": -1.0}
        knee_bend[side] = sum(err[j] * w for j, w in u.items()) / math.sqrt(6.0)
    rest = sum(v * v for v in err.values()) - sum(v * v for v in knee_bend.values())
    rms_rest = math.sqrt(max(rest, 0.0) / len(LEG_MOTORS))
    numbers = {"method": LEGS_METHOD, "fixture": LEGS_FIXTURE, "init": LEGS_INIT,
               "second_posture_knee_deg": LEGS_SECOND_KNEE_DEG, "second_posture_clamp": "soft",
               "second_posture": res.second,
               "knee_bend_common_error_deg": (knee_bend["L"] + knee_bend["R"]) / math.sqrt(2.0),
               "knee_bend_opposite_error_deg": (knee_bend["L"] - knee_bend["R"]) / math.sqrt(2.0),
               "rms_all_deg": res.rms_all_deg, "factory_rms_all_deg": factory_all,
               "max_error_deg": max(abs(v) for v in err.values()),
               "estimated_deg": {j: math.degrees(v) for j, v in res.estimated.items()},
               "true_deg": {j: math.degrees(v) for j, v in res.true.items()},
               "knee_bend_error_deg": knee_bend, "rms_all_without_knee_bend_deg": rms_rest,
               "sim_seconds": res.sim_seconds, "evaluations": res.evaluations, "resumed": res.resumed,
               "notes": res.notes, "plot": "legs/currents.png"}
    summary = (f"RMS offset error over all 11 joints {res.rms_all_deg:.2f} deg (factory {factory_all:.2f} deg), "
               f"worst {numbers['max_error_deg']:.2f} deg; error along the knee-bend pattern "
               f"L {knee_bend['L']:+.2f}, R {knee_bend['R']:+.2f} deg" + "".join(f"; {n}" for n in res.notes))
    for n in res.notes:
        ctx.say(f"   {n}")
    cal = JointCalibration(calibration_of(res), comment=f"naokit day: legs {LEGS_METHOD} / {LEGS_FIXTURE}")
    return StageOutput([cal], summary, numbers)


# ---------------------------------------------------------------------------- walk-check
def _spread(values: list[float]) -> dict[str, float]:
    a = np.abs(np.asarray(values, dtype=float))
    if a.size == 0:
        return {}
    return {"mean": float(a.mean()), "std": float(a.std(ddof=1)) if a.size > 1 else 0.0,
            "min": float(a.min()), "max": float(a.max()), "median": float(np.median(a))}


def walk_check(ctx: DayContext, inputs) -> StageOutput:
    cal = inputs[JointCalibration].calibration
    d = ctx.folder("walk-check")
    runs_per_case = WALK_RUNS if ctx.sim else WALK_RUNS_REAL
    cases = {}
    for name, c in (("before", None), ("after", cal)):
        ctx.say(f"   {runs_per_case} straight walks of {WALK_DISTANCE_MM / 1000:.1f} m at {WALK_SPEED_MM_S:.0f} mm/s, "
                f"{'without' if c is None else 'with the given'} leg calibration ...")
        if ctx.sim:
            r = ctx.robot.walk(c, runs_per_case, WALK_DISTANCE_MM, WALK_SPEED_MM_S, d)
            runs = []
            for run in r.runs:
                j = run.to_json()
                j["path_mm"] = run.path_mm
                runs.append(j)
            cases[name] = {"mean_abs_deviation_deg_per_mm": r.mean_abs_deviation_deg_per_mm, "falls": r.falls,
                           "odometry": r.odometry, "runs": runs}
        else:  # end points measured by a person (or the simulator behind serve-lola with --sim-truth)
            runs = ctx.robot.walk(c, runs_per_case, WALK_DISTANCE_MM, WALK_SPEED_MM_S, name, ctx.say)
            ok = [abs(r["deviation_deg_per_mm"]) for r in runs if not r["fell"]]
            cases[name] = {"mean_abs_deviation_deg_per_mm": float(np.mean(ok)) if ok else math.nan,
                           "falls": sum(1 for r in runs if r["fell"]), "runs": runs}
        cases[name]["spread_deg_per_mm"] = _spread([r["deviation_deg_per_mm"] for r in cases[name]["runs"]
                                                    if not r["fell"]])
    before, after = (cases[k]["mean_abs_deviation_deg_per_mm"] for k in ("before", "after"))
    report = {"speed_mm_s": WALK_SPEED_MM_S, "distance_mm": WALK_DISTANCE_MM, "runs_per_case": runs_per_case,
              "cases": cases}
    sb, sa = cases["before"]["spread_deg_per_mm"], cases["after"]["spread_deg_per_mm"]
    numbers = {"deviation_before_deg_per_mm": before, "deviation_after_deg_per_mm": after,
               "deviation_before_std_deg_per_mm": sb.get("std"), "deviation_after_std_deg_per_mm": sa.get("std"),
               "deviation_after_max_deg_per_mm": sa.get("max"),
               "falls_before": cases["before"]["falls"], "falls_after": cases["after"]["falls"],
               "runs_per_case": runs_per_case, "distance_mm": WALK_DISTANCE_MM, "speed_mm_s": WALK_SPEED_MM_S}
    summary = (f"straight-walk deviation {before:.4f} -> {after:.4f} deg/mm mean |dev| over {runs_per_case} runs "
               f"(after: std {sa.get('std', math.nan):.4f}, worst {sa.get('max', math.nan):.4f}; "
               f"falls {cases['before']['falls']} -> {cases['after']['falls']})")
    return StageOutput([WalkReport(report)], summary, numbers)


# ---------------------------------------------------------------------------- export
def export(ctx: DayContext, inputs) -> StageOutput:
    from naokit.export import write_exports

    files = write_exports(ctx.root, inputs[CameraSettings], inputs[CameraCalibration], inputs[JointCalibration],
                          robot_name=_robot_name(ctx))
    files = {"naokit": [CameraSettings.FILE, CameraCalibration.FILE, JointCalibration.FILE], **files}
    n = sum(len(v) for v in files.values())
    return StageOutput([Exports(files)], f"{n} files: " + ", ".join(f"{k} {len(v)}" for k, v in files.items()),
                       {"exports": files})


def _robot_name(ctx: DayContext) -> str:
    return f"sim{ctx.robot.seed}" if ctx.sim else "nao"


STAGES: tuple[Stage, ...] = (
    Stage("camera-settings", "tune the camera settings for the venue's light (report 3.1)",
          (), (CameraSettings,), camera_settings),
    Stage("camera-matrix", "calibrate the camera matrix from field lines (report 3.2)",
          (CameraSettings,), (CameraCalibration,), camera_matrix),
    Stage("legs", "calibrate the leg joint offsets in the template (report 4.3)",
          (), (JointCalibration,), legs),
    Stage("walk-check", "straight walks before and after the leg calibration (report 4.3.6)",
          (JointCalibration,), (WalkReport,), walk_check),
    Stage("export", "write the calibration for team frameworks (B-Human, HULKs)",
          (CameraSettings, CameraCalibration, JointCalibration), (Exports,), export),
)
