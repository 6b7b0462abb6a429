"""Get-up trials in the MuJoCo simulator: the robot lies on its front, back or a side and stands
up with the keyframe get-up of `naokit.motion.getup`, driven through the `Robot` port.

`run_getup(side, trials, seed=1, realism=None) -> GetupResult` with `successes`,
`median_time_s` and per-trial `GetupTrial`s. Trial k uses seed `seed + k`; from it come:
the lying pose (heading uniform in [-180, 180) deg, roll +-10 deg and pitch +-8 deg around
lying flat or on the side, joint angles of the lying posture +-6 deg, arms and legs in one of three
lying postures - two on a side), the encoder offsets (`Faults.from_seed`, 1 deg) and, under ``--realism
realistic``, the physical variation of `naokit.sim.realism` (turf friction and compliance,
gear friction, battery, sensor noise).

A trial: the robot is dropped 2 cm above the floor in the lying pose and settles softly for
1 s (on a side it may roll onto its back or front meanwhile); then `GetUp` (the state from the IMU
and FSRs, as on the robot, and whatever state a motion ends in: front, back, a side, sitting -
bounded attempts and recoveries) plays its key frames; afterwards the robot holds walkingStand. Success: the torso is upright (tilt < `UPRIGHT_TILT_DEG`) with the torso origin
above `UPRIGHT_HEIGHT` within `TIMEOUT_S` of the start, and stays so for `HOLD_S` seconds.
`time_s` = from the start of the motion until it was upright (the start of the 2 s hold).
The key frames were tuned on seeds 1-30 and 101-120 (the rock-back variants on 101-114, the
back motion on 1-12, the side rolls on 1-10, the engine checked on 1-40 and 101-129); benchmarks use other
seeds (201..). `trial_job`/`fall_job` run one trial as an executor job (`naokit.executor`).

`fall_trial(direction, guarded, seed, predict_s=None)`: a standing robot pushed over (25 N for 0.3 s,
+-15 deg around the direction), with or without the `naokit.motion.fall.FallGuard`; reports whether
the fall was counted, how long before the torso was down the guard acted, whether every joint
was soft by then, and the head's peak contact force and speed at first contact.
"""

from __future__ import annotations

import math
import statistics
from dataclasses import asdict, dataclass, field

import mujoco
import numpy as np

from naokit.errors import InputError
from naokit.motion.getup import LYING, GetUp
from naokit.motion.keyframes import pose
from naokit.robot.port import JOINT_INDEX, JOINT_NAMES
from naokit.robot.postures import posture
from naokit.sim.faults import Faults
from naokit.sim.realism import Realism
from naokit.sim.realism import current as current_realism
from naokit.sim.robot import SimRobot
from naokit.sim.sensors import ImuFilter

UPRIGHT_TILT_DEG = 25.0
UPRIGHT_HEIGHT = 0.27  # [m] torso origin above the floor (walkingStand: about 0.33 m)
HOLD_S = 2.0
TIMEOUT_S = 15.0
SETTLE_S = 1.0
MAX_TRIALS = 1000

# lying postures (degrees, naokit.motion.keyframes.pose): arms along the body / ahead / bent
_LYING = {
    "front": [pose((0, -20), (90, 10, -90, -10, 0, 0), (0, 0, 0, 0, 0, 0)),
              pose((0, -20), (-60, 30, 0, -10, 0, 0), (0, 5, -10, 10, 0, 0)),
              pose((0, -20), (40, 40, -60, -60, 0, 0), (-10, 10, -20, 30, 10, 0))],
    "back": [pose((0, 20), (90, 10, -90, -10, 0, 0), (0, 0, 0, 0, 0, 0)),
             pose((0, 20), (110, 40, 0, -10, 0, 0), (0, 5, -10, 10, 0, 0)),
             pose((0, 20), (70, 40, -60, -60, 0, 0), (-10, 10, -20, 30, 10, 0))],
    # on a side: legs bent / the side fall's protective posture - the two of six postures tried that most
    # often stay on the side (5/12 each on seeds 1-6; the NAO is unstable on a side and often rolls onto
    # its back or front while it settles: the trial goes on from there)
    "side": [pose((0, 0), (90, 10, -90, -10, 0, 0), (0, 0, -60, 90, -30, 0)),
             pose((0, -10), (90, 30, -90, -30, 0, 0), (0, 0, -30, 60, -30, 0))],
}


