"""The 2-D RRT in a `DiscWorld` in a handful of compiled calls (what `RRTPlanner.solve` runs there).

The same algorithm, random numbers and results as the generic numpy loop of `naokit.plan.rrt`
(which serves any validity checker, the k-d tree nearest neighbours and the rotation-aware
variant; tests compare both): start and goal checked in one call; the tree's root, the goal's
bearings and the previous path's winding reference in one (`root_kernel`); the cache replay in
one (`replay_kernel`); the batch loop 8 batches per call (`search_kernel`, draws U (8 K, 4) per
call exactly as before); candidate choice, shortcut and tightening in one
(`select_candidates_kernel`); poses, spline samples, their check and the lengths in one
(`finish_kernel`).

Why: measured on the cluttered scene set, the compiled kernels took ~0.15 ms of a ~0.7 ms plan;
the rest was Python - ~40 small numpy calls per plan (array set-up, list conversions, argsort,
pose conversion), each a few microseconds. Calling the kernels directly removes most of it.
"""

from __future__ import annotations

import math
import time
from types import SimpleNamespace
from typing import TYPE_CHECKING

import numpy as np

from naokit.plan.collision import DiscWorld, _segment_free_kernel
from naokit.plan.result import PlanResult, PlanStatus
from naokit.plan.rrt_kernels import (
    finish_kernel,
    replay_kernel,
    root_kernel,
    search_kernel,
    select_candidates_kernel,
)
from naokit.plan.smooth_kernels import ALPHAS
from naokit.plan.spline import sample_spline

if TYPE_CHECKING:
    from naokit.plan.replan import WaypointCache
    from naokit.plan.rrt import RRTPlanner

BATCHES_PER_CALL = 8
_NO_PREV = np.zeros((0, 2))


def applies(planner: RRTPlanner, world) -> bool:
    """This path serves the 2-D RRT with linear nearest-neighbour scan in a `DiscWorld`."""
    return (isinstance(world, DiscWorld) and not planner.rotation_aware and planner.cfg.nearest == "linear")


class _Arrays:
    """The tree (nodes, parents, cost, bearings `ang`, winding `sweep`) and the goal candidates,
    grown as the search needs (contents kept)."""

    def __init__(self, cap: int, ccap: int, k: int):
        self.nodes, self.parents, self.cost = np.empty((cap, 2)), np.empty(cap, dtype=np.int64), np.empty(cap)
        self.ang, self.sweep = np.empty((cap, k)), np.empty((cap, k))
        self.ci, self.cc = np.empty(ccap, dtype=np.int64), np.empty(ccap)
        self.cs, self.csame = np.empty((ccap, k)), np.empty(ccap, dtype=np.bool_)

    def ensure(self, n: int, m: int, extra: int) -> None:
        if len(self.nodes) < n + extra:
            for name in ("nodes", "parents", "cost", "ang", "sweep"):
                a = getattr(self, name)
                b = np.empty((n + 2 * extra,) + a.shape[1:], dtype=a.dtype)
                b[:n] = a[:n]
                setattr(self, name, b)
        if len(self.ci) < m + extra:
            for name in ("ci", "cc", "cs", "csame"):
                a = getattr(self, name)
                b = np.empty((m + extra,) + a.shape[1:], dtype=a.dtype)
                b[:m] = a[:m]
                setattr(self, name, b)


