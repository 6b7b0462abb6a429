"""Leg calibration of a simulated NAO with injected (known) encoder offsets, end to end:
fixture -> procedure -> optional gyro step -> calibration file, with the error against the
ground truth. `calibrate_sim` is what `naokit legs calibrate --sim` runs.

Fixtures: `feet` is the report's template (soles strapped at the standStraight geometry, torso
free); `torso` additionally clamps the torso at its standStraight pose (an option the report
did not have; it makes every offset strain the chain, see `naokit.calibrate.observability`).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from naokit.calibrate.config import CalibrationConfig, load_config
from naokit.calibrate.procedures import (
    LEG_MOTORS,
    CalibrationState,
    NotInTemplate,
    ProgressFn,
    Sweep,
    Template,
    current_method,
    gyro_calibration,
    knee_bend_patterns,
    pattern_method,
    rms_error,
    sensor_method,
    with_mirror,
)
from naokit.errors import InputError
from naokit.robot.port import JOINT_INDEX

METHODS = ("sensors", "currents", "summed", "matched")
FIXTURES = {"feet": "template", "torso": "template_torso"}
# The second posture (`second_knee`): the torso-clamped template with the knees bent
# (`naokit.sim.bent_template`), where each leg's knee-bend pattern strains the chain. By default
# the current method sweeps the two knee-bend patterns themselves there (`pattern_method`,
# currents matched to a calibrated robot's in the same template, starting from the first
# posture's result); `SECOND_MODE` "matched"/"sequential" revisit the pitch joints one by one.
SECOND_KNEE_DEG = 60.0
SECOND_ORDER = ["LHipPitch", "RHipPitch", "LKneePitch", "RKneePitch", "LAnklePitch", "RAnklePitch"]
SECOND_RANGE_DEG = 1.0
# "loads" (default): where the soles unload along the legs' opposite and common knee-bend patterns,
# against calibrated reference robots in the same template (`naokit.calibrate.loads`, FSR);
# "pattern": the two patterns swept with matched currents (`pattern_method`); "matched" /
# "sequential": the pitch joints one at a time (SECOND_ORDER)
SECOND_MODES = ("loads", "pattern", "matched", "sequential")
SECOND_MODE = "loads"
# the loads method compares with calibrated robots of these seeds (their edges averaged: each
# varies like a real robot - battery, motor temperatures, FSR gains)
LOAD_REFERENCE_SEEDS = (1000, 1001, 1002)
SECOND_PATTERN_RANGE_DEG = 3.0  # the pattern method: the straight template left this direction unobserved
SECOND_PATTERN_AVERAGE_S = 0.5


@dataclass
class SimCalibration:
    method: str
    fixture: str
    gyro: bool
    estimated: dict[str, float]  # [rad]
    true: dict[str, float]  # [rad] the ideal calibration = the injected encoder offsets
    rms_error_deg: float  # over the observable joints
    rms_all_deg: float
    observable_joints: list[str]
    sim_seconds: float
    wall_seconds: float
    evaluations: int
    sweeps: list[Sweep] = field(default_factory=list)
    resumed: bool = False
    notes: list[str] = field(default_factory=list)  # e.g. a second posture that was skipped, and why
    second: dict = field(default_factory=dict)  # the second posture's measurements (the loads method's edges)

    def to_json(self) -> dict:
        return {
            "method": self.method, "fixture": self.fixture, "gyro": self.gyro,
            "estimated_deg": {j: round(math.degrees(v), 4) for j, v in self.estimated.items()},
            "true_deg": {j: round(math.degrees(v), 4) for j, v in self.true.items()},
            "rms_error_deg": self.rms_error_deg, "rms_all_deg": self.rms_all_deg,
            "observable_joints": self.observable_joints,
            "sim_seconds": round(self.sim_seconds, 2), "wall_seconds": round(self.wall_seconds, 2),
            "evaluations": self.evaluations, "resumed": self.resumed, "notes": self.notes, "second": self.second,
        }


def make_template_robot(faults, seed: int, fixture: str = "feet", **kw):
    from naokit.sim import SimRobot

    if fixture not in FIXTURES:
        raise InputError(f"--fixture: expected one of {', '.join(FIXTURES)}, got {fixture!r}")
    return SimRobot(faults=faults, seed=seed, fixture=FIXTURES[fixture], **kw)


def model_prediction():
    """The realism of the robot model's predictions (expected currents): the nominal model
    (`ideal`) - a digital twin knows no robot's battery charge, gear play or motor temperatures,
    whatever the realism of the robot being calibrated."""
    from naokit.sim.realism import Realism

    return Realism()


def template_posture():
    from naokit.robot.postures import posture

    return posture("standLC")


def expected_currents(fixture: str, config: CalibrationConfig, seed: int = 1000) -> np.ndarray:
    """Currents (26,) [A] a perfectly calibrated robot draws in `fixture` at the template
    posture: the robot model's prediction (the simulator with zero offsets), averaged over 2 s.
    On a real robot this is the same model prediction - the digital twin's expectation."""
    from naokit.sim import Faults

    ref = Template(make_template_robot(Faults.none(), seed, fixture), template_posture().angles, config)
    ref.apply({})
    ref.hold(1.0)
    return ref.mean_currents(2.0)


