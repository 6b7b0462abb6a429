"""Visibility (tangent) graph + A* over the inflated discs: the exact shortest path.

Among disc obstacles the shortest path consists of straight segments tangent to the discs and
arcs along their boundaries. The graph's nodes are the tangent points: from start and goal to
every disc (2 each) and between every pair of discs (2 outer + 2 inner bitangents, where they
exist). Edges are the tangent segments that are free (tested against all discs and the field
box) and the arcs between neighbouring tangent points on the same disc (free if no sample of
the arc lies in another disc or outside the box; samples every ~2 cm). A* with the straight
distance to the goal as heuristic returns the optimal length - naokit's reference for the
RRT benchmark, and a planner a user can choose ("visgraph": deterministic, never switches
sides unless the optimum does).

`length_m` of its result is the exact geodesic length (segments + arcs) around the discs
inflated by 1 micrometre more than the collision model, so that the touching tangent segments
pass the strict free test. Its `path` replaces
each arc by points on a circle enlarged so that the chords stay outside the disc, so the
polyline is collision-free and only slightly longer. Written by hand: SciPy has no geometric
shortest-path solver; `scipy.sparse.csgraph` lacks A* and the graph is tiny.
"""

from __future__ import annotations

import heapq
import math
import time

import numpy as np

from naokit.plan.collision import DiscWorld, polyline_length
from naokit.plan.config import PlanConfig
from naokit.plan.result import PlanResult, PlanStatus, checked_poses, failed
from naokit.plan.scene import Scene
from naokit.plan.spline import PathSpline

_MARGIN = 1e-6


def shortest_path(world: DiscWorld, start, goal) -> tuple[float, np.ndarray, int] | None:
    """(length [m], (m, 2) polyline, A* expansions) of the shortest free path, or None."""
    s = np.asarray(start, dtype=float)[:2]
    g = np.asarray(goal, dtype=float)[:2]
    C, R = world.centers, world.radii
    k = len(R)
    tight = DiscWorld(np.column_stack([C, R - 1e-6]) if k else np.zeros((0, 3)), world.bounds, 0.0)
    if tight.segment_free(s, g):
        return float(np.hypot(*(g - s))), np.array([s, g]), 0
    # ---- nodes: (circle, angle); 0 = start, 1 = goal
    circ: list[int] = [-1, -1]
    ang: list[float] = [0.0, 0.0]
    seg_a: list[int] = []
    seg_b: list[int] = []

    def add(ci: int, a: float) -> int:
        circ.append(ci)
        ang.append(a)
        return len(circ) - 1

    for pi, p in ((0, s), (1, g)):
        for i in range(k):
            d = math.hypot(*(p - C[i]))
            if d <= R[i]:
                continue
            base = math.atan2(p[1] - C[i, 1], p[0] - C[i, 0])
            al = math.acos(R[i] / d)
            for sg in (1, -1):
                seg_a.append(pi)
                seg_b.append(add(i, base + sg * al))
    for i in range(k):
        for j in range(i + 1, k):
            dx, dy = C[j] - C[i]
            d = math.hypot(dx, dy)
            gam = math.atan2(dy, dx)
            if d > abs(R[i] - R[j]):  # outer
                be = math.acos((R[i] - R[j]) / d)
                for sg in (1, -1):
                    seg_a.append(add(i, gam + sg * be))
                    seg_b.append(add(j, gam + sg * be))
            if d > R[i] + R[j]:  # inner
                be = math.acos((R[i] + R[j]) / d)
                for sg in (1, -1):
                    seg_a.append(add(i, gam + sg * be))
                    seg_b.append(add(j, gam + sg * be + math.pi))
    circ_a = np.array(circ)
    ang_a = np.array(ang)
    xy = np.empty((len(circ), 2))
    xy[0], xy[1] = s, g
    on = circ_a >= 0
    xy[on] = C[circ_a[on]] + R[circ_a[on], None] * np.column_stack([np.cos(ang_a[on]), np.sin(ang_a[on])])
    node_ok = tight.points_free(xy)
    node_ok[:2] = True
    adj: list[list[tuple[int, float, int, float]]] = [[] for _ in range(len(circ))]  # (to, cost, arc circle or -1, signed angle)
    if seg_a:
        A = np.array(seg_a)
        B = np.array(seg_b)
        good = node_ok[A] & node_ok[B] & tight.segments_free(xy[A], xy[B])
        L = np.hypot(*(xy[B] - xy[A]).T)
        for a, b, c in zip(A[good].tolist(), B[good].tolist(), L[good].tolist(), strict=True):
            adj[a].append((b, c, -1, 0.0))
            adj[b].append((a, c, -1, 0.0))
    # ---- arcs between neighbouring tangent points on each circle (all circles at once:
    # sort the valid nodes by (circle, angle); each node's neighbour is the next one on its circle)
    sel = np.nonzero((circ_a >= 0) & node_ok)[0]
    if len(sel) >= 2:
        cir = circ_a[sel]
        a = np.mod(ang_a[sel], 2 * np.pi)
        order = np.lexsort((a, cir))
        ids, cir, a = sel[order], cir[order], a[order]
        first_of = np.searchsorted(cir, cir, side="left")
        last_of = np.searchsorted(cir, cir, side="right") - 1
        pos = np.arange(len(ids))
        nxt = np.where(pos == last_of, first_of, pos + 1)
        count = last_of - first_of + 1
        da = np.mod(a[nxt] - a, 2 * np.pi)
        keep = count >= 2
        keep &= ~((count == 2) & (np.minimum(da, np.mod(-da, 2 * np.pi)) == 0))
        arc_from, arc_to = ids[keep], ids[nxt[keep]]
        arc_c, arc_a0, arc_da = cir[keep], a[keep], da[keep]
        arc_len = R[arc_c] * arc_da
    else:
        arc_from = np.zeros(0, dtype=int)
    if len(arc_from):
        n_s = np.maximum(2, np.ceil(arc_len / 0.02).astype(int))
        owner = np.repeat(np.arange(len(arc_from)), n_s)
        first = np.concatenate([[0], np.cumsum(n_s)[:-1]])
        frac = (np.arange(len(owner)) - first[owner]) / (n_s[owner] - 1)
        cc = arc_c[owner]
        th = arc_a0[owner] + frac * arc_da[owner]
        pts = C[cc] + R[cc, None] * np.column_stack([np.cos(th), np.sin(th)])
        free = tight.points_free(pts)
        arc_ok = np.ones(len(arc_from), dtype=bool)
        np.logical_and.at(arc_ok, owner, free)
        for a_, b_, c_, ci, d_ in zip(arc_from[arc_ok].tolist(), arc_to[arc_ok].tolist(), arc_len[arc_ok].tolist(),
                                      arc_c[arc_ok].tolist(), arc_da[arc_ok].tolist(), strict=True):
            if c_ < 1e-12:
                adj[a_].append((b_, 0.0, -1, 0.0))
                adj[b_].append((a_, 0.0, -1, 0.0))
                continue
            adj[a_].append((b_, c_, ci, d_))
            adj[b_].append((a_, c_, ci, -d_))
    # ---- A*
    h = np.hypot(*(xy - g).T)
    best = {0: 0.0}
    came: dict[int, tuple[int, int, float]] = {}
    heap = [(float(h[0]), 0.0, 0)]
    expansions = 0
    closed = set()
    while heap:
        f, gc, u = heapq.heappop(heap)
        if u in closed:
            continue
        closed.add(u)
        expansions += 1
        if u == 1:
            break
        for v, c, arc, sda in adj[u]:
            ng = gc + c
            if ng < best.get(v, math.inf) - 1e-12:
                best[v] = ng
                came[v] = (u, arc, sda)
                heapq.heappush(heap, (ng + float(h[v]), ng, v))
    if 1 not in best:
        return None
    # ---- polyline
    chain = [1]
    while chain[-1] != 0:
        chain.append(came[chain[-1]][0])
    chain.reverse()
    out = [s]
    for u, v in zip(chain[:-1], chain[1:], strict=True):
        _, arc, d = came[v]
        if arc < 0:
            out.append(xy[v])
            continue
        a0 = ang_a[u]
        nseg = max(1, int(math.ceil(abs(d) / 0.2)))
        rr = R[arc] / math.cos(abs(d) / nseg / 2) + 1e-6
        # intermediate points on the enlarged circle at the midpoints of each piece
        for t in (np.arange(nseg) + 0.5) / nseg:
            th = a0 + t * d
            out.append(C[arc] + rr * np.array([math.cos(th), math.sin(th)]))
        out.append(xy[v])
    return float(best[1]), np.array(out), expansions