def search(planner: RRTPlanner, w: DiscWorld, start: np.ndarray, goal: np.ndarray, rng: np.random.Generator,
           wc: WaypointCache | None):
    """`RRTPlanner._search` for this case: (raw, path, iterations, restarts, tree, parents) or None."""
    cfg = planner.cfg
    K, B = cfg.batch_size, BATCHES_PER_CALL
    sx, sy, gx, gy = float(start[0]), float(start[1]), float(goal[0]), float(goal[1])
    cx, cy, r2 = w._kx, w._ky, w._kr2
    x0, x1, y0, y1 = w.bounds
    if math.hypot(gx - sx, gy - sy) < 1e-9 or _segment_free_kernel(sx, sy, gx, gy, cx, cy, r2, x0, x1, y0, y1):
        pts = np.array([[sx, sy], [gx, gy]])
        return pts, pts, 1, 0, pts[:1].copy(), np.array([-1])
    q = cfg.cache_probability if wc is not None else 0.0
    cache = wc.waypoints if wc is not None else None
    prev = wc.prev_path if wc is not None else None
    has_prev = prev is not None
    nc = len(cache) if cache is not None else 0
    cache2 = np.ascontiguousarray(cache[:, :2]) if cache is not None and q > 0 else _NO_PREV
    prev2 = np.ascontiguousarray(prev[:, :2]) if has_prev else _NO_PREV
    lox, loy, spanx, spany = x0, y0, x1 - x0, y1 - y0
    k = len(cx)
    ang_goal, ref = np.empty(k), np.empty(k)
    total_it = 0
    planner._last_iters, planner._last_restarts = 0, 0
    for restart in range(cfg.max_restarts + 1):
        A = _Arrays(2 + K + nc + 16 * K, nc + B * K, k)
        root_kernel(A.nodes, A.parents, A.cost, A.ang, A.sweep, sx, sy, gx, gy, cx, cy, ang_goal, prev2, ref)
        n, m, it, same = 1, 0, 0, False
        if cache is not None and restart == 0 and nc:
            n, m, L = replay_kernel(A.nodes, A.parents, A.cost, A.ang, A.sweep, 1, np.ascontiguousarray(cache[:, :2]),
                                    cfg.max_extension, gx, gy, ang_goal, ref, has_prev, cfg.goal_connect, cx, cy, r2,
                                    x0, x1, y0, y1, A.ci, A.cc, A.cs, A.csame)
            it += max(L, 1)
            same = bool(A.csame[:m].any())
        while True:
            A.ensure(n, m, B * K)
            U = rng.random((B * K, 4))
            n, it, m, same, stopped = search_kernel(
                A.nodes, A.parents, A.cost, A.ang, A.sweep, n, U, K, cfg.goal_probability, q, cache2, lox, loy,
                spanx, spany, cfg.max_extension, gx, gy, ang_goal, ref, has_prev, cfg.goal_connect, cx, cy, r2,
                x0, x1, y0, y1, it, cfg.min_iterations, cfg.cache_search_iterations, cfg.max_iterations, m, same,
                A.ci, A.cc, A.cs, A.csame)
            if stopped:
                break
        total_it += it
        if m:
            if cfg.flip_detours:  # the numpy candidate choice (flip_detours has no compiled form)
                found = SimpleNamespace(nodes=A.nodes, parents=A.parents, cand_idx=A.ci[:m].tolist(),
                                        cand_cost=A.cc[:m].tolist(), cand_sweep=list(A.cs[:m]),
                                        cand_same=A.csame[:m].tolist(), fast=True)
                raw, path = planner._select(found, goal, w, prev)
            else:
                raw, path = select_candidates_kernel(
                    A.nodes, A.parents, A.ci[:m], A.cc[:m], A.cs[:m], A.csame[:m], gx, gy, cfg.max_extension,
                    cfg.shortcut, cfg.optimize_passes, ALPHAS, has_prev, cfg.cache_switch_margin, cx, cy, r2,
                    x0, x1, y0, y1)
            return raw, path, total_it, restart, A.nodes[:n].copy(), A.parents[:n].copy()
        planner._last_iters, planner._last_restarts = total_it, restart
    return None


def finish(planner: RRTPlanner, w: DiscWorld, raw, path, iters, restarts, tree, parents, s3, g3, t0) -> PlanResult:
    """`RRTPlanner._finish` for this case (one compiled call unless the spline needs SciPy)."""
    cfg = planner.cfg
    x0, x1, y0, y1 = w.bounds
    path3, raw3, samples, k, ok, L, Lraw = finish_kernel(
        np.ascontiguousarray(path), np.ascontiguousarray(raw), float(s3[2]), float(g3[2]), 0.3, cfg.spline_step,
        w._kx, w._ky, w._kr2, x0, x1, y0, y1)
    if cfg.spline_degree != 3 or k < 4:  # a short path or another degree: PathSpline (SciPy)
        samples = sample_spline(path3, cfg.spline_degree, cfg.spline_step)
        ok = w.polyline_free(samples)
    ms = (time.perf_counter() - t0) * 1e3
    return PlanResult(PlanStatus.FOUND, planner.name, path3, raw3, samples, float(L), float(Lraw), iters, restarts,
                      ms, "", tree, parents, bool(ok))
