"""RRT path planning as in report 6.1, made fast enough for Python.

This module is the algorithm over any validity checker (numpy batch loop). For the common case -
the 2-D RRT in a `DiscWorld` with linear nearest-neighbour scan - `solve` runs its compiled twin
`naokit.plan.rrt_disc` (numba kernels of `naokit.plan.rrt_kernels`): the same random numbers,
tree and path in a few compiled calls; a test checks that both grow the same tree.

The algorithm is the report's (Figure 6.6): the tree starts at the start pose; `getTarget`
returns the goal with probability p, a waypoint of the previous path with probability q
(waypoint cache, Bruce & Veloso's ERRT) and otherwise a uniform random point of the field;
`getNearest` finds the tree node closest to the target; `extendTo` clips the branch to
`max_extension` and inserts it only if the whole segment is collision free.
`minIterationCounter` / `maxIterationCounter` and restarts as in rrt.cfg: after
`max_iterations` samples without a path the tree is discarded and regrown (up to
`max_restarts` times) from the call's start and goal - a caller whose robot and goal move
passes the fresh poses with its next `solve()` call; then the result's status is "timeout".

Interface (OMPL's shape): `RRTPlanner(config).solve(checker, start, goal, rng, cache)` over a
`naokit.plan.validity.ValidityChecker` (points free, segments free, bounds) - the planner never
sees a scene. The waypoint cache and the minViewDistance obstacle memory are the caller's
(`naokit.plan.replan`: `WaypointCache`, `ObstacleMemory`, and `Replanner` which combines them for
a robot that replans every frame). The result carries a status (found / timeout /
invalid_start / invalid_goal), never an exception.

Choices where the report is silent (all documented in `naokit.plan.config` too):

- Batches: `batch_size` targets are drawn, matched to their nearest nodes, clipped and
  collision-checked together in a handful of numpy calls (nodes of the same batch do not see
  each other). Python-level iterations are the cost in Python; batch_size = 1 is the report's
  one-at-a-time loop. "iterations" always counts samples (targets).
- Goal connect: whenever a new node sees the goal (free straight segment), it becomes a goal
  candidate and the tree is grown straight to the goal in `max_extension` steps
  (RRT-Connect's CONNECT). A free direct start-goal segment is optimal and accepted at once.
- Candidate choice: after `min_iterations` samples the cheapest candidates are grouped by the
  sides on which they pass the obstacles (`naokit.plan.homotopy`); the best of each group is
  smoothed and the shortest smoothed path wins. This fixes most "wrong side" detours.
- Waypoint cache: after a plan, the smoothed path resampled every max_extension is the
  cache. It is cleared when the goal moves more than `cache_goal_tolerance`. While a cache is
  valid, the replan accepts a path as soon as one passes the obstacles on the previous path's
  sides (the cache already carries the quality the minimum iteration count buys), and a path
  on other sides is taken only if it is `cache_switch_margin` shorter (hysteresis against
  jumping paths); while none on the previous sides has been found the search goes on up to
  `cache_search_iterations` samples. Cache replay: a replan first calls extendTo on the cached
  waypoints in path order (one iteration each) for as long as the chain stays free - what the
  probabilistic cache does over many iterations, done in one vectorised step; then the normal
  loop with goal / cache / random targets runs.
- minViewDistance memory: see `naokit.plan.replan.ObstacleMemory` (the caller's).
- Rotation-aware variant (planner "rrt_rot"): states (x, y, theta); obstacles fill the whole
  theta dimension; the nearest node is the one with the least extension cost
      cost = forward + xPenalty * backward + yPenalty * |sideways| + rotPenalty * |dtheta|
  (displacement in the node's robot frame) - an asymmetric cost no k-d tree can index, so
  this variant always scans the nodes (vectorised). extendTo also clips the turn to
  `max_rotation_step`. After smoothing, the corners' headings are re-chosen by dynamic
  programming over the same cost (`naokit.plan.headings`), with turns on the spot allowed.
"""

