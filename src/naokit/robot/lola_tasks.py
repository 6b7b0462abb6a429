"""Commands on a robot named by `--robot lola:PATH | lola+tcp://HOST:PORT`: the unchanged
algorithms (leg calibration, walking engine, straight walk) driven through the `Robot` port
over LoLA (`naokit.robot.lola`). The simulator paths of the same commands stay in their areas.

* `robot_for_calibration(url, sim_truth)` -> (LolaRobot, truth) for `naokit legs calibrate
  --robot URL`: the robot is opened with the "hold" safe posture (a robot in the template is
  held by it: the stiffness fades in place); `truth` is None on a real robot (the true offsets
  are unknown: no error figures) or, with `--sim-truth HOST:PORT` against `naokit sim
  serve-lola --truth HOST:PORT`, the simulator's injected offsets (SIMULATOR ONLY).
* `walk_run_on_robot(url, vx, vy, vtheta, seconds, params)` -> dict: walks with the request
  and reports from the robot's own sensors: fell (the engine's tilt check), the odometry's
  speed, engine compute and adapter overhead per cycle, cycle rate, missed deadlines.
* `walk_straight_on_robot(url, speed, distance, params, calibration, end_mm, sim_truth, ask)`
  -> dict: one straight walk of `distance` by odometry; the true end point (x forward, y left
  of the start, mm) is entered by the user - measured with a tape, as the report measured with
  its ceiling camera - via `end_mm` or the `ask` prompt; with `--sim-truth` the simulator's
  ground truth gives it instead (marked `"end_point_source": "simulator ground truth"`).
Every walk ends standing, then sits down and switches the stiffness off (`LolaRobot.close`).
"""

from __future__ import annotations

import math
import time
from types import SimpleNamespace

import numpy as np

from naokit.errors import InputError
from naokit.robot.port import JOINT_NAMES


def _open(url: str, safe_posture: str, log=None):
    from naokit.robot.connect import open_robot, parse_robot_url

    u = parse_robot_url(url)
    if u.is_sim:
        raise InputError("--robot sim is handled by the command itself")
    return open_robot(u, safe_posture=safe_posture, log=log)


def sim_truth(text: str | None) -> dict | None:
    """Ground truth from a `serve-lola --truth HOST:PORT` endpoint (simulator only)."""
    if text is None:
        return None
    from naokit.robot.connect import parse_host_port, query_truth

    host, port = parse_host_port(text, "--sim-truth")
    return query_truth(host, port)


def robot_for_calibration(url: str, truth_endpoint: str | None = None, log=None):
    truth = sim_truth(truth_endpoint)
    robot = _open(url, "hold", log=log)
    faults = None
    if truth is not None:
        offs = truth["encoder_offsets_rad"]
        faults = SimpleNamespace(encoder_offsets=np.array([float(offs[n]) for n in JOINT_NAMES]))
    return robot, faults


def _overhead_ms(robot) -> dict:
    dec = np.asarray(robot.decode_s, dtype=float) * 1000.0
    enc = np.asarray(robot.encode_send_s, dtype=float) * 1000.0
    out = {}
    for name, v in (("decode_ms", dec), ("encode_send_ms", enc)):
        out[name] = {"median": round(float(np.median(v)), 4) if v.size else None,
                     "p99": round(float(np.percentile(v, 99)), 4) if v.size else None}
    return out


def _engine(robot, calibration, params):
    """The walking engine on the robot (through the calibration, if any)."""
    from naokit.robot.calibration import CalibratedRobot
    from naokit.walk.engine import WalkingEngine

    return WalkingEngine(CalibratedRobot(robot, calibration) if calibration is not None else robot, params)


def _walk_cycles(robot, engine, n: int, done=None) -> bool:
    """Up to `n` engine cycles, the robot stepping after each; stops early once `done()` is true.
    Returns whether the robot fell (the engine's tilt check)."""
    for _ in range(n):
        if engine.cycle().fallen:
            return True
        robot.step()
        if done is not None and done():
            break
    return False


def _finish_walk(robot, engine, max_s: float = 4.0) -> None:
    engine.stop()
    for _ in range(int(round(max_s / robot.dt))):
        info = engine.cycle()
        if info.fallen or engine.standing:
            break
        robot.step()