def plan_visgraph(scene: Scene, config: PlanConfig | None = None, obstacles: np.ndarray | None = None) -> PlanResult:
    """Optimal-length plan on a scene (its obstacles, or `obstacles` (k, 3) instead)."""
    cfg = config or PlanConfig()
    return solve_visgraph(DiscWorld.from_scene(scene, cfg.clearance, obstacles), scene.start, scene.goal, cfg)


def solve_visgraph(world: DiscWorld, start, goal, config: PlanConfig | None = None) -> PlanResult:
    """Optimal-length plan among `world`'s discs (deterministic; no rng). It needs the discs'
    geometry, so it takes a `DiscWorld`, not any validity checker. Status: found, infeasible
    (no path exists), invalid_start / invalid_goal."""
    cfg = config or PlanConfig()
    t0 = time.perf_counter()
    start3, goal3, bad = checked_poses(world, "visgraph", start, goal, t0)
    if bad is not None:
        return bad
    # 1 um extra so the tangent segments (which touch the discs) pass the strict free test
    grown = DiscWorld(np.column_stack([world.centers, world.radii + _MARGIN]), world.bounds, 0.0)
    out = shortest_path(grown, start3, goal3)
    if out is None:
        return failed("visgraph", PlanStatus.INFEASIBLE, start3, 0, (time.perf_counter() - t0) * 1e3,
                      "goal not reachable")
    length, poly, exp = out
    path = np.zeros((len(poly), 3))
    path[:, :2] = poly
    d = np.diff(poly, axis=0)
    path[:-1, 2] = np.arctan2(d[:, 1], d[:, 0])
    path[0, 2], path[-1, 2] = start3[2], goal3[2]
    spl = PathSpline(path, cfg.spline_degree).sample(cfg.spline_step)
    ms = (time.perf_counter() - t0) * 1e3
    return PlanResult(PlanStatus.FOUND, "visgraph", path, path.copy(), spl, length, polyline_length(path), exp,
                      0, ms, "length_m is the exact geodesic length (segments + arcs)",
                      spline_free=world.polyline_free(spl))
