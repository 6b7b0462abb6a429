"""Swing timing: the swing leg moves along its planned path no faster than its joints can.

Why: at 350-400 mm/s the planned swing (gait + leg IK) asks the swing leg's pitch joints for
1.5-1.9 x their URDF velocity limit (6.4 rad/s) for most of the swing. Each servo then saturates
on its own: on the traced trips the hip fell 17-23 deg behind its command while the knee and
ankle followed theirs, so the foot left its path, pitched toe-down and caught the floor
(docs/walk.md, "Why 400 mm/s falls"). A servo cannot be made faster, but the lag can be made
*coordinated*: if the command never asks a joint for more than it can do, the servos track it,
and the foot stays on the planned path (the path's clearance over the floor is kept) - it only
gets there later.

The law (a time-scaling of the swing, every control cycle of a step): the swing foot has its own
path parameter tau (the single-support fraction of the gait's swing path, `Gait.swing_pose`),
which chases the gait's fraction f (1 once the plan's single support is over). With q0 = the
joints (IK) with the swing foot at tau and q1 = at f, the command is q0 + a (q1 - q0) and tau
advances by a (f - tau), a in [0, 1] the largest value that keeps every swing-leg joint's change
against the previous command within `limit` x its velocity limit x dt (`feasible_fraction`; if
the body's own motion already asks for more, the a with the smallest excess). Behind the plan,
the foot catches up where its joints are fast; it lands late by what it could not catch up
(`overrun`), which the double support absorbs. Steps with an early touch-down or a capture-step
redirect (push recovery) keep the gait's own swing.
"""

from __future__ import annotations

import numpy as np

from naokit.robot.port import JOINT_INDEX
from naokit.walk.footsteps import LEFT

_LEG = ("HipYawPitch", "HipRoll", "HipPitch", "KneePitch", "AnklePitch", "AnkleRoll")
_JOIN_BEFORE = 0.2  # a step is timed only if the timing sees it before this fraction of its swing
_GRID = np.linspace(0.0, 1.0, 41)


def feasible_fraction(base: np.ndarray, delta: np.ndarray, limit: np.ndarray) -> float:
    """The largest a in [0, 1] with |base + a delta| <= limit for every element; if there is
    none, the a in [0, 1] with the smallest max(|base + a delta| / limit) (the larger one on ties)."""
    base, delta, limit = (np.asarray(v, dtype=float) for v in (base, delta, limit))
    lo, hi = 0.0, 1.0
    for b, d, lim in zip(base, delta, limit, strict=True):
        if abs(d) < 1e-15:
            if abs(b) > lim:
                lo, hi = 1.0, 0.0
            continue
        a0, a1 = sorted(((-lim - b) / d, (lim - b) / d))
        lo, hi = max(lo, a0), min(hi, a1)
    if lo <= hi:
        return float(hi)
    excess = np.max(np.abs(base[None, :] + _GRID[:, None] * delta[None, :]) / limit[None, :], axis=1)
    best = np.flatnonzero(excess <= excess.min() + 1e-12)
    return float(_GRID[best[-1]])


class SwingTiming:
    """The engine's swing time-scaling (see the module docstring); `limit` is the fraction of
    the URDF joint velocity the swing leg's command may use (`gait.swingSpeedLimit`)."""

    def __init__(self, limit: float, vmax: np.ndarray, dt: float):
        self.limit = float(limit)
        self.vmax = np.asarray(vmax, dtype=float)
        self.dt = float(dt)
        self._key: tuple | None = None
        self.tau = 0.0
        self.slowed = 0  # cycles in which the swing went slower than planned
        self.overrun: list[float] = []  # per step: how late the foot landed [s] (0 = on time)
        self._late = 0.0

    def solve(self, engine, torso: np.ndarray, feet: dict[str, np.ndarray], torso_for=None) -> np.ndarray:
        """Joint targets (26,) like `engine._solve(torso, feet, torso_for)`, with the swing foot
        time-scaled to the joint velocity limits."""
        g = engine.gait
        s = g.steps[0] if g.steps and g._start is None else None
        if s is None or s.abort is not None or s.redirect is not None or g.t < s.t_lift - 1e-9:
            self._end_step()
            return engine._solve(torso, feet, torso_for)
        key = (g.steps_taken, s.swing, s.t_lift)
        frac = min(1.0, max(0.0, (g.t - s.t_lift) / max(1e-9, s.t_touch - s.t_lift)))
        if key != self._key:
            self._end_step()
            if frac > _JOIN_BEFORE:  # joined late (timing switched on mid-swing): the plan's swing
                return engine._solve(torso, feet, torso_for)
            self._key, self.tau = key, 0.0
        if self.tau >= 1.0:
            return engine._solve(torso, feet, torso_for)
        f0 = dict(feet)
        f0[s.swing] = g.swing_pose(s, self.tau)
        q0 = engine._solve(torso, f0, torso_for)
        f1 = dict(feet)
        f1[s.swing] = g.swing_pose(s, frac)
        q1 = engine._solve(torso, f1, torso_for)
        pre = "L" if s.swing == LEFT else "R"
        idx = [JOINT_INDEX[pre + j] for j in _LEG if not (j == "HipYawPitch" and pre == "R")]
        a = feasible_fraction((q0 - engine._q_cmd)[idx], (q1 - q0)[idx], self.limit * self.vmax[idx] * self.dt)
        if a < 1.0:
            self.slowed += 1
        self.tau = frac if a >= 1.0 else self.tau + a * (frac - self.tau)
        if frac >= 1.0:
            self._late = g.t - s.t_touch
        return q0 + a * (q1 - q0)

    def _end_step(self) -> None:
        if self._key is not None:
            self.overrun.append(self._late)
        self._key, self._late = None, 0.0
