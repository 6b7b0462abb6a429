"""Several NAOs in one MuJoCo world: one model, one `mj_step` for all robots, one `Robot` port
per robot (`WorldRobot`) so each runs its own walking engine (or get-up, or keyframe motion).

`World(poses, field=None, seed=0, control_dt=0.02, ball=(0, 0))` builds the scene: the field of
`naokit.sim.model` (floor, lines, goals, ball) and one robot per pose (x, y, yaw) [m, rad].

MJCF
    Each robot is the single-robot model of `naokit.sim.model.build_mjcf` (same bodies,
    inertias, geoms, servos, sensors), its names prefixed with ``r<i>_`` (bodies, joints,
    geoms, sites, cameras, actuators, sensors, the HipYawPitch coupling). The model is parsed
    and re-assembled here, `build_mjcf` itself is unchanged.
Contacts (performance)
    As in the single-robot model a robot touches the floor, the goal posts and the ball
    (contype 2 / conaffinity 1). Robot-robot contacts use one extra bit (8) on a few
    simplified geoms only - the torso box, the head sphere and the two shins - so two robots
    that run into each other collide physically, while limbs never test against limbs of other
    robots. A robot's own torso, head and shins are excluded pairwise (no self-collision). The
    foot bumpers (contype/conaffinity 4, as in the single-robot model) also meet the bumpers of
    other robots: facing robots touch with their toes first.
Timing
    One control cycle `dt` = `control_dt` (default 20 ms, a 50 Hz engine cycle; the walking
    engine is stable at it and it halves the Python cost per simulated second) = several
    physics steps of `ModelParams.timestep` (2 ms). `World.step(cycles)` advances all robots:
    every robot's servo setpoint follows its command at the joint velocity limit, then one
    `mj_step` per physics step for the whole world. `WorldRobot.step()` steps the shared world
    (all robots): in a multi-robot loop, call every robot's engine, then `World.step()` once.
Sensors of a `WorldRobot` (ideal, as `SensorParams.ideal()`): encoders read the true angles,
    the IMU averages MuJoCo's gyro/accelerometer over the physics steps of the cycle and
    filters angleX/angleY with `naokit.sim.sensors.ImuFilter`, the FSRs split each sole's
    contact normal forces bilinearly (`split_force_bilinear`). Currents and temperatures are
    not modelled here (zeros / 25 degC); buttons are never pressed.
Ground truth (sim-only): `robot_pose_2d()`, `torso_height()`, `torso_tilt()`, `fallen()`,
    `World.ball_position()`, `World.set_ball()`, `World.kick_ball(v_xy)`,
    `World.robot_pairs_in_contact()` (pairs of robots whose collision geoms or bumpers touch).
"""

from __future__ import annotations

import copy
import math
import xml.etree.ElementTree as ET

import mujoco
import numpy as np

from naokit.errors import InputError
from naokit.robot.description import load_description
from naokit.robot.port import (
    JOINT_INDEX,
    JOINT_NAMES,
    Buttons,
    FsrReading,
    ImuReading,
    clamp_joint_targets,
)
from naokit.sim.model import ModelParams, actuated_joints, build_mjcf
from naokit.sim.robot import SimConfig, SimRobot
from naokit.sim.sensors import ImuFilter, SensorParams

MAX_ROBOTS = 16
ROBOT_BIT = 8  # contype/conaffinity bit of the robot-robot collision geoms
CONTACT_GEOMS = ("torso", "head", "LTibia", "RTibia")
_REF_ATTRS = ("joint", "joint1", "joint2", "body1", "body2", "site", "tendon")
N = len(JOINT_NAMES)
GRAVITY = 9.81


def prefix(i: int) -> str:
    return f"r{i}_"


def _rename(elem: ET.Element, pre: str) -> None:
    for e in elem.iter():
        for a in ("name",) + _REF_ATTRS:
            v = e.get(a)
            if v is not None:
                e.set(a, pre + v)