from __future__ import annotations

import math
import time
from typing import TYPE_CHECKING

import numpy as np

from naokit.plan import rrt_disc
from naokit.plan.collision import polyline_length
from naokit.plan.config import PlanConfig
from naokit.plan.headings import optimise_headings
from naokit.plan.homotopy import same_sides
from naokit.plan.nearest import make_nearest
from naokit.plan.result import PlanResult, PlanStatus, checked_poses, failed, pose3
from naokit.plan.smoothing import flip_detours, shortcut, tighten
from naokit.plan.spline import sample_spline
from naokit.plan.validity import (
    ValidityChecker,
    fan_free,
    obstacle_points,
    polyline_free,
    segment_free,
)
from naokit.units import wrap_angle

if TYPE_CHECKING:
    from naokit.plan.replan import WaypointCache


_wrap = wrap_angle


class RRTPlanner:
    """The RRT over a validity checker. Stateless between calls: the waypoint cache, if any,
    is the caller's (`naokit.plan.replan.WaypointCache`, passed to `solve`)."""

    def __init__(self, config: PlanConfig | None = None, rng: np.random.Generator | None = None,
                 rotation_aware: bool | None = None):
        self.cfg = config or PlanConfig()
        self.rng = rng if rng is not None else np.random.default_rng(0)
        self.rotation_aware = (self.cfg.planner == "rrt_rot") if rotation_aware is None else rotation_aware

    @property
    def name(self) -> str:
        return "rrt_rot" if self.rotation_aware else "rrt"

    # ------------------------------------------------------------------ costs
    def _edge_cost(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        d = b[:, :2] - a[:, :2]
        if not self.rotation_aware:
            return np.hypot(d[:, 0], d[:, 1])
        c, s = np.cos(a[:, 2]), np.sin(a[:, 2])
        fx = c * d[:, 0] + s * d[:, 1]
        fy = -s * d[:, 0] + c * d[:, 1]
        cfg = self.cfg
        return (np.where(fx >= 0, fx, -cfg.x_penalty * fx) + cfg.y_penalty * np.abs(fy)
                + cfg.rot_penalty * np.abs(_wrap(b[:, 2] - a[:, 2])))

    def _rot_nearest(self, nodes: np.ndarray, targets: np.ndarray) -> np.ndarray:
        cfg = self.cfg
        d = targets[:, None, :2] - nodes[None, :, :2]  # (K, n, 2)
        c, s = np.cos(nodes[:, 2]), np.sin(nodes[:, 2])
        fx = c * d[..., 0] + s * d[..., 1]
        fy = -s * d[..., 0] + c * d[..., 1]
        # the turn a clipped extension can make is limited too; count what is left over
        cost = (np.where(fx >= 0, fx, -cfg.x_penalty * fx) + cfg.y_penalty * np.abs(fy)
                + cfg.rot_penalty * np.abs(_wrap(targets[:, None, 2] - nodes[None, :, 2])))
        return np.argmin(cost, axis=1)

    def _with_headings(self, path: np.ndarray) -> np.ndarray:
        return optimise_headings(path[:, :2], float(path[0, 2]), float(path[-1, 2]), self._edge_cost,
                                 self.cfg.rot_penalty)

    def _judge(self, path: np.ndarray) -> float:
        """Length (2-D) or the extension cost after heading optimisation (rotation-aware)."""
        if not self.rotation_aware:
            return self.path_cost(path)
        return self.path_cost(self._with_headings(path))

    def path_cost(self, path: np.ndarray) -> float:
        """Length (2-D) or penalised extension cost (rotation-aware) of a path."""
        if len(path) < 2:
            return 0.0
        return float(self._edge_cost(path[:-1], path[1:]).sum())

    # ------------------------------------------------------------------ main entry
    def solve(self, checker: ValidityChecker, start, goal, rng: np.random.Generator | None = None,
              cache: WaypointCache | None = None) -> PlanResult:
        """Plan from pose `start` to pose `goal` ((x, y[, theta]) [m, rad]) in `checker`.

        `cache`: the caller's waypoint cache (`naokit.plan.replan.WaypointCache`); it is used
        (unless the goal moved beyond its tolerance, then it is cleared) and updated with the
        new path. Never raises for an unreachable goal or a bad pose: see `PlanResult.status`."""
        t0 = time.perf_counter()
        cfg = self.cfg
        rng = rng if rng is not None else self.rng
        s3, g3 = pose3(start), pose3(goal)
        if not checker.points_free(np.array([s3[:2], g3[:2]])).all():  # one call in the common case
            bad = checked_poses(checker, self.name, s3, g3, t0)[2]
            if bad is not None:
                return bad
        D = 3 if self.rotation_aware else 2
        st_, gl_ = np.asarray(s3)[:D], np.asarray(g3)[:D]
        use = None
        if cache is not None and cfg.cache_probability > 0:
            cache.forget_if_goal_moved(gl_)
            use = cache if cache.waypoints is not None else None
        disc = rrt_disc.applies(self, checker)
        out = (rrt_disc.search if disc else RRTPlanner._search)(self, checker, st_, gl_, rng, use)
        if out is None:
            iters, restarts = self._last_iters, self._last_restarts
            return failed(self.name, PlanStatus.TIMEOUT, s3, iters, (time.perf_counter() - t0) * 1e3,
                          f"no path within {cfg.max_iterations} iterations x {cfg.max_restarts + 1} tries",
                          restarts)
        raw, path, iters, restarts, tree, parents = out
        if self.rotation_aware:
            path = self._with_headings(path)
        if cache is not None and cfg.cache_probability > 0:
            cache.update(path, gl_)
        if disc:
            return rrt_disc.finish(self, checker, raw, path, iters, restarts, tree, parents, s3, g3, t0)
        return self._finish(raw, path, iters, restarts, tree, parents, checker, s3, g3, t0)

    def _finish(self, raw, path, iters, restarts, tree, parents, checker, s3, g3, t0) -> PlanResult:
        cfg = self.cfg
        path3 = _as_poses(path, s3, g3, self.rotation_aware)
        raw3 = _as_poses(raw, s3, g3, self.rotation_aware)
        samples = sample_spline(path3, cfg.spline_degree, cfg.spline_step, use_heading=self.rotation_aware)
        spline_ok = polyline_free(checker, samples)
        ms = (time.perf_counter() - t0) * 1e3
        return PlanResult(PlanStatus.FOUND, self.name, path3, raw3, samples, polyline_length(path3),
                          polyline_length(raw3), iters, restarts, ms, "", tree, parents, spline_ok)

    # ------------------------------------------------------------------ search
    def _search(self, world: ValidityChecker, start: np.ndarray, goal: np.ndarray,
                rng: np.random.Generator, wc: WaypointCache | None):
        cfg = self.cfg
        rot = self.rotation_aware
        K = cfg.batch_size
        p, q = cfg.goal_probability, (cfg.cache_probability if wc is not None else 0.0)
        cache = wc.waypoints if wc is not None else None
        prev = wc.prev_path if wc is not None else None
        b = world.bounds
        lo = np.array([b[0], b[2]])
        span = np.array([b[1], b[3]]) - lo
        if rot:
            lo3, span3 = np.append(lo, -np.pi), np.append(span, 2 * np.pi)
        total_it = 0
        self._last_iters, self._last_restarts = 0, 0
        if np.hypot(*(goal[:2] - start[:2])) < 1e-9 and not rot:
            pts = np.array([start, goal])
            return pts, pts, 1, 0, start[None, :], np.array([-1])
        if not rot and segment_free(world, start, goal):
            pts = np.array([start, goal])
            return pts, pts, 1, 0, start[None, :], np.array([-1])
        ext = cfg.max_extension
        for restart in range(cfg.max_restarts + 1):
            tree = _Tree(self, world, start, goal, cfg.max_iterations + K + 1
                         + (len(cache) if cache is not None else 0), prev)
            if rot and segment_free(world, start, goal):
                tree.add_candidates(np.array([0]))
            it = 0
            if cache is not None and restart == 0 and len(cache):
                # cache replay: extendTo each cached waypoint in path order, as far as the chain is free
                chain_from = np.vstack([start[None, :], cache[:-1]])
                free = world.segments_free(chain_from[:, :2], cache[:, :2])
                L = len(free) if free.all() else int(np.argmin(free))
                it += max(L, 1)
                if L:
                    tree.insert(cache[:L], np.concatenate([[0], np.arange(tree.n, tree.n + L - 1)]))
            while it < cfg.max_iterations and not (tree.cand_idx and tree.same_found):
                # getTarget for the whole batch from one draw U (K, 4): U[:, 0] chooses goal (< p),
                # cache waypoint (< p + q, index from U[:, 1]) or a uniform point (U[:, 1:3];
                # U[:, 3] the heading of the rotation-aware variant)
                U = rng.random((K, 4))
                targets = lo3 + U[:, 1:4] * span3 if rot else lo + U[:, 1:3] * span
                targets[U[:, 0] < p] = goal
                if q > 0:
                    cm = (U[:, 0] >= p) & (U[:, 0] < p + q)
                    targets[cm] = cache[np.minimum((U[cm, 1] * len(cache)).astype(np.int64), len(cache) - 1)]
                it += K
                nodes = tree.nodes
                idx = self._rot_nearest(nodes[: tree.n], targets) if rot else tree.nn.query(targets)
                near = nodes[idx]
                delta = targets[:, :2] - near[:, :2]
                dist = np.hypot(delta[:, 0], delta[:, 1])
                scale = np.minimum(1.0, ext / np.maximum(dist, 1e-12))
                new = near.copy()
                new[:, :2] += delta * scale[:, None]
                if rot:
                    dth = np.clip(_wrap(targets[:, 2] - near[:, 2]), -cfg.max_rotation_step, cfg.max_rotation_step)
                    new[:, 2] = _wrap(near[:, 2] + dth)
                    moved = (dist > 1e-9) | (np.abs(dth) > 1e-9)
                else:
                    moved = dist > 1e-9
                ok = moved & world.segments_free(near[:, :2], new[:, :2])
                if ok.any():
                    tree.insert(new[ok], idx[ok])
                if tree.cand_idx and (tree.same_found or (it >= cfg.min_iterations and (
                        prev is None or it >= cfg.cache_search_iterations))):
                    break
            total_it += it
            if tree.cand_idx:
                raw, path = self._select(tree, goal, world, prev)
                n = tree.n
                return raw, path, total_it, restart, tree.nodes[:n].copy(), tree.parents[:n].copy()
            self._last_iters, self._last_restarts = total_it, restart
        return None

    def _select(self, tree: _Tree, goal, world, prev):
        """Best candidate per side class; shortest wins (hysteresis towards `prev`).

        Candidates are grouped by their side signature (accumulated winding, see `_Tree`); each
        class's cheapest branch is shortcut (cheap); only the classes whose shortcut length is
        within 4 % of the best (at most two) are also tightened (the costly optimisation)."""
        cfg = self.cfg
        order = np.argsort(tree.cand_cost)[:8].tolist()
        reps: list[list] = []  # [raw, path, cost, same-as-prev]
        have_same = prev is None
        seen: set[bytes] = set()
        sw = np.array([tree.cand_sweep[o] for o in order]).reshape(len(order), -1)
        sigs = np.rint((sw - sw[0]) / (2 * np.pi)).astype(np.int64)
        for o, sg in zip(order, sigs, strict=True):
            sig = sg.tobytes()
            if sig in seen:
                continue
            seen.add(sig)
            if getattr(tree, "fast", False):  # a tree of naokit.plan.rrt_disc
                from naokit.plan.rrt_kernels import branch_kernel

                raw = branch_kernel(tree.nodes, tree.parents, tree.cand_idx[o], float(goal[0]), float(goal[1]),
                                    cfg.max_extension)
            else:
                raw = _branch(tree.nodes, tree.parents, tree.cand_idx[o], goal, cfg.max_extension)
            sc = shortcut(raw, world) if cfg.shortcut else raw
            is_same = tree.cand_same[o]
            have_same = have_same or is_same
            reps.append([raw, sc, self._judge(sc), is_same])
            if len(reps) >= 3 and have_same:
                break
        lowest = min(r[2] for r in reps)
        finalists = sorted((r for r in reps if r[2] <= 1.04 * lowest or r[3]), key=lambda r: r[2])[:2]
        for r in finalists:
            if cfg.optimize_passes > 0:
                tight = tighten(r[1], world, cfg.optimize_passes)
                if polyline_free(world, tight):
                    r[1], r[2] = tight, self._judge(tight)
        if cfg.flip_detours and not self.rotation_aware and hasattr(world, "radii"):
            for r in finalists:
                flipped = flip_detours(r[1], world, cfg.optimize_passes,
                                       min_gain=cfg.cache_switch_margin if prev is not None else 0.0)
                if flipped is not r[1]:
                    r[1], r[2] = flipped, self._judge(flipped)
                    r[3] = prev is not None and same_sides(flipped, prev, obstacle_points(world))
        best = min(finalists, key=lambda r: r[2])
        if prev is not None and not best[3]:
            same = [r for r in finalists if r[3]]
            if same:
                s = min(same, key=lambda r: r[2])
                if s[2] <= best[2] * (1.0 + cfg.cache_switch_margin):
                    best = s
        return best[0], best[1]


def _angles(p: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Bearing [rad] of each point (m, >=2) as seen from each centre (k, 2) -> (m, k)."""
    return np.arctan2(p[:, None, 1] - c[None, :, 1], p[:, None, 0] - c[None, :, 0])


class _Tree:
    """The RRT's node arrays plus, per node and obstacle centre, the angle swept by the branch
    from the root (its accumulated winding). Two root-to-goal paths pass every obstacle on the
    same sides iff their sweeps differ by less than pi everywhere (`naokit.plan.homotopy`, done
    incrementally: no branch has to be walked to classify a goal candidate)."""

    def __init__(self, planner: RRTPlanner, world: ValidityChecker, start, goal, cap: int, prev):
        D = len(start)
        self.planner, self.world, self.goal = planner, world, goal
        self.fast = False
        self.nodes = np.empty((cap, D))
        self.parents = np.full(cap, -1, dtype=int)
        self.cost = np.zeros(cap)
        self.nodes[0] = start
        self.n = 1
        C = self.C = obstacle_points(world)
        self.ang = np.empty((cap, len(C)))
        self.sweep = np.zeros((cap, len(C)))
        self.ang[0] = _angles(start[None], C)[0]
        self.ang_goal = _angles(goal[None], C)[0]
        self.nn = None
        if not planner.rotation_aware:
            self.nn = make_nearest(planner.cfg.nearest, 2, cap)
            self.nn.add(start[None, :2])
        self.cand_cost: list[float] = []
        self.cand_idx: list[int] = []
        self.cand_sweep: list[np.ndarray] = []
        self.cand_same: list[bool] = []
        self.same_found = False
        self.prev_ref = None
        if prev is not None and len(prev) >= 2:
            a = _angles(prev[:, :2], C)
            prev_sweep = _wrap(np.diff(a, axis=0)).sum(axis=0)
            # loop: candidate, goal -> prev goal, prev reversed, prev start -> start
            self.prev_ref = prev_sweep - _wrap(a[-1] - self.ang_goal) - _wrap(self.ang[0] - a[0])

    def add_candidates(self, idx: np.ndarray) -> None:
        """Nodes `idx` see the goal: record cost to goal, side sweep, same-sides-as-previous."""
        idx = np.asarray(idx, dtype=int)
        g = np.broadcast_to(self.goal, (len(idx), len(self.goal)))
        cost = self.cost[idx] + self.planner._edge_cost(self.nodes[idx], g)
        sw = self.sweep[idx] + _wrap(self.ang_goal[None, :] - self.ang[idx])
        if self.prev_ref is not None:
            same = np.all(np.abs(sw - self.prev_ref[None, :]) < np.pi, axis=1)
        else:
            same = np.zeros(len(idx), dtype=bool)
        self.cand_cost.extend(cost.tolist())
        self.cand_idx.extend(idx.tolist())
        self.cand_sweep.extend(list(sw))
        self.cand_same.extend(same.tolist())
        self.same_found = self.same_found or bool(same.any())

    def insert(self, new: np.ndarray, par: np.ndarray) -> None:
        """Hang `new` (m, D) below nodes `par`; record the new nodes that see the goal."""
        n, m = self.n, len(new)
        sl = slice(n, n + m)
        self.nodes[sl] = new
        self.parents[sl] = par
        ec = self.planner._edge_cost(self.nodes[par], new)
        a_new = _angles(new, self.C)
        self.ang[sl] = a_new
        if np.all(par < n):
            self.cost[sl] = self.cost[par] + ec
            self.sweep[sl] = self.sweep[par] + _wrap(a_new - self.ang[par])
        else:  # a cache-replay chain: parents inside this insert come first
            for j in range(m):
                pj = par[j]
                self.cost[n + j] = self.cost[pj] + ec[j]
                self.sweep[n + j] = self.sweep[pj] + _wrap(a_new[j] - self.ang[pj])
        if self.nn is not None:
            self.nn.add(new[:, :2])
        self.n = n + m
        vis = fan_free(self.world, self.goal[:2], new[:, :2])
        if not self.planner.cfg.goal_connect:
            vis &= np.hypot(*(new[:, :2] - self.goal[:2]).T) <= self.planner.cfg.max_extension
        hits = np.nonzero(vis)[0]
        if len(hits):
            self.add_candidates(n + hits)


def _branch(nodes, parents, i: int, goal: np.ndarray, step: float | None = None) -> np.ndarray:
    """Root-to-node path of node i, then the connection to the goal (in `step` pieces)."""
    chain = []
    while i >= 0:
        chain.append(i)
        i = parents[i]
    pts = nodes[chain[::-1]]
    last = pts[-1]
    if step is not None:
        L = float(np.hypot(*(goal[:2] - last[:2])))
        m = max(1, int(math.ceil(L / step)))
        s = np.linspace(0, 1, m + 1)[1:, None]
        seg = last + s * (goal - last)
        if len(goal) > 2:
            seg[:, 2] = last[2] + s[:, 0] * _wrap(goal[2] - last[2])
        return np.vstack([pts, seg])
    return np.vstack([pts, goal[None, :]])


def _as_poses(path: np.ndarray, start3, goal3, planned_heading: bool) -> np.ndarray:
    """(n, 2|3) path -> (n, 3) poses; 2-D paths get the travel direction, start/goal headings kept."""
    path = np.asarray(path, dtype=float)
    if planned_heading and path.shape[1] >= 3:
        out = path[:, :3].copy()
    else:
        out = np.zeros((len(path), 3))
        out[:, :2] = path[:, :2]
        if len(path) >= 2:
            d = np.diff(path[:, :2], axis=0)
            out[:-1, 2] = np.arctan2(d[:, 1], d[:, 0])
        out[0, 2] = start3[2]
        out[-1, 2] = goal3[2]
    return out
