"""naokit.plan - path planning on the soccer field (report 6.1).

The planners follow OMPL's shape: a planner is configured once (`PlanConfig`) and solves
problems in a *validity checker* (`naokit.plan.validity.ValidityChecker`: points free,
segments free, bounds - `DiscWorld` is naokit's), never in a scene; a result carries a
`status` (found / timeout / invalid_start / invalid_goal / infeasible / local_minimum, see
`naokit.plan.result`) instead of raising. The waypoint cache and the minViewDistance obstacle
memory belong to the caller (`naokit.plan.replan`).

    from naokit.plan import DiscWorld, RRTPlanner, PlanConfig
    world = DiscWorld(obstacles_xyr, bounds=(-5.05, 5.05, -3.55, 3.55), inflate=0.17)
    res = RRTPlanner(PlanConfig()).solve(world, start=(-3, 0, 0), goal=(3, 0, 0))
    res.status, res.path, res.spline, res.length_m

    from naokit.plan import plan_path          # scene-level convenience
    res = plan_path([(0.0, 0.0, 0.25)], start=(-3, 0, 0), goal=(3, 0, 0))

`plan_path(scene_or_obstacles, start=None, goal=None, config=None, rng=None) -> PlanResult`
plans once with a fresh planner: `scene_or_obstacles` is a `Scene` (start/goal optional
overrides) or a list of obstacles as `(x, y, r)` tuples / `Obstacle`s on the default SPL
field with robot radius 0.15 m; poses are (x, y[, theta]) in field coordinates [m, rad].
`config.planner` chooses "rrt" (default), "rrt_rot", "visgraph" or "potential". For repeated
replanning keep one `Replanner` (RRT + waypoint cache + obstacle memory) and call
`replanner.plan(scene)` each frame.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from naokit.plan.collision import DiscWorld
from naokit.plan.config import PlanConfig, load_config
from naokit.plan.result import PlanResult, PlanStatus, pose3
from naokit.plan.scene import Field, Obstacle, Scene, load_scenes
from naokit.plan.validity import ValidityChecker

__all__ = ["plan_path", "PlanConfig", "PlanResult", "PlanStatus", "RRTPlanner", "Replanner",
           "ValidityChecker", "DiscWorld", "Scene", "Obstacle", "Field", "load_scenes", "load_config"]


def _as_scene(scene_or_obstacles: Any, start, goal) -> Scene:
    if isinstance(scene_or_obstacles, Scene):
        sc = scene_or_obstacles
        if start is not None:
            sc = sc.with_start(pose3(start))
        if goal is not None:
            sc = sc.with_goal(pose3(goal))
        return sc
    if start is None or goal is None:
        from naokit.errors import InputError

        raise InputError("plan_path: start and goal are needed when no Scene is given")
    obs = []
    for o in scene_or_obstacles or []:
        obs.append(o if isinstance(o, Obstacle) else Obstacle(float(o[0]), float(o[1]), float(o[2])))
    return Scene(pose3(start), pose3(goal), tuple(obs))


def plan_path(scene_or_obstacles: Any, start=None, goal=None, config: PlanConfig | None = None,
              rng: np.random.Generator | None = None) -> PlanResult:
    """Plan one path (see module docstring)."""
    from naokit.plan.collision import DiscWorld

    cfg = config or PlanConfig()
    scene = _as_scene(scene_or_obstacles, start, goal)
    world = DiscWorld.from_scene(scene, cfg.clearance)
    if cfg.planner == "visgraph":
        from naokit.plan.visgraph import solve_visgraph

        res = solve_visgraph(world, scene.start, scene.goal, cfg)
    elif cfg.planner == "potential":
        from naokit.plan.potential import solve_potential

        res = solve_potential(world, scene.start, scene.goal, cfg)
    else:
        from naokit.plan.rrt import RRTPlanner

        res = RRTPlanner(cfg).solve(world, scene.start, scene.goal,
                                    rng if rng is not None else np.random.default_rng(0))
    if scene.name and not res.found and res.message:
        res.message = f"{scene.name}: {res.message}"
    return res


def __getattr__(name: str):
    if name == "RRTPlanner":
        from naokit.plan.rrt import RRTPlanner

        return RRTPlanner
    if name == "Replanner":
        from naokit.plan.replan import Replanner

        return Replanner
    raise AttributeError(name)
