"""`PlanResult`: what every planner returns (the CLI and the benchmark render it).

A result carries a `status` (OMPL's PlannerStatus, reduced to what naokit's planners can say):

    found          a collision-free path from start to goal
    timeout        the planner's budget ran out (RRT: max_iterations x (max_restarts + 1))
    invalid_start  the start is not a valid state (outside the bounds or inside an obstacle)
    invalid_goal   the goal is not a valid state
    infeasible     an exact planner proved that no path exists (visibility graph)
    local_minimum  the potential field got stuck (or its next step would collide)

`found` is `status is PlanStatus.FOUND`; `message` says the details. A planner never raises for
any of these: a behaviour that asks for an impossible pose learns it from the status. Front
ends that take the poses from a user (`naokit plan rrt`) turn invalid_start / invalid_goal into
an `InputError` with `raise_for_input()`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum

import numpy as np


class PlanStatus(StrEnum):
    FOUND = "found"
    TIMEOUT = "timeout"
    INVALID_START = "invalid_start"
    INVALID_GOAL = "invalid_goal"
    INFEASIBLE = "infeasible"
    LOCAL_MINIMUM = "local_minimum"


@dataclass
class PlanResult:
    """Outcome of one planning call.

    status       - see the module docstring; `found` is status == FOUND
    planner      - "rrt", "rrt_rot", "visgraph" or "potential"
    path         - (m, 3) corner points x [m], y [m], theta [rad] after smoothing (start..goal)
    raw_path     - (r, 3) the planner's own path before smoothing (RRT: the tree branch)
    spline       - (s, 3) samples of the B-spline through `path`, theta = heading
    length_m     - length of `path` [m] (x-y)
    raw_length_m - length of `raw_path` [m]
    iterations   - RRT samples drawn (all restarts) / A* expansions / gradient steps
    restarts     - RRT restarts after maxIterationCounter
    ms           - planning time [ms] (search + smoothing + spline), wall clock
    message      - why it failed, or a note
    tree         - (n, d) RRT nodes, `parents` their parent indices (for drawing)
    spline_free  - the spline samples are valid under the planner's validity checker
    """

    status: PlanStatus
    planner: str
    path: np.ndarray
    raw_path: np.ndarray
    spline: np.ndarray
    length_m: float
    raw_length_m: float
    iterations: int
    restarts: int = 0
    ms: float = 0.0
    message: str = ""
    tree: np.ndarray | None = field(default=None, repr=False)
    parents: np.ndarray | None = field(default=None, repr=False)
    spline_free: bool = True

    @property
    def found(self) -> bool:
        return self.status is PlanStatus.FOUND

    def raise_for_input(self) -> PlanResult:
        """Raise `InputError` (message) if the start or the goal was invalid; else return self."""
        if self.status in (PlanStatus.INVALID_START, PlanStatus.INVALID_GOAL):
            from naokit.errors import InputError

            raise InputError(self.message)
        return self

    def to_json(self) -> dict:
        """The machine-readable form (`naokit plan rrt --json`)."""
        return {
            "status": self.status.value,
            "found": self.found,
            "planner": self.planner,
            "path": np.round(self.path, 4).tolist(),
            "length_m": round(self.length_m, 4),
            "iterations": int(self.iterations),
            "ms": round(self.ms, 3),
            "restarts": int(self.restarts),
            "raw_length_m": round(self.raw_length_m, 4),
            "spline_points": int(len(self.spline)),
            "spline_collision_free": bool(self.spline_free),
            "message": self.message,
        }


def failed(planner: str, status: PlanStatus, start, iterations: int, ms: float, message: str,
           restarts: int = 0) -> PlanResult:
    """A result without a path (`path` holds just the start pose)."""
    s = np.zeros((1, 3))
    st = np.asarray(start, dtype=float).ravel()[:3]
    s[0, : len(st)] = st
    return PlanResult(status, planner, s, s, s, 0.0, 0.0, iterations, restarts, ms, message)


def pose3(p) -> tuple[float, float, float]:
    """A pose (x, y[, theta]) [m, rad] as a 3-tuple (theta 0 when missing)."""
    v = [float(x) for x in np.asarray(p, dtype=float).ravel()]
    return (v[0], v[1], v[2] if len(v) > 2 else 0.0)


def checked_poses(checker, planner: str, start, goal, t0: float) -> tuple[tuple, tuple, PlanResult | None]:
    """(start, goal) as 3-tuples (`pose3`) and the failed result of a planner whose start (checked
    first) or goal is not a valid state of the validity checker (`naokit.plan.validity.point_problem`
    says why), else None."""
    import time

    from naokit.plan.validity import point_problem

    start3, goal3 = pose3(start), pose3(goal)
    for pose, what, st in ((start3, "start", PlanStatus.INVALID_START), (goal3, "goal", PlanStatus.INVALID_GOAL)):
        msg = point_problem(checker, pose, what)
        if msg:
            return start3, goal3, failed(planner, st, start3, 0, (time.perf_counter() - t0) * 1e3, msg)
    return start3, goal3, None