@dataclass
class GetupTrial:
    seed: int
    success: bool
    time_s: float | None  # motion start -> upright
    yaw_deg: float
    final_tilt_deg: float
    final_height_m: float
    detected: str | None  # the state GetUp read at the start (front, back, left, right, sitting)
    attempts: int = 0  # front/back get-up attempts started
    side_rolls: int = 0  # recoveries from lying on a side (roll onto the front)
    sit_ups: int = 0  # recoveries from sitting (the tip forwards again)
    aborts: int = 0  # motions aborted by an abort gate (then a safe fall)
    relapses: int = 0  # falls while standing after a motion (then a safe fall and the get-up goes on)
    motions: list[str] = field(default_factory=list)  # the motions played, in order


@dataclass
class GetupResult:
    side: str
    trials: int
    successes: int
    median_time_s: float | None
    seed: int
    realism: str
    runs: list[GetupTrial] = field(default_factory=list)

    def to_json(self) -> dict:
        d = asdict(self)
        d["from"] = d.pop("side")
        return d


def lay_down(robot: SimRobot, side: str, rng: np.random.Generator, x: float = 0.0, y: float = 0.0) -> float:
    """Put `robot` lying on `side` at (x, y) in a seeded lying pose; returns the heading [rad]."""
    yaw = float(rng.uniform(-math.pi, math.pi))
    roll = math.radians(float(rng.uniform(-10, 10)))
    if side in ("front", "back"):
        pitch = math.radians(90.0 + float(rng.uniform(-8, 8))) * (1.0 if side == "front" else -1.0)
    else:  # on its left or right side: rolled by -90 / +90 deg (+-10), pitch +-8 deg
        pitch = math.radians(float(rng.uniform(-8, 8)))
        roll += math.radians(90.0) * (1.0 if side == "right" else -1.0)
    postures = _LYING[side if side in ("front", "back") else "side"]
    q = postures[int(rng.integers(len(postures)))] + np.radians(rng.uniform(-6, 6, len(JOINT_NAMES)))
    lo, hi = robot._desc.limits()
    q = np.clip(q, lo, hi)
    q[JOINT_INDEX["RHipYawPitch"]] = q[JOINT_INDEX["LHipYawPitch"]]
    robot.place(x, y, 0.0, "walkingStand")
    m, d = robot.model, robot.data
    d.qpos[robot._qadr] = q - robot.faults.encoder_offsets
    rot = np.zeros(9)
    quat = np.zeros(4)
    # world <- torso: yaw about z, then pitch about y, then roll about x
    cy, sy, cp, sp, cr, sr = math.cos(yaw), math.sin(yaw), math.cos(pitch), math.sin(pitch), math.cos(roll), math.sin(roll)
    r = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]]) @ np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]]) \
        @ np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    rot[:] = r.reshape(9)
    mujoco.mju_mat2Quat(quat, rot)
    d.qpos[3:7] = quat
    d.qpos[0:3] = (x, y, 0.5)
    d.qvel[:] = 0.0
    mujoco.mj_kinematics(m, d)
    # lower it until its lowest collision point is 2 cm above the floor
    lowest = _lowest_point(m, d)
    d.qpos[2] = 0.5 - lowest + 0.02
    mujoco.mj_forward(m, d)
    robot.imu_filter.reset(*ImuFilter.tilt_from_accel(r.T @ np.array([0.0, 0.0, 9.81])))
    robot.command(q, np.full(len(JOINT_NAMES), 0.3))
    return yaw


def _lowest_point(m, d) -> float:
    low = math.inf
    for g in range(m.ngeom):
        if m.geom_contype[g] == 0 or m.geom_bodyid[g] == 0:
            continue
        z = d.geom_xpos[g][2] - (m.geom_rbound[g] if m.geom_type[g] != mujoco.mjtGeom.mjGEOM_SPHERE else m.geom_size[g][0])
        if m.body_rootid[m.geom_bodyid[g]] == m.body_rootid[robot_torso(m)]:
            low = min(low, z)
    return low


