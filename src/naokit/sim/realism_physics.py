"""Physical causes of run-to-run variation of the simulated NAO (the `realistic` profile).

`configure(config, realism)` picks the sensor model; `Variation(robot)` holds every other
source and is called by `SimRobot` once per control cycle (`before_cycle` adds to the servo
targets, `after_cycle` updates friction, battery and floor). Under `ideal` there is no
`Variation` and the simulator is exactly today's. Every draw comes from the robot's seed
(`numpy` streams `[seed, 20 + k]`), so a run is reproducible and two seeds are two runs.
What is drawn per run is drawn once at construction; `place()` keeps it (the same robot on
the same floor), a new `SimRobot` with another seed is the next run.

Sources, their model and their magnitude (a citation where one exists, else the assumption):

backlash - joint play under walking loads
    The NAO's gear trains have play, and it grows with use; the joint position sensors sit on
    the joint and see most of it, but the servo cannot keep the joint from moving inside it
    (B-Human wiki, "Joint Analysis - Joint Play", wiki.b-human.de/master/joint-analysis/:
    knee and ankle joints of the support leg move inside their play while walking). Model:
    the joint sits on the loaded flank of its gap, `-(b/2) tanh(tau / tau_b)` from where the
    servo puts it (tau = the servo torque of the last cycle, tau_b = 0.3 N m), reached with a
    first-order lag of 0.25 per 10 ms cycle (the motor needs tens of ms to cross the gap; the
    lag also keeps the servo loop stable), so every load reversal of a step moves it through
    the play. Play width `b` per leg joint and run
    ~ U(0.2, 1.0) deg, per arm/head joint U(0.2, 0.6) deg. ASSUMPTION: the wiki shows the
    effect but gives no width; 0.2-1 deg spans a new to a well-used robot (a 1 deg play at the
    hip moves a foot by ~3.5 mm).
friction - gear friction varying with temperature
    Coulomb friction (MuJoCo frictionloss) on every joint: tau_f = k_run * tau_f0 *
    (1 - 0.008 / K * (T - 25 degC)), clipped to [0.5, 1.5] tau_f0, with T the simulated motor
    temperature (`ThermalModel`). tau_f0 = the no-load current times the torque constant and
    gear ratio (`SensorParams.i_friction * k_t * gear`, 0.05 N m at a leg joint); k_run ~
    U(0.7, 1.3) per joint and run; the motor temperatures are the per-run thermal state (see
    `temperature`). ASSUMPTIONS: the gear grease gets thinner as it warms (~30 %
    less friction from 25 to 65 degC, a typical figure for greased spur gearheads); the
    unit-to-unit spread of gearhead efficiency is taken as +-30 %.
battery - torque sag with battery voltage
    The servo's PWM duty becomes torque in proportion to the supply voltage, so kp, kv and the
    torque limit scale with V / V_ref. NAO battery: Li-ion, 21.6 V / 2.25 Ah nominal, 25.2 V
    at full charge (max charge voltage), 48.6 Wh, ~90 min of normal use (Aldebaran, "NAO -
    Battery", doc.aldebaran.com/2-1/family/robots/battery_robot.html), i.e. 6 cells in series
    and ~32 W / 1.5 A on average. Per run the state of charge ~ U(0.25, 1.0); open-circuit
    voltage 6 * (3.55 + 0.65 SoC) V (25.2 V full); sag R_int * I with I = 1.0 A (head computer
    and boards) + the motors' electrical power sum(R I_m^2) / V; R_int = 0.25 Ohm; V_ref =
    6 * 3.85 V = 23.1 V (the open-circuit voltage near half charge, where the ideal model's
    gains are taken to hold), so the servos are 4-9 % stiffer on a full battery and down to
    ~6 % softer on a low one. ASSUMPTIONS: the linear open-circuit curve, R_int, the 1 A base
    load, no voltage compensation in the motor boards.
floor - artificial turf
    SPL fields are artificial turf (pile 8-12 mm, the issue's figure; RoboCup SPL rules ask for
    green carpet/turf). Per run the sole/turf friction coefficient is mu_run ~ U(0.8, 1.1)
    (the ideal model: 1.0) and the contact time constant (MuJoCo solref, compliance of the
    pile) ~ U(0.016, 0.03) s (ideal: 0.02 s); both vary over the field as a smooth random
    field (six random plane waves, wavelengths 0.5-3 m) of +-8 % (friction) and +-15 %
    (compliance) std, evaluated under each foot every cycle. ASSUMPTIONS: no measured NAO
    sole-on-turf friction is published; the ranges span worn vs new pile and brushed vs flat.
placement - small differences in foot placement
    Each time a foot lifts off (sole more than 4 mm above the floor), that leg's servo targets
    get a fresh small offset (HipRoll, HipPitch, AnklePitch, AnkleRoll sigma 0.2 deg; the foot
    yaw through the shared HipYawPitch motor sigma 0.1 deg) that lasts until the next
    lift-off, so the foot lands a few millimetres and a fraction of a degree from where the
    engine put it. ASSUMPTION: the magnitude (a foot lands within ~1-2 mm and ~0.2 deg of its
    planned pose) is of the order of the encoder resolution (0.09 deg) times the leg length
    and of a turf blade's deflection; no published figure.
temperature - per-run motor temperatures and what they do to the servo
    Thermal state: every motor starts a run at its own U(25, 55) degC (a robot fresh from the
    box or after a half; `ThermalModel` then heats it with the current), drawn whenever
    `friction` or `temperature` is on (stream [seed, 40]). Effect (`temperature`): the motor
    board drives a PWM voltage, so torque per unit of position error goes as k_t / R: the
    copper winding's resistance rises 0.393 %/K (the temperature coefficient of copper), the
    magnets' flux falls 0.12 %/K (reversible remanence coefficient of sintered NdFeB), so kp,
    kv and the torque limit scale with (1 - 0.0012 dT) / (1 + 0.00393 dT), dT = T - 30 degC
    (the ideal model's motor temperature) - 14 % softer at 55 degC. ASSUMPTIONS: NdFeB magnets
    (the NAO's motor data sheets are not published), no temperature compensation in the boards.
stance - the robot is set down a little differently every run
    At every `place()` the leg joints start N(0, 0.5 deg) (HipRoll, HipPitch, KneePitch,
    AnklePitch, AnkleRoll) and N(0, 0.3 deg) (HipYawPitch) from the posture; the servos then
    pull them to the commanded posture while friction holds the feet, so each run starts from
    a slightly different stance (foot yaw, width, torso lean). ASSUMPTION: a robot put down
    by hand or settling from a stand-up; no published figure (0.5 deg ~ 2 mm at the foot).
soles - left and right sole friction differ per run
    Each sole's friction is multiplied per run by U(0.9, 1.1) (worn or new rubber, dust),
    independently for the two feet, so one foot slips a little more than the other.
    ASSUMPTION: no published NAO sole friction figure; +-10 % spans clean vs dusty rubber.
nap - turf pile direction
    Artificial turf pile leans (the nap); a sole sliding against it meets more friction than
    one sliding with it. Per run a nap direction phi ~ U(0, 2 pi) over the field; a sole whose
    horizontal speed exceeds 5 mm/s gets friction x (1 + 0.1 cos(direction of motion - phi)),
    a resting sole x 1. ASSUMPTION: +-10 % with/against the nap; no published robot-sole figure.
sensors - see `naokit.sim.sensors` (`SensorParams.realistic`, figures and sources).
"""