def build_world_mjcf(n: int, params: ModelParams | None = None, ball: tuple[float, float] = (0.0, 0.0)) -> str:
    """MJCF with `n` prefixed robots (all at the origin; `World` places them) on the field."""
    if not 1 <= n <= MAX_ROBOTS:
        raise InputError(f"robots: expected 1..{MAX_ROBOTS}, got {n}")
    p = params or ModelParams()
    root = ET.fromstring(build_mjcf(p, "field", ball_pos=ball))
    world = root.find("worldbody")
    torso = world.find("body[@name='torso']")
    world.remove(torso)
    eq, act, sens = root.find("equality"), root.find("actuator"), root.find("sensor")
    eq_items, act_items, sens_items = list(eq), list(act), list(sens)
    for e in eq_items:
        eq.remove(e)
    for e in act_items:
        act.remove(e)
    for e in sens_items:
        sens.remove(e)
    size = root.find("size")
    size.set("memory", f"{2 * n + 2}M")
    contact = ET.SubElement(root, "contact")
    for i in range(n):
        pre = prefix(i)
        body = copy.deepcopy(torso)
        for g in body.iter("geom"):
            if g.get("name") in CONTACT_GEOMS:
                g.set("contype", str(int(g.get("contype", "1")) | ROBOT_BIT))
                g.set("conaffinity", str(int(g.get("conaffinity", "1")) | ROBOT_BIT))
        _rename(body, pre)
        world.append(body)
        for src, dst in ((eq_items, eq), (act_items, act), (sens_items, sens)):
            for e in src:
                c = copy.deepcopy(e)
                _rename(c, pre)
                dst.append(c)
        bodies = {"torso": "torso", "head": "Head", "LTibia": "LTibia", "RTibia": "RTibia"}
        names = list(bodies.values())
        for a in range(len(names)):
            for b in range(a + 1, len(names)):
                ET.SubElement(contact, "exclude", body1=pre + names[a], body2=pre + names[b])
    return ET.tostring(root, encoding="unicode")


def _mj_id(m, kind, name: str) -> int:
    i = mujoco.mj_name2id(m, kind, name)
    if i < 0:
        raise KeyError(name)
    return i