def true_calibration(faults) -> dict[str, float]:
    """The perfect calibration of a simulated robot: its encoder offsets."""
    return {j: float(faults.encoder_offsets[JOINT_INDEX[j]]) for j in LEG_MOTORS}


# Which joints each fixture lets the current method observe (measured once with
# `naokit legs observability`; see naokit.calibrate.observability). Recomputed on request.
def observable_joints(fixture: str, seed: int = 0) -> list[str]:
    from naokit.calibrate.observability import analyse, torque_jacobian
    from naokit.sim import Faults

    robot = make_template_robot(Faults.none(), seed, fixture)
    p = template_posture()
    return analyse(torque_jacobian(robot, p.angles, p.stiffness)).observable_joints


def calibrate_sim(method: str, faults, seed: int = 0, fixture: str = "torso", gyro: bool = False,
                  config: CalibrationConfig | None = None, state_file: Path | None = None,
                  resume: bool = False, progress: ProgressFn | None = None,
                  observable: list[str] | None = None, init: str = "zero", robot=None,
                  second_knee: float | None = None) -> SimCalibration:
    """`robot`: drive this `Robot` port instead of a new simulated one (e.g. a LoLA robot,
    `naokit.robot.lola_tasks`); `faults` None = the true offsets are unknown (NaN errors).
    `second_knee` [rad]: after the template, the current method again on the pitch joints in the
    bent-knee template (`SECOND_MODE`, see above; `second_knee` 0 = the same sweeps in the straight
    template, the equal-information control); its state file is `state_file` with the suffix
    `.second.json`. The fixture must be `torso`."""
    if method not in METHODS:
        raise InputError(f"--method: expected one of {', '.join(METHODS)}, got {method!r}")
    cfg = config or load_config()
    t0 = time.perf_counter()
    robot = robot if robot is not None else make_template_robot(faults, seed, fixture)
    p = template_posture()
    tpl = Template(robot, p.angles, cfg)
    sweeps: list[Sweep] = []
    resumed = False
    if method == "sensors":
        est = sensor_method(tpl)
        est["RHipYawPitch"] = est["LHipYawPitch"]
        evals = 1
    else:
        state = None
        if resume and state_file is not None and Path(state_file).exists():
            state = CalibrationState.load(Path(state_file))
            second_started = second_knee is not None and Path(state_file).with_suffix(".second.json").exists()
            if state.finished and not second_started:
                state = None  # a finished run is not resumed: start anew
        mode = {"currents": "sequential", "summed": "summed", "matched": "matched"}[method]
        expected = expected_currents(fixture, cfg) if method == "matched" else None
        if init not in ("zero", "sensors"):
            raise InputError(f"--init: expected zero or sensors, got {init!r}")
        if state is not None and state.finished:  # the first posture is done; resume in the second
            est, sweeps, evals, resumed = with_mirror(state.offsets), list(state.sweeps), 0, True
        else:
            initial = sensor_method(tpl) if init == "sensors" and state is None else None
            res = current_method(tpl, mode=mode, state=state, state_file=state_file, progress=progress,
                                 expected_currents=expected, initial=initial)
            est, sweeps, evals, resumed = res.offsets, res.sweeps, res.evaluations, res.resumed
    sim_s = robot.time()
    notes: list[str] = []
    second: dict = {}
    if second_knee is not None and method != "sensors":
        if fixture != "torso":
            raise InputError("the second posture (bent knees) is a torso-clamped template: use --fixture torso")
        try:
            res2 = second_posture(faults, seed, est, cfg, second_knee, state_file, resume, progress)
        except NotInTemplate as exc:  # refused before its first sweep: the template result stands
            notes.append(f"second posture (knees bent) skipped: {exc}; the knee-bend patterns stay as the "
                         "straight template left them")
        else:
            est, sweeps, evals = res2.offsets, sweeps + res2.sweeps, evals + res2.evaluations
            sim_s += res2.sim_seconds
            second = {"mode": res2.method, **res2.details}
    if gyro:
        est = gyro_calibration(tpl, est)
    truth = true_calibration(faults) if faults is not None else {}
    obs = observable if observable is not None else observable_joints(fixture)
    return SimCalibration(
        method, fixture, gyro, {j: est[j] for j in LEG_MOTORS}, truth,
        math.degrees(rms_error(est, truth, obs)) if obs and truth else math.nan,
        math.degrees(rms_error(est, truth, LEG_MOTORS)) if truth else math.nan, obs, sim_s, time.perf_counter() - t0, evals, sweeps, resumed,
        notes, second)