from __future__ import annotations

import dataclasses
import math

import mujoco
import numpy as np

from naokit.robot.port import JOINT_INDEX, JOINT_NAMES
from naokit.sim.realism import PHYSICAL, Realism
from naokit.sim.sensors import SensorParams

N = len(JOINT_NAMES)
LEG = np.array([n[1:4] in ("Hip", "Kne", "Ank") for n in JOINT_NAMES])
BACKLASH_LEG_DEG = (0.2, 1.0)
BACKLASH_OTHER_DEG = (0.2, 0.6)
BACKLASH_TORQUE = 0.3  # [N m]
BACKLASH_RATE = 0.25  # per cycle: the joint crosses its gap in ~40 ms (motor inertia, stable servo loop)
FRICTION_RUN = (0.7, 1.3)
FRICTION_TEMP_COEFF = 0.008  # [1/K]
MOTOR_START_C = (25.0, 55.0)
SOC_RANGE = (0.25, 1.0)
CELLS = 6
V_REF = CELLS * 3.85
R_INT = 0.25  # [Ohm]
BASE_LOAD_A = 1.0
FLOOR_MU = (0.8, 1.1)
FLOOR_TIMECONST = (0.016, 0.03)
FLOOR_MU_SPATIAL = 0.08
FLOOR_TC_SPATIAL = 0.15
LIFTOFF_M = 0.004
PLACEMENT_SIGMA_DEG = {"HipRoll": 0.2, "HipPitch": 0.2, "AnklePitch": 0.2, "AnkleRoll": 0.2}
PLACEMENT_YAW_SIGMA_DEG = 0.1
ALPHA_COPPER = 0.00393  # [1/K] winding resistance
ALPHA_MAGNET = -0.0012  # [1/K] NdFeB remanence (ASSUMED magnet type)
STANCE_SIGMA_DEG = {"HipRoll": 0.5, "HipPitch": 0.5, "KneePitch": 0.5, "AnklePitch": 0.5, "AnkleRoll": 0.5}
STANCE_YAW_SIGMA_DEG = 0.3
SOLE_FRICTION = (0.9, 1.1)
NAP_AMPLITUDE = 0.1
NAP_MIN_SPEED = 0.005  # [m/s]