class World:
    """The shared MuJoCo world of several robots (see the module docstring)."""

    def __init__(self, poses, field: str | None = None, seed: int = 0, control_dt: float = 0.02,
                 ball: tuple[float, float] = (0.0, 0.0), posture: str = "walkingStand") -> None:
        poses = [tuple(float(v) for v in p) for p in poses]
        if not 1 <= len(poses) <= MAX_ROBOTS:
            raise InputError(f"robots: expected 1..{MAX_ROBOTS}, got {len(poses)}")
        if not all(len(p) == 3 and all(math.isfinite(v) for v in p) for p in poses):
            raise InputError("poses: expected finite (x, y, yaw) per robot")
        params = ModelParams(field=field) if field else ModelParams()
        self.params = params
        self.mjcf = build_world_mjcf(len(poses), params, ball)
        self.model = mujoco.MjModel.from_xml_string(self.mjcf)
        self.data = mujoco.MjData(self.model)
        ratio = control_dt / params.timestep
        self.substeps = int(round(ratio))
        if self.substeps < 1 or abs(ratio - self.substeps) > 1e-9:
            raise InputError("control_dt must be a whole multiple of the physics timestep")
        self.dt = self.substeps * params.timestep
        self.seed = int(seed)
        self.cycle = 0
        self.loop_owned = False  # True: a multi-robot loop steps the world; WorldRobot.step() is a no-op
        m = self.model
        self._ball_body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "ball")
        self._ball_qadr = m.jnt_qposadr[m.body_jntadr[self._ball_body]]
        self._ball_dadr = m.jnt_dofadr[m.body_jntadr[self._ball_body]]
        self.robots = [WorldRobot(self, i) for i in range(len(poses))]
        self._imu_adr = np.concatenate([r._imu_adr for r in self.robots])
        self._stand = _standing_state(posture)
        for r, pose in zip(self.robots, poses, strict=True):
            r.place(*pose)
        mujoco.mj_forward(m, self.data)
        for r in self.robots:
            r._after_cycle(np.concatenate([self.data.sensordata[r._imu_adr]]), reset=True)
        self._build_geom_maps()
        self._contacts_cycle = -1
        self._fsr: dict[int, dict[str, np.ndarray]] = {}
        self._pairs: set[tuple[int, int]] = set()
        self.robot_contact_cycles = 0

    # ------------------------------------------------------------------ stepping
    def step(self, cycles: int = 1) -> None:
        m, d = self.model, self.data
        for _ in range(int(cycles)):
            for r in self.robots:
                r._before_cycle()
            acc = np.zeros(len(self._imu_adr))
            for _ in range(self.substeps):
                mujoco.mj_step(m, d)
                acc += d.sensordata[self._imu_adr]
            acc /= self.substeps
            k = 0
            for r in self.robots:
                r._after_cycle(acc[k:k + 6])
                k += 6
            self.cycle += 1
            if self.robot_pairs_in_contact():
                self.robot_contact_cycles += 1

    def time(self) -> float:
        return float(self.data.time)

    # ------------------------------------------------------------------ contacts
    def _scan_contacts(self) -> None:
        """FSR forces of every robot and the robot-robot contact pairs, once per cycle
        (vectorised over MuJoCo's contact arrays; one `mj_contactForce` per sole contact)."""
        if self._contacts_cycle == self.cycle:
            return
        self._contacts_cycle = self.cycle
        d = self.data
        nr = len(self.robots)
        fsr = {i: {"L": np.zeros(4), "R": np.zeros(4)} for i in range(nr)}
        pairs: set[tuple[int, int]] = set()
        if d.ncon:
            c = d.contact
            g1, g2 = c.geom1, c.geom2
            key = np.maximum(self._sole_of_geom[g1], self._sole_of_geom[g2])  # robot * 2 + side, or -1
            sel = np.flatnonzero(key >= 0)
            if len(sel):
                k = key[sel]
                # normal force: with pyramidal friction cones it is the sum of the pyramid edge forces
                adr, dim = c.efc_address[sel], c.dim[sel]
                rows = np.where(dim > 1, 2 * (dim - 1), 1)
                fn = np.array([d.efc_force[a_:a_ + n_].sum() for a_, n_ in zip(adr, rows, strict=True)])
                fn[adr < 0] = 0.0
                rot = d.xmat[self._ankle_body[k]].reshape(-1, 3, 3)  # ankle -> world
                fz = np.abs(fn * np.einsum("ni,ni->n", c.frame[sel, :3], rot[:, :, 2]))
                pts = np.einsum("nij,ni->nj", rot, c.pos[sel] - d.xpos[self._ankle_body[k]])
                fx = self._fsr_x[k]
                u = np.clip((pts[:, 0] - fx[:, 1]) / (fx[:, 0] - fx[:, 1]), 0.0, 1.0)
                fy = self._fsr_y[k]
                v = np.clip((pts[:, 1] - fy[:, 1]) / (fy[:, 0] - fy[:, 1]), 0.0, 1.0)
                out = np.zeros((2 * nr, 4))
                np.add.at(out, k, np.stack([fz * u * v, fz * u * (1 - v), fz * (1 - u) * v, fz * (1 - u) * (1 - v)], 1))
                for i in range(nr):
                    fsr[i] = {"L": out[2 * i], "R": out[2 * i + 1]}
            ra, rb = self._robot_of_geom[g1], self._robot_of_geom[g2]
            hit = (ra >= 0) & (rb >= 0) & (ra != rb)
            for a_, b_ in zip(ra[hit], rb[hit], strict=True):
                pairs.add((int(min(a_, b_)), int(max(a_, b_))))
        self._fsr, self._pairs = fsr, pairs

    def robot_pairs_in_contact(self) -> set[tuple[int, int]]:
        """Pairs (i, j) of robots whose collision geoms touch in the current state."""
        self._scan_contacts()
        return set(self._pairs)

    def _build_geom_maps(self) -> None:
        m = self.model
        self._sole_of_geom = np.full(m.ngeom, -1, dtype=int)
        self._robot_of_geom = np.full(m.ngeom, -1, dtype=int)
        for r in self.robots:
            for side, g in ((0, "left_sole"), (1, "right_sole")):
                self._sole_of_geom[_mj_id(m, mujoco.mjtObj.mjOBJ_GEOM, r.pre + g)] = 2 * r.index + side
            for g in CONTACT_GEOMS + ("left_bumper", "right_bumper"):
                self._robot_of_geom[_mj_id(m, mujoco.mjtObj.mjOBJ_GEOM, r.pre + g)] = r.index
        # per sole key (robot * 2 + side): ankle body, FSR rectangle (front/rear x, left/right y)
        self._ankle_body = np.array([r._ankle[s] for r in self.robots for s in "LR"])
        xy = [r._fsr_xy[s] for r in self.robots for s in "LR"]
        self._fsr_x = np.array([[0.5 * (f[0, 0] + f[1, 0]), 0.5 * (f[2, 0] + f[3, 0])] for f in xy])
        self._fsr_y = np.array([[0.5 * (f[0, 1] + f[2, 1]), 0.5 * (f[1, 1] + f[3, 1])] for f in xy])

    # ------------------------------------------------------------------ ball
    def ball_position(self) -> np.ndarray:
        return self.data.xpos[self._ball_body].copy()

    def set_ball(self, x: float, y: float) -> None:
        d = self.data
        d.qpos[self._ball_qadr:self._ball_qadr + 7] = (x, y, 0.05, 1.0, 0.0, 0.0, 0.0)
        d.qvel[self._ball_dadr:self._ball_dadr + 6] = 0.0
        mujoco.mj_forward(self.model, d)

    def kick_ball(self, vx: float, vy: float) -> None:
        """Give the ball a horizontal velocity [m/s] (a kick; sim-only)."""
        self.data.qvel[self._ball_dadr:self._ball_dadr + 2] = (vx, vy)


