"""Straight-walk evaluation (report 4.3.6) and the odometry survey (report 4.1).

`evaluate_straight_walk(...) -> StraightWalkResult` places the simulated robot at the
report's start (side line at (1388, 1472) mm, facing -y: it walks across the field, as in
Fig. 4.6b / Table 4.2), walks straight at the requested speed until the tracked path is
`distance_mm` long, stops, and measures with the simulator's ground truth (the "ceiling
camera", torso position sampled at `TRACK_RATE_HZ`): start/end point, path length (sum of
distances between tracked points), total deviation and deviation per mm (see
`naokit.walk.deviation`), exactly the columns of Tables 4.2-4.4. The robot is the same in
every run of one evaluation (its encoder offsets: zero, the simulator's seeded "factory"
draw, or a file); the runs differ in sensor noise and a few mm of start position, like the
report's repetitions. A fall ends the run cleanly (`fell: true`).

Odometry per run: the engine's odometry (measured joint angles + support foot) compared
with the ground truth over the same walk: distance error [%] of the travelled displacement
and heading error [deg] (odometry heading change minus true heading change) of the report's
odometry (rotation from the legs, `Odometry.legs`), and `odometry_gyro_heading_error_deg` of
the engine's default odometry pose (rotation from the gyro, `naokit.walk.odometry_gyro`; None
when the gyro had no standstill bias and fell back to the legs).

`odometry_survey(...)`: the report's 4.1 experiment - walk 1 m straight at 50/100/150/200
mm/s, several runs each, and report the rotation (heading) error statistics per speed as in
Table 4.1 (MIN, MAX, MEAN, MEDIAN, STD; here in degrees and radians).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np

from naokit.walk import simio
from naokit.walk.deviation import path_deviation, path_length
from naokit.walk.engine import WalkingEngine
from naokit.walk.footsteps import wrap
from naokit.walk.params import WalkParams

REPORT_START_MM = (1388.0, 1472.0)
REPORT_HEADING = -math.pi / 2  # walking across the field towards -y
TRACK_RATE_HZ = 10.0
START_JITTER_MM = 4.0  # the report's start points vary by a few mm


@dataclass
class WalkRun:
    start_mm: list[float]
    end_mm: list[float]
    length_mm: float
    deviation_deg: float
    deviation_deg_per_mm: float
    fell: bool
    duration_s: float
    achieved_speed_mm_s: float
    odometry_distance_error_pct: float
    odometry_heading_error_deg: float
    path_mm: list[list[float]] = field(default_factory=list, repr=False)
    odometry_distance_m: float = 0.0  # distance the odometry measured
    true_heading_change_deg: float = 0.0  # ground truth, start to end
    odometry_gyro_heading_error_deg: float | None = None  # the same, rotation from the gyro (odometry_gyro)

    def to_json(self) -> dict:
        d = asdict(self)
        d.pop("path_mm")
        return d


@dataclass
class StraightWalkResult:
    speed_mm_s: float
    distance_mm: float
    offsets: str
    calibration: str | None
    seed: int
    runs: list[WalkRun]
    mean_abs_deviation_deg_per_mm: float
    falls: int
    odometry: dict
    speed_clipped: bool
    commanded_heading_deg: float

    def to_json(self) -> dict:
        return {
            "speed_mm_s": self.speed_mm_s, "distance_mm": self.distance_mm, "offsets": self.offsets,
            "calibration": self.calibration, "seed": self.seed,
            "runs": [r.to_json() for r in self.runs],
            "mean_abs_deviation_deg_per_mm": self.mean_abs_deviation_deg_per_mm,
            "falls": self.falls, "odometry": self.odometry, "speed_clipped": self.speed_clipped,
            "commanded_heading_deg": self.commanded_heading_deg,
        }

    def table(self) -> str:
        lines = [f"straight walk: {self.speed_mm_s:.0f} mm/s, {self.distance_mm:.0f} mm, offsets {self.offsets}"
                 + (f", calibration {self.calibration}" if self.calibration else "")
                 + (" (speed clipped to the limit)" if self.speed_clipped else ""),
                 f"{'start x,y [mm]':>16} {'end x,y [mm]':>16} {'length [mm]':>11} {'dev [deg]':>9} {'dev [deg/mm]':>12} {'fell':>5}"]
        for r in self.runs:
            lines.append(f"{r.start_mm[0]:7.0f},{r.start_mm[1]:7.0f}  {r.end_mm[0]:7.0f},{r.end_mm[1]:7.0f} "
                         f"{r.length_mm:11.2f} {r.deviation_deg:9.2f} {r.deviation_deg_per_mm:12.5f} {'yes' if r.fell else 'no':>5}")
        lines.append(f"mean |deviation| = {self.mean_abs_deviation_deg_per_mm:.5f} deg/mm, falls {self.falls}/{len(self.runs)}, "
                     f"odometry error {self.odometry['distance_error_pct']:.2f} % distance, "
                     f"{self.odometry['heading_error_deg']:.2f} deg heading")
        return "\n".join(lines)


def walk_straight_once(robot, params: WalkParams, speed: float, distance: float,
                       timeout_s: float | None = None, heading: float | None = None,
                       calibration=None) -> tuple[WalkRun, bool]:
    """One straight walk on a simulated robot already placed at its start; returns the run
    and whether the request was clipped. `speed` [m/s], `distance` [m]."""
    port = simio.calibrated(robot, calibration)
    if params.balance.headingHold:  # the deviation of a straight request is what this measures
        params = params.copy()
        params.balance.headingHold = False
    engine = WalkingEngine(port, params)
    engine.start()
    gt0 = simio.true_torso_pose(robot)
    heading = gt0[2] if heading is None else heading
    req = engine.set_speed(speed, 0.0, 0.0)
    every = max(1, int(round(1.0 / (TRACK_RATE_HZ * engine.dt))))
    track = [gt0[:2].copy()]
    odo0, gyro0 = engine.odometry.legs, engine.odometry.gyro_pose  # the report's (legs) and the gyro's rotation
    timeout_s = timeout_s if timeout_s is not None else 2.0 * distance / max(abs(req.vx), 1e-3) + 6.0
    n_max = int(round(timeout_s / engine.dt))
    k = 0
    walked = 0.0
    stopping = False
    stop_cycles = int(round(3.0 / engine.dt))
    while k < n_max:
        info = engine.cycle()
        if info.fallen:
            break
        robot.step()
        k += 1
        if k % every == 0:
            p = simio.true_torso_pose(robot)[:2]
            walked += float(np.linalg.norm(p - track[-1]))
            track.append(p.copy())
        if not stopping and walked >= distance:
            engine.stop()
            stopping = True
            stop_left = stop_cycles
        elif stopping:
            stop_left -= 1
            if engine.standing or stop_left <= 0:
                break
    gt1 = simio.true_torso_pose(robot)
    track.append(gt1[:2].copy())
    pts_mm = np.array(track) * 1000.0
    dev = path_deviation(pts_mm[0], pts_mm[-1], path_length(pts_mm), heading)
    # odometry vs ground truth in the start frames
    odo1 = engine.odometry.legs
    true_d = float(np.linalg.norm(gt1[:2] - gt0[:2]))
    odo_d = math.hypot(odo1.x - odo0.x, odo1.y - odo0.y)
    dist_err = 100.0 * abs(odo_d - true_d) / true_d if true_d > 1e-3 else 0.0
    head_err = math.degrees(wrap((odo1.theta - odo0.theta) - wrap(gt1[2] - gt0[2])))
    gyro_err = math.degrees(wrap((engine.odometry.gyro_pose.theta - gyro0.theta) - wrap(gt1[2] - gt0[2])))
    dur = k * engine.dt
    run = WalkRun([round(dev.start_mm[0], 1), round(dev.start_mm[1], 1)],
                  [round(dev.end_mm[0], 1), round(dev.end_mm[1], 1)],
                  round(dev.length_mm, 2), dev.deviation_deg, dev.deviation_deg_per_mm,
                  bool(engine.fallen), dur, 1000.0 * true_d / dur if dur > 0 else 0.0,
                  dist_err, head_err, pts_mm.round(1).tolist(), odo_d, math.degrees(wrap(gt1[2] - gt0[2])),
                  gyro_err if engine.odometry.gyro.ready else None)
    return run, req.clipped


def _straight_job(faults, start, robot_seed, noise, params, speed, distance, heading, cal):
    """One run of `evaluate_straight_walk` (an executor job): (WalkRun, clipped)."""
    robot = simio.make_robot(faults, start, seed=robot_seed, noise=noise)
    return walk_straight_once(robot, params, speed, distance, heading=heading, calibration=cal)


def evaluate_straight_walk(speed_mm_s: float = 150.0, distance_mm: float = 2000.0, runs: int = 10,
                           offsets: str = "factory", calibration: str | None = None, seed: int = 1,
                           params: WalkParams | None = None, start_mm=REPORT_START_MM,
                           heading: float = REPORT_HEADING, noise: bool = True,
                           progress=None, run_seed: int | None = None, calibration_obj=None,
                           executor=None) -> StraightWalkResult:
    """The report's straight-walk evaluation on the simulator (see the module docstring).

    `offsets`: "zero", "factory" (the simulator's seeded draw for robot `seed`) or a file of
    encoder offsets; `calibration`: a joint calibration file applied like a NAO framework
    (naokit.robot.calibration; `calibration_obj` a `JointCalibration` instead of a file).
    `run_seed` (default `seed`) draws the start jitter and the per-run noise streams, so the
    same robot (`seed`) can walk held-out runs. `executor` (naokit.executor, default serial)
    runs the walks; the results do not depend on it. Returns a `StraightWalkResult` (`.to_json()` is the CLI's
    `--json` output)."""
    from naokit.errors import InputError

    if not (math.isfinite(speed_mm_s) and speed_mm_s > 0):
        raise InputError(f"--speed must be a positive speed in mm/s, got {speed_mm_s}")
    if not (math.isfinite(distance_mm) and distance_mm > 0):
        raise InputError(f"--distance must be positive (mm), got {distance_mm}")
    if runs < 1:
        raise InputError(f"--runs must be at least 1, got {runs}")
    params = params or WalkParams()
    faults = simio.faults_for(offsets, seed)
    cal = calibration_obj if calibration_obj is not None else simio.load_calibration_arg(calibration)
    rng = np.random.default_rng(seed if run_seed is None else run_seed)
    plan = []  # (start, robot seed) per run, drawn in order in the driver
    for _ in range(runs):
        jitter = rng.uniform(-START_JITTER_MM, START_JITTER_MM, size=2) / 1000.0
        plan.append(((start_mm[0] / 1000.0 + jitter[0], start_mm[1] / 1000.0 + jitter[1], heading),
                     int(rng.integers(2**31))))
    from naokit.executor import Job, run_jobs

    realism = simio.current_realism()
    jobs = [Job(f"straight/{i}", simio.call_in_realism,
                (realism, _straight_job, faults, start, rs, noise, params, speed_mm_s / 1000.0, distance_mm / 1000.0,
                 heading, cal), seed=rs) for i, (start, rs) in enumerate(plan)]
    out: list[WalkRun] = []
    clipped = False

    finished: list[str] = []

    def on_done(job, value):
        finished.append(job.key)
        progress(len(finished), runs, value[0])

    sweep = run_jobs(jobs, executor, close=False, on_result=on_done if progress else None)
    if sweep.failures:
        f = sweep.failures[0]
        raise RuntimeError(f"straight walk {f['key']} (robot seed {f['seed']}) failed: {f['error']}")
    for run, c in sweep.results:
        clipped |= c
        out.append(run)
    ok = [r for r in out if not r.fell] or out
    mean_abs = float(np.mean([abs(r.deviation_deg_per_mm) for r in ok]))
    odo = {"distance_error_pct": float(np.mean([r.odometry_distance_error_pct for r in ok])),
           "heading_error_deg": float(np.mean([abs(r.odometry_heading_error_deg) for r in ok]))}
    return StraightWalkResult(speed_mm_s, distance_mm, offsets, calibration, seed, out, mean_abs,
                              sum(r.fell for r in out), odo, clipped, math.degrees(heading))


@dataclass
class OdometrySpeedRow:
    speed_mm_s: float
    runs: int
    falls: int
    heading_error_deg: dict  # min, max, mean, median, std
    heading_error_rad: dict
    distance_error_pct_mean: float | None  # None when every walk fell


def _stats(v: list[float]) -> dict:
    a = np.asarray(v, dtype=float)
    if len(a) == 0:
        return {"min": None, "max": None, "mean": None, "median": None, "std": None}
    return {"min": float(a.min()), "max": float(a.max()), "mean": float(a.mean()),
            "median": float(np.median(a)), "std": float(a.std(ddof=1)) if len(a) > 1 else 0.0}


def odometry_survey(speeds_mm_s=(50.0, 100.0, 150.0, 200.0), runs: int = 3, distance_mm: float = 1000.0,
                    offsets: str = "factory", calibration: str | None = None, seed: int = 1,
                    params: WalkParams | None = None, progress=None) -> list[OdometrySpeedRow]:
    """Report 4.1: 1 m straight walks from the penalty mark towards the centre per speed;
    heading error = odometry heading change - true heading change."""
    rows = []
    for v in speeds_mm_s:
        res = evaluate_straight_walk(v, distance_mm, runs, offsets, calibration, seed, params,
                                     start_mm=(-3200.0, 0.0), heading=0.0)
        ok = [r for r in res.runs if not r.fell]
        errs = [r.odometry_heading_error_deg for r in ok]
        rows.append(OdometrySpeedRow(v, runs, res.falls, _stats(errs), _stats([math.radians(e) for e in errs]),
                                     float(np.mean([r.odometry_distance_error_pct for r in ok])) if ok else None))
        if progress:
            progress(v, rows[-1])
    return rows