def configure(config, realism: Realism):
    """`config` with the sensor model of `realism` (unchanged under ideal with noise x1)."""
    if realism.is_ideal:
        return config
    base = SensorParams.realistic() if realism.enabled("sensors") else config.sensors
    sensors = base.scaled(realism.noise_scale) if realism.noise_scale != 1.0 else base
    return dataclasses.replace(config, sensors=sensors)


class SmoothField:
    """A seeded smooth random field over the floor with zero mean and unit std."""

    def __init__(self, rng: np.random.Generator, waves: int = 6, wavelengths=(0.5, 3.0)) -> None:
        lam = rng.uniform(*wavelengths, waves)
        ang = rng.uniform(0.0, 2 * math.pi, waves)
        self.k = (2 * math.pi / lam)[:, None] * np.stack([np.cos(ang), np.sin(ang)], axis=1)
        self.phase = rng.uniform(0.0, 2 * math.pi, waves)
        self.norm = math.sqrt(2.0 / waves)

    def __call__(self, x: float, y: float) -> float:
        return float(self.norm * np.cos(self.k @ np.array([x, y]) + self.phase).sum())


def make_variation(robot):
    """The `Variation` of a robot, or None when no physical source is on."""
    r = robot.realism
    if not any(r.enabled(s) for s in PHYSICAL):
        return None
    return Variation(robot)


def temperature_gain(t_c: np.ndarray, t_ref: float) -> np.ndarray:
    """Servo torque per PWM duty at motor temperature `t_c` relative to `t_ref`: k_t(T) / R(T)."""
    dt = np.asarray(t_c, dtype=float) - t_ref
    return (1.0 + ALPHA_MAGNET * dt) / (1.0 + ALPHA_COPPER * dt)