def robot_torso(m) -> int:
    return mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "torso")


def upright(robot: SimRobot) -> bool:
    return (robot.torso_tilt() < math.radians(UPRIGHT_TILT_DEG)
            and float(robot.true_pose_torso_to_world()[2, 3]) > UPRIGHT_HEIGHT)


def run_trial(side: str, seed: int, realism: Realism | None = None, on_cycle=None) -> GetupTrial:
    rng = np.random.default_rng([seed, 17])
    robot = SimRobot(faults=Faults.from_seed(seed), seed=seed, realism=realism, ball=(3.0, 2.5))
    yaw = lay_down(robot, side, rng)
    robot.step(int(round(SETTLE_S / robot.dt)))
    getup = GetUp(robot)
    stand = posture("walkingStand")
    n_max = int(round(TIMEOUT_S / robot.dt))
    hold_n = int(round(HOLD_S / robot.dt))
    up_at, held, t = None, 0, 0.0
    for k in range(n_max + hold_n):
        if not getup.cycle():
            robot.command(stand.angles, stand.stiffness)
        robot.step()
        t = (k + 1) * robot.dt
        if on_cycle is not None:
            on_cycle(robot, getup)
        if getup.player is not None and getup.player.done and upright(robot):
            if up_at is None:
                up_at = t
            held += 1
            if held >= hold_n:
                break
        else:
            if up_at is not None and t > TIMEOUT_S:
                break
            up_at, held = None, 0
            if t > TIMEOUT_S:
                break
    ok = up_at is not None and held >= hold_n
    return GetupTrial(seed, ok, round(up_at, 3) if ok else None, round(math.degrees(yaw), 1),
                      round(math.degrees(robot.torso_tilt()), 2), round(float(robot.true_pose_torso_to_world()[2, 3]), 4),
                      getup.first_side, getup.attempts, getup.side_rolls, getup.sit_ups, getup.aborts, getup.relapses,
                      list(getup.history))


def check_start(side: str, trials: int) -> None:
    if side not in LYING:
        raise InputError(f"--from: expected one of {', '.join(LYING)}, got {side!r}")
    if not 1 <= int(trials) <= MAX_TRIALS:
        raise InputError(f"--trials: expected 1..{MAX_TRIALS}, got {trials}")


def run_getup(side: str, trials: int, seed: int = 1, realism: Realism | None = None, progress=None) -> GetupResult:
    check_start(side, trials)
    runs = []
    for k in range(int(trials)):
        runs.append(run_trial(side, seed + k, realism))
        if progress is not None:
            progress(runs[-1])
    return summarize(side, runs, seed, (realism or current_realism()).profile)


def summarize(side: str, runs: list[GetupTrial], seed: int, profile: str) -> GetupResult:
    times = [r.time_s for r in runs if r.success]
    return GetupResult(side, len(runs), sum(r.success for r in runs),
                       round(statistics.median(times), 3) if times else None, seed, profile, runs)


def trial_job(side: str, seed: int, profile: str) -> dict:
    """One get-up trial as an executor job (`naokit.executor`): the trial's fields as a dict."""
    return asdict(run_trial(side, seed, Realism(profile)))


def fall_job(direction: str, guarded: bool, seed: int, profile: str, predict_s: float | None = None) -> dict:
    """One pushed fall as an executor job: the `FallTrial`'s fields as a dict (`predict_s`: the
    guard's gyro look-ahead, None = `naokit.motion.fall.PREDICT_S`)."""
    return asdict(fall_trial(direction, guarded, seed, realism=Realism(profile), predict_s=predict_s))


@dataclass
class FallTrial:
    direction: str
    guarded: bool
    seed: int
    falls_counted: int
    detected_before_ground_s: float | None  # how long before the torso was down the guard acted
    soft_before_ground: bool | None  # stiffness at IMPACT_STIFFNESS when the torso was down
    head_peak_force_n: float  # largest head-floor contact force
    head_speed_at_contact_m_s: float | None
    soft_before_ground_s: float | None = None  # how long before the torso was down every joint was soft
    detected_before_contact_s: float | None = None  # detection -> first floor contact other than the feet
    soft_before_contact_s: float | None = None  # all joints soft -> first floor contact other than the feet


