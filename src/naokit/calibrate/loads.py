"""The knee-bend patterns from the soles' load (FSR) in the bent-knee template (naokit, beyond
the report).

Physics. In the torso-clamped template with the knees bent, an encoder error along a leg's
knee-bend pattern (hip pitch -a, knee +2a, ankle pitch -a) changes that leg's length (about
50 mm/rad of knee at 60 deg) but not the torso's orientation: the pitch angles' sum, which is
the torso pitch over a flat foot, is unchanged. The IMU therefore cannot see the pattern in any
posture with the soles flat; what changes is how the robot's weight is shared between the two
soles and the torso clamp. A leg that is too short lifts its sole off the floor (day robot 35:
its left leg 2.6 deg short along the pattern, left sole 0.1 N, right 45 N, before the sweep);
both legs too short hand the whole weight to the torso clamp.

The soles' loads are read by the FSRs, whose per-sensor gain errors (6 %) and the robot's other
variation make a load LEVEL a poor measurement (a few newtons between robots, i.e. most of a
degree). The points where a sole's load falls to nothing are gain-free. This module finds them:

1. `load_both_soles`: the template posture adapted before any sweep until both soles carry load
   (steps along the two legs' opposite pattern, both signs, at most `max_shift`) - a robot
   within the factory spread is never refused for an unloaded sole;
2. the opposite pattern (left leg longer, right shorter): from the loaded point, step each way
   until a sole unloads and bisect both edges; the window's middle, compared with the middle a
   calibrated reference robot shows in the same template, is the robot's opposite error;
3. the common pattern (both legs shorter together): step the way the summed load falls until
   both soles are unloaded (the clamp carries the robot) and bisect that edge; compared with the
   reference robot's edge, the common error.

`load_edges(template, start)` returns the edges of the robot in `template` from the offsets
`start`; `corrected(start, robot_edges, reference_edges)` moves `start` so that the robot's edges
sit where a calibrated reference robot's do (its edges: `load_edges` with zero offsets).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from naokit.calibrate.procedures import LEG_MOTORS, Template, knee_bend_patterns, with_mirror
from naokit.errors import SafetyStop

UNLOADED_N = 2.0  # [N] a sole "unloaded" below this (its 4 FSRs summed; the robot weighs ~50 N)
LOADED_N = 5.0  # [N] both soles at least this before the sweeps start
STEP = math.radians(0.5)  # [rad] outward steps before a bisection
TOLERANCE = math.radians(0.02)  # [rad] bisection stops here
MAX_SHIFT = math.radians(4.0)  # [rad] the posture adaptation searches this far
MAX_COMMON = math.radians(14.0)  # [rad] the common edge is searched this far
SETTLE_S, AVERAGE_S = 0.6, 0.2


def directions() -> dict[str, dict[str, float]]:
    """The two legs' knee-bend patterns combined: `opposite` (u_L - u_R)/sqrt 2 and `common`
    (u_L + u_R)/sqrt 2, unit length over the 11 offsets."""
    p = knee_bend_patterns()
    uL, uR = p["LKneeBend"], p["RKneeBend"]
    r = 1.0 / math.sqrt(2.0)
    return {"opposite": {**{j: r * w for j, w in uL.items()}, **{j: -r * w for j, w in uR.items()}},
            "common": {**{j: r * w for j, w in uL.items()}, **{j: r * w for j, w in uR.items()}}}


@dataclass
class LoadEdges:
    """Where the soles unload, along the opposite and common patterns [rad], relative to `start`."""

    start: dict[str, float]
    shift: float = 0.0  # [rad] opposite shift that loaded both soles before the sweeps
    opposite: tuple[float, float] = (math.nan, math.nan)  # (edge where the first sole unloads, the other)
    common: float = math.nan
    evaluations: int = 0
    log: list[tuple[float, float, float, float]] = field(default_factory=list)  # (opposite, common, F_L, F_R)
    loads_unadapted: tuple[float, float] = (math.nan, math.nan)  # [N] (left, right) in the template as given
    loads_adapted: tuple[float, float] = (math.nan, math.nan)  # [N] after the adaptation (`shift`)

    @property
    def middle(self) -> float:
        return 0.5 * (self.opposite[0] + self.opposite[1])

    def to_json(self) -> dict:
        """JSON-safe: a figure not measured (NaN, e.g. the loads before an adaptation that was not
        needed) is null."""
        def num(v: float, deg: bool = True):
            return (math.degrees(v) if deg else float(v)) if math.isfinite(v) else None

        return {"shift_deg": num(self.shift), "opposite_edges_deg": [num(v) for v in self.opposite],
                "opposite_middle_deg": num(self.middle), "common_edge_deg": num(self.common),
                "evaluations": self.evaluations, "loads_unadapted_N": [num(v, False) for v in self.loads_unadapted],
                "loads_adapted_N": [num(v, False) for v in self.loads_adapted]}


class _Loads:
    def __init__(self, template: Template, start: dict[str, float], edges: LoadEdges) -> None:
        self.t, self.start, self.e = template, start, edges
        self.u = directions()

    def offsets(self, opp: float, com: float) -> dict[str, float]:
        o = {j: float(self.start.get(j, 0.0)) for j in LEG_MOTORS}
        for name, s in (("opposite", opp), ("common", com)):
            for j, w in self.u[name].items():
                o[j] += w * s
        return o

    def __call__(self, opp: float, com: float) -> tuple[float, float]:
        """The mean sole loads (left, right) [N] with the offsets moved by (opp, com)."""
        t = self.t
        t.apply(self.offsets(opp, com))
        t.hold(SETTLE_S)
        n = max(1, int(round(AVERAGE_S / t.robot.dt)))
        fl = fr = 0.0
        for _ in range(n):
            t.hold(t.robot.dt)
            f = t.robot.fsr()
            fl += float(np.sum(f.left))
            fr += float(np.sum(f.right))
        fl, fr = fl / n, fr / n
        if not (math.isfinite(fl) and math.isfinite(fr)):
            raise SafetyStop("FSR readings are missing or NaN - calibration stopped")
        self.e.evaluations += 1
        self.e.log.append((opp, com, fl, fr))
        return fl, fr


def _bisect(inside, a: float, b: float) -> float:
    """`inside(a)` True, `inside(b)` False: the boundary between them to TOLERANCE."""
    while abs(b - a) > TOLERANCE:
        m = 0.5 * (a + b)
        a, b = (m, b) if inside(m) else (a, m)
    return 0.5 * (a + b)


def load_both_soles(loads: _Loads) -> float:
    """The opposite shift (0, +-STEP, +-2 STEP, ... up to MAX_SHIFT) at which both soles carry
    at least LOADED_N; NotInTemplate-like SafetyStop if none does (the robot is not in the template)."""
    from naokit.calibrate.procedures import NotInTemplate

    k = 0
    while k * STEP <= MAX_SHIFT + 1e-12:
        for s in ((0.0,) if k == 0 else (k * STEP, -k * STEP)):
            fl, fr = loads(s, 0.0)
            if k == 0:
                loads.e.loads_unadapted = (fl, fr)
            if min(fl, fr) >= LOADED_N:
                loads.e.loads_adapted = (fl, fr)
                return s
        k += 1
    raise NotInTemplate(f"no posture within +-{math.degrees(MAX_SHIFT):.1f} deg along the legs' opposite knee-bend "
                        f"pattern loads both soles (last FSR left {fl:.1f} N, right {fr:.1f} N) - the robot is not "
                        "standing in the template")


def load_edges(template: Template, start: dict[str, float]) -> LoadEdges:
    """The edges of `template`'s robot from offsets `start` (module docstring, steps 1-3)."""
    e = LoadEdges(dict(start))
    loads = _Loads(template, start, e)
    e.shift = s0 = load_both_soles(loads)

    def both(opp: float, com: float = 0.0) -> bool:
        return min(loads(opp, com)) >= UNLOADED_N

    edges = []
    for sign in (1.0, -1.0):
        a = s0
        b = a + sign * STEP
        while both(b):
            a, b = b, b + sign * STEP
            if abs(b - s0) > 2 * MAX_SHIFT + MAX_COMMON:
                raise SafetyStop("the soles stay loaded along the opposite knee-bend pattern - the template does not clamp")
        edges.append(_bisect(both, a, b))
    e.opposite = (edges[0], edges[1])
    mid = e.middle

    # the common edge: the direction in which the summed load falls
    up, down = sum(loads(mid, STEP)), sum(loads(mid, -STEP))
    sign = 1.0 if up < down else -1.0

    def any_loaded(com: float) -> bool:
        return max(loads(mid, com)) >= UNLOADED_N

    a, b = 0.0, sign * 2 * STEP
    while any_loaded(b):
        a, b = b, b + sign * 2 * STEP
        if abs(b) > MAX_COMMON:
            raise SafetyStop(f"the soles stay loaded {math.degrees(MAX_COMMON):.0f} deg along the legs' common "
                             "knee-bend pattern - the torso clamp does not hold the robot")
    e.common = _bisect(any_loaded, a, b)
    return e


def corrected(start: dict[str, float], robot: LoadEdges, reference: LoadEdges) -> dict[str, float]:
    """`start` moved so that the robot's edges sit where the calibrated reference's do:
    the reference (offsets zero, the truth of a calibrated robot) unloads at `reference.*`, this
    robot at `start + robot.*`, so its errors along the patterns are the differences."""
    u = directions()
    out = {j: float(start.get(j, 0.0)) for j in LEG_MOTORS}
    for name, s in (("opposite", robot.middle - reference.middle), ("common", robot.common - reference.common)):
        for j, w in u[name].items():
            out[j] += w * s
    return with_mirror(out)
