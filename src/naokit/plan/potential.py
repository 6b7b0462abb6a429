"""Potential-field planner: the baseline the report replaced (6.1.1), kept to show its failures.

The goal attracts with a conical potential  U_att = k_attract * |x - goal|  (constant pull),
every inflated obstacle repels within `influence` of its edge with the classic
U_rep = 0.5 * k_repulse * (1/rho - 1/influence)^2  (rho = distance to the inflated edge), and
the path follows the negative gradient in steps of `step` metres (normalised gradient
descent). It fails - and says why - when it

- gets stuck in a local minimum: the distance to the goal has not improved by at least one
  step over the last 60 steps (typical in front of a wall of robots, where attraction and
  repulsion cancel),
- would enter an obstacle or leave the field, or
- runs out of `max_steps`.
"""

from __future__ import annotations

import time

import numpy as np

from naokit.plan.collision import DiscWorld, polyline_length
from naokit.plan.config import PlanConfig
from naokit.plan.result import PlanResult, PlanStatus, checked_poses, failed
from naokit.plan.scene import Scene
from naokit.plan.spline import PathSpline

STALL_WINDOW = 60


def gradient(world: DiscWorld, x: np.ndarray, goal: np.ndarray, cfg: PlanConfig) -> np.ndarray:
    """Gradient of the total potential at x (2,)."""
    dg = x - goal
    ng = float(np.hypot(*dg))
    grad = cfg.k_attract * dg / ng if ng > 1e-12 else np.zeros(2)
    if world.k:
        v = x - world.centers
        dc = np.hypot(v[:, 0], v[:, 1])
        rho = np.maximum(dc - world.radii, 1e-6)
        near = rho < cfg.influence
        if near.any():
            mag = cfg.k_repulse * (1.0 / rho[near] - 1.0 / cfg.influence) / rho[near] ** 2
            grad = grad - (mag[:, None] * v[near] / dc[near, None]).sum(axis=0)
    return grad


def plan_potential(scene: Scene, config: PlanConfig | None = None) -> PlanResult:
    """Gradient descent on the potential field from the scene's start to its goal."""
    cfg = config or PlanConfig()
    return solve_potential(DiscWorld.from_scene(scene, cfg.clearance), scene.start, scene.goal, cfg)


def solve_potential(world: DiscWorld, start, goal, config: PlanConfig | None = None) -> PlanResult:
    """Gradient descent on the potential field of `world`'s discs (it needs their geometry, so it
    takes a `DiscWorld`, not any validity checker). Status: found, timeout (max_steps),
    local_minimum (stuck or the next step collides), invalid_start / invalid_goal."""
    cfg = config or PlanConfig()
    t0 = time.perf_counter()
    start3, goal3, bad = checked_poses(world, "potential", start, goal, t0)
    if bad is not None:
        return bad
    goal = np.asarray(goal3[:2], dtype=float)
    x = np.asarray(start3[:2], dtype=float)
    pts = [x.copy()]
    best_hist = [float(np.hypot(*(x - goal)))]
    msg = f"ran out of {cfg.max_steps} steps"
    status = PlanStatus.TIMEOUT
    ok = False
    steps = 0
    while steps < cfg.max_steps:
        steps += 1
        dist = float(np.hypot(*(x - goal)))
        if dist <= cfg.step:
            if world.segment_free(x, goal):
                pts.append(goal.copy())
                ok = True
                msg = ""
            else:
                msg = "goal blocked at the last step"
                status = PlanStatus.LOCAL_MINIMUM
            break
        g = gradient(world, x, goal, cfg)
        ng = float(np.hypot(*g))
        if ng < 1e-12:
            msg = f"stuck in a local minimum at ({x[0]:.2f}, {x[1]:.2f}) (zero gradient)"
            status = PlanStatus.LOCAL_MINIMUM
            break
        nxt = x - cfg.step * g / ng
        if not world.segment_free(x, nxt):
            msg = f"would collide at ({nxt[0]:.2f}, {nxt[1]:.2f})"
            status = PlanStatus.LOCAL_MINIMUM
            break
        x = nxt
        pts.append(x.copy())
        best_hist.append(min(best_hist[-1], float(np.hypot(*(x - goal)))))
        if len(best_hist) > STALL_WINDOW and best_hist[-STALL_WINDOW - 1] - best_hist[-1] < cfg.step:
            msg = f"stuck in a local minimum near ({x[0]:.2f}, {x[1]:.2f})"
            status = PlanStatus.LOCAL_MINIMUM
            break
    P = np.array(pts)
    path = np.zeros((len(P), 3))
    path[:, :2] = P
    if len(P) > 1:
        d = np.diff(P, axis=0)
        path[:-1, 2] = np.arctan2(d[:, 1], d[:, 0])
    path[0, 2] = start3[2]
    ms = (time.perf_counter() - t0) * 1e3
    if not ok:
        res = failed("potential", status, start3, steps, ms, msg)
        res.raw_path = path
        return res
    path[-1, 2] = goal3[2]
    # corners for the spline: every 5th gradient step (the field's path is already smooth)
    corners = np.vstack([path[:-1:5], path[-1:]])
    spl = PathSpline(corners, cfg.spline_degree).sample(cfg.spline_step)
    ms = (time.perf_counter() - t0) * 1e3
    return PlanResult(PlanStatus.FOUND, "potential", path, path.copy(), spl, polyline_length(path),
                      polyline_length(path), steps, 0, ms, "", spline_free=world.polyline_free(spl))