def _standing_state(name: str) -> tuple[np.ndarray, float, np.ndarray]:
    """Joint angles, root height and the root offset of a robot standing in `name` at the origin
    (from `SimRobot.place`, so the world starts as the single-robot simulator does)."""
    from naokit.sim.faults import Faults
    from naokit.sim.realism import Realism

    ref = SimRobot(config=SimConfig(sensors=SensorParams.ideal()), faults=Faults.none(), pose=(0.0, 0.0, 0.0),
                   posture=name, realism=Realism("ideal"))
    q = ref.data.qpos[ref._qadr].copy()
    return q, float(ref.data.qpos[2]), ref.data.qpos[0:2].copy()


class WorldRobot:
    """One robot of a `World`, implementing the `Robot` port (see the module docstring)."""

    def __init__(self, world: World, index: int) -> None:
        self.world = world
        self.index = index
        self.pre = prefix(index)
        m = world.model
        self.dt = world.dt
        self._desc = load_description()
        J = mujoco.mjtObj.mjOBJ_JOINT
        self._qadr = np.array([m.jnt_qposadr[_mj_id(m, J, self.pre + n)] for n in JOINT_NAMES])
        self._dadr = np.array([m.jnt_dofadr[_mj_id(m, J, self.pre + n)] for n in JOINT_NAMES])
        root = _mj_id(m, J, self.pre + "root")
        self._root_q = m.jnt_qposadr[root]
        self._root_d = m.jnt_dofadr[root]
        self._act = np.array([_mj_id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, self.pre + n) for n in actuated_joints()])
        self._act_joint = np.array([JOINT_INDEX[n] for n in actuated_joints()])
        self._kp0 = m.actuator_gainprm[self._act, 0].copy()
        self._kv0 = -m.actuator_biasprm[self._act, 2].copy()
        self._torso = _mj_id(m, mujoco.mjtObj.mjOBJ_BODY, self.pre + "torso")
        self._ankle = {s: _mj_id(m, mujoco.mjtObj.mjOBJ_BODY, self.pre + b) for s, b in (("L", "l_ankle"), ("R", "r_ankle"))}
        self._sole_site = {s: _mj_id(m, mujoco.mjtObj.mjOBJ_SITE, self.pre + b) for s, b in (("L", "l_sole"), ("R", "r_sole"))}
        gyro = _mj_id(m, mujoco.mjtObj.mjOBJ_SENSOR, self.pre + "gyro")
        accel = _mj_id(m, mujoco.mjtObj.mjOBJ_SENSOR, self.pre + "accel")
        self._imu_adr = np.concatenate([m.sensor_adr[gyro] + np.arange(3), m.sensor_adr[accel] + np.arange(3)])
        self._fsr_xy = {}
        for s, pfx in (("L", "LFsr"), ("R", "RFsr")):
            self._fsr_xy[s] = np.array([self._desc.frames[f"{pfx}{k}_frame"].transform_to_parent[:2, 3]
                                        for k in ("FL", "FR", "RL", "RR")])
        self._lo, self._hi = self._desc.limits()
        self._vmax = self._desc.velocities()
        self.imu_filter = ImuFilter(SensorParams.ideal())
        self._command = np.zeros(N)
        self._setpoint = np.zeros(N)
        self._stiffness = np.full(N, -1.0)
        self._gyro = np.zeros(3)
        self._acc = np.array([0.0, 0.0, GRAVITY])
        self.leds: dict[str, tuple[float, float, float]] = {}
        self.clamp_warnings = 0

    def place(self, x: float, y: float, yaw: float) -> None:
        """Stand the robot at (x, y, yaw) in the world's starting posture."""
        q, z, off = self.world._stand
        d = self.world.data
        c, s = math.cos(yaw), math.sin(yaw)
        d.qpos[self._root_q:self._root_q + 3] = (x + c * off[0] - s * off[1], y + s * off[0] + c * off[1], z)
        d.qpos[self._root_q + 3:self._root_q + 7] = (math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2))
        d.qvel[self._root_d:self._root_d + 6] = 0.0
        d.qpos[self._qadr] = q
        d.qvel[self._dadr] = 0.0
        self._command = q.copy()
        self._setpoint = q.copy()
        self._apply_stiffness(np.ones(N))

    # ------------------------------------------------------------------ port
    def time(self) -> float:
        return self.world.time()

    def command(self, targets: np.ndarray, stiffness: np.ndarray | None = None) -> None:
        clipped, over = clamp_joint_targets(targets, self._lo, self._hi)
        if over:
            self.clamp_warnings += 1
        clipped[JOINT_INDEX["RHipYawPitch"]] = clipped[JOINT_INDEX["LHipYawPitch"]]
        self._command = clipped
        if stiffness is not None:
            s = np.asarray(stiffness, dtype=float)
            if s.shape != (N,) or np.any(~np.isfinite(s)):
                raise InputError(f"stiffness: expected {N} finite values in [0, 1]")
            self._apply_stiffness(np.clip(s, 0.0, 1.0))

    def _apply_stiffness(self, s: np.ndarray) -> None:
        if np.array_equal(s, self._stiffness):
            return
        self._stiffness = s.copy()
        sa = s[self._act_joint]
        m = self.world.model
        m.actuator_gainprm[self._act, 0] = self._kp0 * sa
        m.actuator_biasprm[self._act, 1] = -self._kp0 * sa
        m.actuator_biasprm[self._act, 2] = -self._kv0 * sa

    def step(self, cycles: int = 1) -> None:
        """Advance the shared world (all robots) by `cycles` control cycles - unless a
        multi-robot loop owns the stepping (`World.loop_owned`), then nothing happens here."""
        if not self.world.loop_owned:
            self.world.step(cycles)

    def _before_cycle(self) -> None:
        lim = self._vmax * self.dt
        self._setpoint += np.clip(self._command - self._setpoint, -lim, lim)
        self.world.data.ctrl[self._act] = self._setpoint[self._act_joint]

    def _after_cycle(self, imu: np.ndarray, reset: bool = False) -> None:
        self._gyro = imu[:3].copy()
        self._acc = imu[3:6].copy()
        if reset:
            self.imu_filter.reset(*ImuFilter.tilt_from_accel(self._acc))
        else:
            self.imu_filter.update(self._gyro, self._acc, self.dt)

    def joint_angles(self) -> np.ndarray:
        q = self.world.data.qpos[self._qadr].copy()
        q[JOINT_INDEX["RHipYawPitch"]] = q[JOINT_INDEX["LHipYawPitch"]]
        return q

    def currents(self) -> np.ndarray:
        return np.zeros(N)

    def temperatures(self) -> np.ndarray:
        return np.full(N, 25.0)

    def imu(self) -> ImuReading:
        return ImuReading(self._gyro.copy(), self._acc.copy(), float(self.imu_filter.angle_x),
                          float(self.imu_filter.angle_y))

    def fsr(self) -> FsrReading:
        self.world._scan_contacts()
        f = self.world._fsr[self.index]
        return FsrReading(f["L"].copy(), f["R"].copy())

    def buttons(self) -> Buttons:
        return Buttons(*(False,) * 8)

    def set_leds(self, name: str, rgb: tuple[float, float, float]) -> None:
        self.leds[name] = tuple(float(v) for v in rgb)

    # ------------------------------------------------------------------ ground truth (sim-only)
    def robot_pose_2d(self) -> tuple[float, float, float]:
        d = self.world.data
        mid = 0.5 * (d.site_xpos[self._sole_site["L"]] + d.site_xpos[self._sole_site["R"]])
        r = d.xmat[self._torso]
        return float(mid[0]), float(mid[1]), float(math.atan2(r[3], r[0]))

    def torso_position(self) -> np.ndarray:
        return self.world.data.xpos[self._torso].copy()

    def torso_tilt(self) -> float:
        return float(math.acos(np.clip(self.world.data.xmat[self._torso][8], -1.0, 1.0)))

    def fallen(self, height: float = 0.20, tilt: float = math.radians(50.0)) -> bool:
        return float(self.world.data.xpos[self._torso][2]) < height or self.torso_tilt() > tilt