def fall_trial(direction: str, guarded: bool, seed: int, force_n: float = 25.0, realism: Realism | None = None,
               predict_s: float | None = None) -> FallTrial:
    """A standing robot pushed over (`force_n` for 0.3 s towards `direction`), with or without
    the `FallGuard` safe fall; the head impact is read from MuJoCo's contact forces."""
    from naokit.motion.fall import IMPACT_STIFFNESS, PREDICT_S, FallGuard

    dirs = {"front": 0.0, "back": math.pi, "left": math.pi / 2, "right": -math.pi / 2}
    if direction not in dirs:
        raise InputError(f"direction: expected one of {', '.join(dirs)}, got {direction!r}")
    r = SimRobot(faults=Faults.from_seed(seed), seed=seed, realism=realism, pose=(-2.0, 0.0, 0.0))
    stand = posture("walkingStand")
    r.command(stand.angles, stand.stiffness)
    r.step(50)
    a = dirs[direction] + math.radians(float(np.random.default_rng([seed, 5]).uniform(-15, 15)))
    r.push((force_n * math.cos(a), force_n * math.sin(a), 0.0), 0.3)
    guard = FallGuard(r, PREDICT_S if predict_s is None else predict_s)
    m, d = r.model, r.data
    head = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "head")
    f6, vel = np.zeros(6), np.zeros(6)
    peak, speed, ground, soft, contact = 0.0, None, None, None, None
    root = m.body_rootid[robot_torso(m)]
    feet = {mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, n) for n in ("l_ankle", "r_ankle")}
    for _ in range(int(round(3.0 / r.dt))):
        if guarded:
            guard.cycle()
        r.step()
        if ground is None and r.true_pose_torso_to_world()[2, 3] < 0.12:
            ground = r.time()
            soft = bool(np.all(r._stiffness <= IMPACT_STIFFNESS + 1e-9))
        for i in range(d.ncon):
            c = d.contact[i]
            b1, b2 = int(m.geom_bodyid[c.geom1]), int(m.geom_bodyid[c.geom2])
            if contact is None and 0 in (b1, b2) and m.body_rootid[b1 or b2] == root and (b1 or b2) not in feet:
                contact = r.time()  # the first floor contact of the body other than the feet (MuJoCo's truth)
            if head in (c.geom1, c.geom2):
                mujoco.mj_contactForce(m, d, i, f6)
                peak = max(peak, abs(float(f6[0])))
                if speed is None:
                    mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_BODY, int(m.geom_bodyid[head]), vel, 0)
                    speed = float(np.linalg.norm(vel[3:]))
    before = None if (guard.fell_at is None or ground is None) else round(ground - guard.fell_at, 3)
    soft_lead = None if (guard.impact_stiffness_at is None or ground is None) else round(ground - guard.impact_stiffness_at, 3)
    def lead(at):
        return None if (not guarded or at is None or contact is None) else round(contact - at, 3)

    return FallTrial(direction, guarded, seed, guard.falls, before, soft if guarded else None, round(peak, 1),
                     None if speed is None else round(speed, 3), soft_lead if guarded else None,
                     lead(guard.fell_at), lead(guard.impact_stiffness_at))


def run_trial_jobs(jobs: list, executor, progress) -> tuple[dict, dict]:
    """Run the benchmarks' trial jobs (`trial_job`, `fall_job`, ... as `naokit.executor.Job`s) on
    `executor`, reporting "done/total" through `progress`: ({job key: result}, the executor's
    description). A failed trial is a `NaokitError` naming the first one (the others still ran)."""
    import warnings

    from naokit.errors import NaokitError
    from naokit.executor import run_jobs

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # the simulator's clamp warnings, counted by the trials
        sweep = run_jobs(jobs, executor, progress=lambda done, total, failed, eta: progress(f"  {done}/{total} jobs done"))
    if sweep.failures:
        raise NaokitError(f"{len(sweep.failures)} trial(s) failed, first: {sweep.failures[0]['key']}: "
                          f"{sweep.failures[0]['error']}")
    return dict(zip([j.key for j in jobs], sweep.results, strict=True)), sweep.executor