def walk_run_on_robot(url: str, vx: float, vy: float, vtheta: float, seconds: float, params=None,
                      calibration=None, log=None) -> dict:
    if not (math.isfinite(seconds) and seconds > 0):
        raise InputError(f"--seconds must be positive, got {seconds}")
    robot = _open(url, "sit", log=log)
    with robot:
        engine = _engine(robot, calibration, params)
        t_start = time.monotonic()
        engine.start()
        req = engine.set_speed(vx, vy, vtheta)
        odo0 = engine.odometry.torso
        n = int(round(seconds / engine.dt))
        fell = _walk_cycles(robot, engine, n)
        odo1 = engine.odometry.torso
        walked_s = n * engine.dt
        if not fell:
            _finish_walk(robot, engine)
        stats = robot.cycle_stats()
        wall = time.monotonic() - t_start
    ct = np.asarray(engine.compute_times) * 1000.0
    dx, dy = odo1.x - odo0.x, odo1.y - odo0.y
    return {"robot": str(url), "body_id": robot.body_id, "requested_mm_s_deg_s": [req.vx * 1000, req.vy * 1000,
                                                                                  math.degrees(req.vtheta)],
            "clipped": bool(req.clipped), "seconds": seconds, "fell": fell,
            "odometry_mm_s_deg_s": [1000 * dx / walked_s, 1000 * dy / walked_s,
                                    math.degrees(odo1.theta - odo0.theta) / walked_s],
            "engine_compute_ms": {"median": round(float(np.median(ct)), 4) if ct.size else None,
                                  "p99": round(float(np.percentile(ct, 99)), 4) if ct.size else None},
            "adapter": _overhead_ms(robot), "cycle_ms": round(engine.dt * 1000, 3),
            "cycle_ms_median": stats["cycle_ms_median"], "cycle_ms_p99": stats["cycle_ms_p99"],
            "missed_deadlines": stats["missed_deadlines"], "wall_seconds": round(wall, 2),
            "note": "speeds from the robot's odometry (no ground truth on a real robot)"}


def _ask_end_point(ask) -> tuple[float, float]:
    text = ask("true end point of the robot (midpoint between the feet), measured from the start, "
               "x forward and y left [mm], e.g. '2000 -35': ")
    parts = str(text).replace(",", " ").split()
    try:
        x, y = (float(v) for v in parts)
    except ValueError:
        raise InputError(f"end point: expected two numbers 'x y' in mm, got {text!r}") from None
    if not (math.isfinite(x) and math.isfinite(y)) or math.hypot(x, y) < 1.0:
        raise InputError(f"end point: expected a finite point away from the start, got {text!r}")
    return x, y


def walk_straight_on_robot(url: str, speed_mm_s: float, distance_mm: float, params=None, calibration=None,
                           end_mm: tuple[float, float] | None = None, truth_endpoint: str | None = None,
                           ask=input, log=None) -> dict:
    """One straight walk on the robot (see the module docstring); deviation as in report 4.3.6."""
    from naokit.walk.deviation import path_deviation

    for v, what in ((speed_mm_s, "--speed"), (distance_mm, "--distance")):
        if not (math.isfinite(v) and v > 0):
            raise InputError(f"{what}: expected a positive number, got {v}")
    if end_mm is not None:
        _ask_end_point(lambda _prompt: f"{end_mm[0]} {end_mm[1]}")  # validate before walking
    t0 = sim_truth(truth_endpoint)
    robot = _open(url, "sit", log=log)
    with robot:
        engine = _engine(robot, calibration, params)
        engine.start()
        if truth_endpoint is not None:
            t0 = sim_truth(truth_endpoint)
        req = engine.set_speed(speed_mm_s / 1000.0, 0.0, 0.0)
        odo0 = engine.odometry.torso
        limit = int(round((2.0 * distance_mm / max(abs(req.vx) * 1000, 1.0) + 6.0) / engine.dt))

        def arrived() -> bool:
            o = engine.odometry.torso
            return math.hypot(o.x - odo0.x, o.y - odo0.y) * 1000.0 >= distance_mm

        fell = _walk_cycles(robot, engine, limit, arrived)
        if not fell:
            _finish_walk(robot, engine)
        odo1 = engine.odometry.torso
        t1 = sim_truth(truth_endpoint) if truth_endpoint is not None else None
        stats = robot.cycle_stats()
    if t1 is not None:
        (x0, y0, yaw0), (x1, y1, _) = t0["torso_pose"], t1["torso_pose"]
        c, s = math.cos(yaw0), math.sin(yaw0)
        end = (1000 * (c * (x1 - x0) + s * (y1 - y0)), 1000 * (-s * (x1 - x0) + c * (y1 - y0)))
        source = "simulator ground truth (SIMULATOR ONLY, --sim-truth)"
    elif end_mm is not None:
        end = (float(end_mm[0]), float(end_mm[1]))
        source = "entered (--end-mm)"
    else:
        end = _ask_end_point(ask)
        source = "entered at the prompt"
    length = math.hypot(*end)  # no tracking on a real robot: the straight start->end distance
    dev = path_deviation((0.0, 0.0), end, length, 0.0)
    c0, s0 = math.cos(odo0.theta), math.sin(odo0.theta)
    dxo, dyo = odo1.x - odo0.x, odo1.y - odo0.y
    odo_end = (1000 * (c0 * dxo + s0 * dyo), 1000 * (-s0 * dxo + c0 * dyo))
    return {"robot": str(url), "body_id": robot.body_id, "speed_mm_s": speed_mm_s, "distance_mm": distance_mm,
            "fell": fell, "end_mm": [round(end[0], 1), round(end[1], 1)], "end_point_source": source,
            "length_mm": round(length, 1), "deviation_deg": round(dev.deviation_deg, 3),
            "deviation_deg_per_mm": dev.deviation_deg_per_mm, "odometry_end_mm": [round(v, 1) for v in odo_end],
            "speed_clipped": bool(req.clipped), "cycle_ms_median": stats["cycle_ms_median"],
            "cycle_ms_p99": stats["cycle_ms_p99"], "missed_deadlines": stats["missed_deadlines"]}