class Variation:
    """Per-run draws and per-cycle updates of the physical sources (see the module docstring)."""

    def __init__(self, robot) -> None:
        r = robot.realism
        self.on = {s: r.enabled(s) for s in PHYSICAL}
        m = robot.model
        seed = robot.seed
        rngs = {s: np.random.default_rng([seed, 20 + k]) for k, s in enumerate(self.on)}
        if self.on["friction"] or self.on["temperature"]:  # the per-run thermal state
            robot.thermal.temperature[:] = np.random.default_rng([seed, 40]).uniform(*MOTOR_START_C, N)
        self.rng_stance = rngs["stance"]
        self.t_ref = robot.config.sensors.initial_c
        self.batt_scale = 1.0
        self.temp_scale = np.ones(N)
        self._force0 = m.actuator_forcerange.copy()
        self.rng_place = rngs["placement"]
        self.shift = np.zeros(N)
        # backlash
        self.play = np.zeros(N)
        self.play_shift = np.zeros(N)
        if self.on["backlash"]:
            lo = np.where(LEG, BACKLASH_LEG_DEG[0], BACKLASH_OTHER_DEG[0])
            hi = np.where(LEG, BACKLASH_LEG_DEG[1], BACKLASH_OTHER_DEG[1])
            self.play = np.radians(rngs["backlash"].uniform(lo, hi))
            self.play[JOINT_INDEX["RHipYawPitch"]] = self.play[JOINT_INDEX["LHipYawPitch"]]
        # friction
        self.f0 = np.zeros(N)
        if self.on["friction"]:
            rng = rngs["friction"]
            sp = robot.config.sensors
            nominal = sp.i_friction * robot._k_t * robot._gears
            self.f0 = nominal * rng.uniform(*FRICTION_RUN, N)
            self._apply_friction(robot)
        # battery
        self.soc = None
        self.voltage = V_REF
        if self.on["battery"]:
            self.soc = float(rngs["battery"].uniform(*SOC_RANGE))
            self.v_open = CELLS * (3.55 + 0.65 * self.soc)
            self.voltage = self.v_open
            self.batt_scale = (self.v_open - R_INT * BASE_LOAD_A) / V_REF
        if self.on["battery"] or self.on["temperature"]:
            self._apply_servo(robot)
        # floor, soles, nap: the sole's friction/solref decide its floor contacts
        self.floor = self.on["floor"] or self.on["soles"] or self.on["nap"]
        self.sole_geoms, self.mu0, self.tc0 = {}, {}, {}
        if self.floor:
            for side, g in (("L", "left_sole"), ("R", "right_sole")):
                gid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, g)
                if gid >= 0:
                    self.sole_geoms[side] = gid
                    self.mu0[side], self.tc0[side] = float(m.geom_friction[gid, 0]), float(m.geom_solref[gid, 0])
                    m.geom_priority[gid] = 1
        if self.on["floor"]:
            rng = rngs["floor"]
            self.mu_run = float(rng.uniform(*FLOOR_MU))
            self.tc_run = float(rng.uniform(*FLOOR_TIMECONST))
            self.mu_field = SmoothField(rng)
            self.tc_field = SmoothField(rng)
        self.sole_k = {"L": 1.0, "R": 1.0}
        if self.on["soles"]:
            k = rngs["soles"].uniform(*SOLE_FRICTION, 2)
            self.sole_k = {"L": float(k[0]), "R": float(k[1])}
        self.nap_dir = float(rngs["nap"].uniform(0.0, 2 * math.pi)) if self.on["nap"] else None
        self._vel = np.zeros(6)
        if self.floor:
            self._apply_floor(robot)
        # placement
        self.swing = {"L": False, "R": False}
        self.place_offset = np.zeros(N)

    # ------------------------------------------------------------------ hooks
    def before_cycle(self, robot) -> None:
        """Add play and placement offsets to the servo targets (after SimRobot set them)."""
        shift = np.zeros(N)
        if self.on["backlash"]:
            tau = robot._joint_torques()
            goal = -0.5 * self.play * np.tanh(tau / BACKLASH_TORQUE)
            self.play_shift += BACKLASH_RATE * (goal - self.play_shift)
            shift += self.play_shift
        if self.on["placement"]:
            self._update_placement(robot)
            shift += self.place_offset
        shift[JOINT_INDEX["RHipYawPitch"]] = shift[JOINT_INDEX["LHipYawPitch"]]
        self.shift = shift
        robot.data.ctrl[:] += shift[robot._act_joint]

    def after_cycle(self, robot, dt: float) -> None:
        if self.on["friction"]:
            self._apply_friction(robot)
        if self.on["battery"]:
            cur = robot._current_clean
            motors = float(np.sum(robot.config.sensors.resistance * cur**2)) if cur is not None else 0.0
            load = BASE_LOAD_A + motors / max(self.voltage, 1.0)
            self.voltage = self.v_open - R_INT * load
            self.batt_scale = self.voltage / V_REF
        if self.on["battery"] or self.on["temperature"]:
            self._apply_servo(robot)
        if self.floor:
            self._apply_floor(robot)

    # ------------------------------------------------------------------ sources
    def _apply_friction(self, robot) -> None:
        t = robot.thermal.temperature
        k = np.clip(1.0 - FRICTION_TEMP_COEFF * (t - 25.0), 0.5, 1.5)
        f = self.f0 * k
        robot.model.dof_frictionloss[robot._dadr] = f

    def _apply_servo(self, robot) -> None:
        """kp, kv and torque limit x (battery voltage / V_REF) x (k_t / R at the motor temperature)."""
        s = self.batt_scale
        if self.on["temperature"]:
            self.temp_scale = temperature_gain(robot.thermal.temperature, self.t_ref)
            s = s * self.temp_scale[robot._act_joint]
        robot._set_servo_scale(s)
        robot.model.actuator_forcerange[:] = self._force0 * np.reshape(s, (-1, 1))

    def stance(self, q: np.ndarray) -> np.ndarray:
        """The initial joint angles of a placement, set down a little off `q` (source `stance`)."""
        if not self.on["stance"]:
            return q
        q = q.copy()
        for pre in ("L", "R"):
            for j, sig in STANCE_SIGMA_DEG.items():
                q[JOINT_INDEX[pre + j]] += math.radians(self.rng_stance.normal(0.0, sig))
        q[JOINT_INDEX["LHipYawPitch"]] += math.radians(self.rng_stance.normal(0.0, STANCE_YAW_SIGMA_DEG))
        return q

    def _apply_floor(self, robot) -> None:
        m, d = robot.model, robot.data
        for side, gid in self.sole_geoms.items():
            x, y = d.geom_xpos[gid][:2]
            mu, tc = self.mu0[side], self.tc0[side]
            if self.on["floor"]:
                mu = self.mu_run * (1.0 + FLOOR_MU_SPATIAL * self.mu_field(x, y))
                tc = self.tc_run * (1.0 + FLOOR_TC_SPATIAL * self.tc_field(x, y))
            mu *= self.sole_k[side]
            if self.nap_dir is not None:
                mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_GEOM, gid, self._vel, 0)
                vx, vy = self._vel[3], self._vel[4]
                if math.hypot(vx, vy) > NAP_MIN_SPEED:
                    mu *= 1.0 + NAP_AMPLITUDE * math.cos(math.atan2(vy, vx) - self.nap_dir)
            m.geom_friction[gid, 0] = max(0.05, mu)
            m.geom_solref[gid, 0] = max(2.5 * m.opt.timestep, tc)

    def _update_placement(self, robot) -> None:
        d = robot.data
        for side in ("L", "R"):
            z = float(d.site_xpos[robot._sole_site[side]][2])
            up = z > LIFTOFF_M
            if up and not self.swing[side]:
                pre = side
                for j, sig in PLACEMENT_SIGMA_DEG.items():
                    self.place_offset[JOINT_INDEX[pre + j]] = math.radians(self.rng_place.normal(0.0, sig))
                yaw = math.radians(self.rng_place.normal(0.0, PLACEMENT_YAW_SIGMA_DEG))
                self.place_offset[JOINT_INDEX["LHipYawPitch"]] = yaw
            self.swing[side] = up

    def to_json(self) -> dict:
        out: dict = {}
        if self.on["backlash"]:
            out["play_deg_leg_mean"] = round(float(np.degrees(self.play[LEG]).mean()), 3)
        if self.on["battery"]:
            out["state_of_charge"] = round(self.soc, 3)
        if self.on["floor"]:
            out["floor_mu"] = round(self.mu_run, 3)
            out["floor_timeconst_s"] = round(self.tc_run, 4)
        if self.on["soles"]:
            out["sole_friction_factor"] = {k: round(v, 3) for k, v in self.sole_k.items()}
        if self.nap_dir is not None:
            out["nap_direction_deg"] = round(math.degrees(self.nap_dir), 1)
        return out
