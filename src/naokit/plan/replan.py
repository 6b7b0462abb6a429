"""What a robot that replans every frame keeps between plans - the caller's state, not the planner's.

- `ObstacleMemory` (the report's minViewDistance): a known obstacle whose edge is closer than
  `min_view_distance` to the robot stays in the plan although perception no longer reports it
  (too close to be seen); once farther away (where perception can see it again) an unreported
  obstacle is dropped. Obstacles within `match_distance` of a perceived one count as seen.
- `WaypointCache` (ERRT, Bruce & Veloso): the previous smoothed path, resampled every
  `max_extension`, plus the goal it was planned for. `RRTPlanner.solve(..., cache=c)` uses it
  and writes the new path into it; it is forgotten when the goal moves more than
  `cache_goal_tolerance`.
- `Replanner`: the two above plus an `RRTPlanner`, over scenes: `replanner.plan(scene)` merges
  the perceived obstacles with the remembered ones, builds the scene's `DiscWorld` validity
  checker and solves with the cache. This is what the behaviour and the benchmark's "rrt" row
  use; a caller with its own world model calls `RRTPlanner.solve` directly.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from naokit.plan.collision import DiscWorld, resample_segments
from naokit.plan.config import PlanConfig
from naokit.plan.result import PlanResult
from naokit.plan.rrt import RRTPlanner
from naokit.plan.scene import Scene


@njit(cache=True, nogil=True)
def _keep_kernel(known, perceived, rx, ry, min_view, match):  # pragma: no cover - compiled
    """Known obstacles to keep: not matched by a perceived one (centre within `match`) and with
    the edge closer than `min_view` to the robot at (rx, ry)."""
    keep = np.empty(known.shape[0], dtype=np.bool_)
    for i in range(known.shape[0]):
        seen = False
        for j in range(perceived.shape[0]):
            if math.hypot(known[i, 0] - perceived[j, 0], known[i, 1] - perceived[j, 1]) < match:
                seen = True
                break
        keep[i] = not seen and math.hypot(known[i, 0] - rx, known[i, 1] - ry) - known[i, 2] < min_view
    return keep


class ObstacleMemory:
    """minViewDistance memory of obstacles (x, y, r) the robot can no longer see (see module doc)."""

    def __init__(self, min_view_distance: float, match_distance: float = 0.3):
        self.min_view_distance = float(min_view_distance)
        self.match_distance = float(match_distance)
        self.known = np.zeros((0, 3))

    def update(self, perceived: np.ndarray, robot_xy) -> np.ndarray:
        """Merge this frame's perceived obstacles with remembered close ones; returns the plan's set."""
        perceived = np.asarray(perceived, dtype=float).reshape(-1, 3)
        k = self.known
        if len(k):
            keep = _keep_kernel(k, np.ascontiguousarray(perceived), float(robot_xy[0]), float(robot_xy[1]),
                                self.min_view_distance, self.match_distance)
            perceived = np.vstack([perceived, k[keep]])
        self.known = perceived
        return perceived

    def clear(self) -> None:
        self.known = np.zeros((0, 3))


class WaypointCache:
    """The previous path as waypoints for the next plan (see module docstring)."""

    def __init__(self, step: float, goal_tolerance: float):
        self.step = float(step)
        self.goal_tolerance = float(goal_tolerance)
        self.waypoints: np.ndarray | None = None  # (m, D) resampled previous path, start excluded
        self.goal: np.ndarray | None = None
        self.prev_path: np.ndarray | None = None  # (c, D) previous smoothed corners

    @classmethod
    def from_config(cls, cfg: PlanConfig) -> WaypointCache:
        return cls(cfg.max_extension, cfg.cache_goal_tolerance)

    def clear(self) -> None:
        self.waypoints = self.goal = self.prev_path = None

    def forget_if_goal_moved(self, goal) -> None:
        g = np.asarray(goal, dtype=float)
        if self.goal is not None and np.hypot(*(g[:2] - self.goal[:2])) > self.goal_tolerance:
            self.clear()

    def update(self, path: np.ndarray, goal) -> None:
        path = np.asarray(path, dtype=float)
        self.waypoints = resample_segments(path, self.step, wrap_heading=True)
        self.goal = np.asarray(goal, dtype=float).copy()
        self.prev_path = path.copy()


class Replanner:
    """RRT + waypoint cache + obstacle memory for replanning on scenes (see module docstring)."""

    def __init__(self, config: PlanConfig | None = None, rng: np.random.Generator | None = None,
                 rotation_aware: bool | None = None):
        self.cfg = config or PlanConfig()
        self.planner = RRTPlanner(self.cfg, rng, rotation_aware)
        self.memory = ObstacleMemory(self.cfg.min_view_distance)
        self.cache = WaypointCache.from_config(self.cfg)

    @property
    def name(self) -> str:
        return self.planner.name

    def plan(self, scene: Scene, rng: np.random.Generator | None = None) -> PlanResult:
        """Plan on `scene` with the remembered obstacles and the cache; updates both."""
        obstacles = self.memory.update(scene.obstacle_array(), scene.start)
        world = DiscWorld.from_scene(scene, self.cfg.clearance, obstacles)
        res = self.planner.solve(world, scene.start, scene.goal, rng, self.cache)
        if scene.name and not res.found and res.message:
            res.message = f"{scene.name}: {res.message}"
        return res