def second_posture(faults, seed: int, start: dict[str, float], config: CalibrationConfig, knee: float,
                   state_file: Path | None = None, resume: bool = False, progress: ProgressFn | None = None,
                   clamp: str = "soft", reference: str = "robot", realism=None, mode: str | None = None):
    """The current method on `SECOND_ORDER` in the bent-knee template, from `start`.

    `clamp`: "soft" (default) = MuJoCo's default weld softness (the clamped chain yields along the
    two legs' common knee-bend pattern), "rigid" = the clamps as stiff as a metal template
    (`naokit.sim.bent_template.CLAMP_SOLIMP`). `reference`: the expected currents from a reference
    robot as varied as the calibrated one ("robot", default) or from the nominal robot model
    ("model"). rigid + model fixed the tuning robot (seed 24) but failed on fresh robots 25-28
    (benchmarks/legs_fresh.py: unloaded soles stopped the sweep, larger errors), so the defaults
    stay. `realism`: the calibrated robot's (default: the running command's)."""
    from dataclasses import replace

    from naokit.sim import Faults
    from naokit.sim.bent_template import CLAMP_SOLIMP, bent_posture, bent_template_robot

    if clamp not in ("rigid", "soft") or reference not in ("model", "robot"):
        raise InputError(f"second posture: clamp rigid|soft and reference model|robot, got {clamp!r}, {reference!r}")
    mode = SECOND_MODE if mode is None else mode
    if mode not in SECOND_MODES:
        raise InputError(f"second posture: mode {' | '.join(SECOND_MODES)}, got {mode!r}")
    solimp = CLAMP_SOLIMP if clamp == "rigid" else None

    if mode == "loads":
        return _second_loads(faults, seed, start, config, knee, solimp, reference, realism)
    if mode == "pattern":  # the strain along the pattern is small: longer current averages
        cfg = replace(config, range=math.radians(SECOND_PATTERN_RANGE_DEG), average_s=SECOND_PATTERN_AVERAGE_S)
    else:
        cfg = replace(config, order=list(SECOND_ORDER), range=math.radians(SECOND_RANGE_DEG))
    if knee == 0.0:  # the equal-information control: the same sweeps in the straight template
        def make(f, s, **kw):
            return make_template_robot(f, s, "torso", **kw)
        posture = template_posture().angles
    else:
        def make(f, s, **kw):
            return bent_template_robot(f, s, knee, solimp=solimp, **kw)
        posture = bent_posture(knee).angles
    tpl = Template(make(faults, seed, **({} if realism is None else {"realism": realism})), posture, cfg)
    sf = None if state_file is None else Path(state_file).with_suffix(".second.json")
    state = None
    if resume and sf is not None and sf.exists():
        state = CalibrationState.load(sf)
        state = None if state.finished else state
    # matched: with the knees bent the legs' own weight loads the knees and hips, so the least
    # current is not at the true offset; the currents are matched to those of a calibrated
    # robot in the same template (the model's expectation, as `expected_currents`)
    ref = Template(make(Faults.none(), 1000, **({"realism": model_prediction()} if reference == "model" else {})),
                   posture, cfg)
    ref.apply({})
    ref.hold(1.0)
    expected = ref.mean_currents(2.0)
    if mode == "pattern":
        return pattern_method(tpl, start, knee_bend_patterns(), "matched", expected, progress)
    return current_method(tpl, mode=mode, state=state, state_file=sf, progress=progress,
                          expected_currents=expected if mode == "matched" else None,
                          initial={j: start[j] for j in LEG_MOTORS} if state is None else None)


def _second_loads(faults, seed: int, start: dict[str, float], config: CalibrationConfig, knee: float, solimp,
                  reference: str, realism):
    """The loads method (`naokit.calibrate.loads`) in the bent template: the robot's sole-unloading
    edges from `start`, against the mean edges of calibrated reference robots (LOAD_REFERENCE_SEEDS;
    `reference` "model": one nominal robot model instead). Short (about 60 robot-seconds): no state file."""
    from naokit.calibrate.loads import LoadEdges, corrected, load_edges
    from naokit.calibrate.procedures import CalibrationResult
    from naokit.sim import Faults
    from naokit.sim.bent_template import bent_posture, bent_template_robot

    posture = bent_posture(knee).angles
    robot = bent_template_robot(faults, seed, knee, solimp=solimp, **({} if realism is None else {"realism": realism}))
    tpl = Template(robot, posture, config)
    t0 = robot.time()
    mine = load_edges(tpl, start)  # first: a robot that cannot be loaded is refused before the references run
    refs = []
    for s in (LOAD_REFERENCE_SEEDS if reference == "robot" else (1000,)):
        kw = {"realism": model_prediction()} if reference == "model" else ({} if realism is None else {"realism": realism})
        refs.append(load_edges(Template(bent_template_robot(Faults.none(), s, knee, solimp=solimp, **kw), posture,
                                        config), {}))
    ref = LoadEdges({}, opposite=(float(np.mean([r.opposite[0] for r in refs])),
                                  float(np.mean([r.opposite[1] for r in refs]))),
                    common=float(np.mean([r.common for r in refs])))
    out = corrected(start, mine, ref)
    res = CalibrationResult("loads", out, [], robot.time() - t0, mine.evaluations)
    res.details = {"robot": mine.to_json(), "reference": ref.to_json(), "reference_seeds": len(refs),
                   "opposite_correction_deg": math.degrees(mine.middle - ref.middle),
                   "common_correction_deg": math.degrees(mine.common - ref.common)}
    return res


def calibration_of(result: SimCalibration):
    """The result as a `JointCalibration` (RHipYawPitch mirrors LHipYawPitch)."""
    from naokit.robot.calibration import JointCalibration
    from naokit.robot.port import JOINT_NAMES

    off = np.zeros(len(JOINT_NAMES))
    for j, v in result.estimated.items():
        off[JOINT_INDEX[j]] = v
    off[JOINT_INDEX["RHipYawPitch"]] = off[JOINT_INDEX["LHipYawPitch"]]
    return JointCalibration(off)


def plot_sweeps(sweeps: list[Sweep], path: Path) -> None:
    """Currents per joint over the visited offsets, one panel per joint, a line per round."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from naokit.fileio import save_figure_png

    joints = [j for j in LEG_MOTORS if any(s.joint == j for s in sweeps)]
    if not joints:
        return
    cols = 4
    rows = math.ceil(len(joints) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4 * cols, 2.8 * rows), squeeze=False)
    for ax, j in zip(axes.ravel(), joints, strict=False):
        for s in (s for s in sweeps if s.joint == j):
            ax.plot(np.degrees(s.offsets), s.mean_current, marker=".", label=f"round {s.round}")
            ax.axvline(math.degrees(s.chosen), color="k", lw=0.5)
        ax.set_title(j)
        ax.set_xlabel("offset [deg]")
        ax.set_ylabel("current [A]")
    for ax in axes.ravel()[len(joints):]:
        ax.axis("off")
    save_figure_png(fig, path, dpi=80, tight_layout=True)

