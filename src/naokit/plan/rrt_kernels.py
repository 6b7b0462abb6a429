"""Compiled (numba) RRT extension step for the 2-D RRT in a `DiscWorld` - one call per batch.

It does exactly what the numpy batch step of `naokit.plan.rrt` does (which serves any validity
checker and the rotation-aware variant): for each of the batch's targets the nearest node among
the nodes that existed before the batch (linear scan; ties to the lowest index), the branch
clipped to `max_extension`, inserted if the segment is free, with its cost, its bearings from
the obstacle centres and its accumulated winding; a new node that sees the goal becomes a goal
candidate (cost to goal, winding of the closed candidate path, same sides as the previous path).
One compiled call replaces ~40 array operations whose call overhead dominated the RRT's time.
Tests compare both paths on the same scenes and random numbers.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from naokit.plan.collision import _length_kernel as _length
from naokit.plan.collision import _segment_free_kernel
from naokit.plan.smooth_kernels import shortcut_kernel, tighten2d_kernel
from naokit.plan.spline import _samples_2d_kernel


@njit(cache=True, nogil=True)
def _wrap1(a):  # pragma: no cover - compiled
    return (a + math.pi) % (2 * math.pi) - math.pi


@njit(cache=True, nogil=True)
def _add_node(nodes, parents, cost, ang, sweep, n, par, qx, qy, cx, cy):  # pragma: no cover - compiled
    """Node n at (qx, qy) below node `par`, with its cost. Its bearings from the obstacle centres
    and its winding are computed when a goal candidate needs them (`_wind`): most nodes never
    lead to a candidate, and the bearings (k atan2 per node) were most of the loop's time."""
    nodes[n, 0], nodes[n, 1] = qx, qy
    parents[n] = par
    cost[n] = cost[par] + math.hypot(qx - nodes[par, 0], qy - nodes[par, 1])
    if cx.shape[0]:
        sweep[n, 0] = np.nan  # not wound yet


@njit(cache=True, nogil=True)
def _wind(nodes, parents, ang, sweep, n, cx, cy):  # pragma: no cover - compiled
    """Bearings `ang[n]` and accumulated winding `sweep[n]` of node n (and of its ancestors that
    lack them): sweep = parent's sweep + the wrapped change of bearing, as `rrt._Tree.insert`."""
    if cx.shape[0] == 0:
        return
    while sweep[n, 0] != sweep[n, 0]:
        u = n  # the highest ancestor not wound yet (its parent is)
        while sweep[parents[u], 0] != sweep[parents[u], 0]:
            u = parents[u]
        par = parents[u]
        for c in range(cx.shape[0]):
            a = math.atan2(nodes[u, 1] - cy[c], nodes[u, 0] - cx[c])
            ang[u, c] = a
            sweep[u, c] = sweep[par, c] + _wrap1(a - ang[par, c])


@njit(cache=True, nogil=True)
def _goal_candidate(nodes, parents, cost, ang, sweep, n, ext, gx, gy, ang_goal, prev_ref, has_prev, goal_connect, cx, cy, r2,
                    x0, x1, y0, y1, cand_idx, cand_cost, cand_sw, cand_same, m):  # pragma: no cover - compiled
    """If node n sees the goal, record it as goal candidate m (cost to goal, winding of the closed
    candidate path, same sides as the previous path); returns the new number of candidates."""
    qx, qy = nodes[n, 0], nodes[n, 1]
    vis = _segment_free_kernel(gx, gy, qx, qy, cx, cy, r2, x0, x1, y0, y1)
    if vis and not goal_connect:
        vis = math.hypot(qx - gx, qy - gy) <= ext
    if not vis:
        return m
    _wind(nodes, parents, ang, sweep, n, cx, cy)
    cand_idx[m] = n
    cand_cost[m] = cost[n] + math.hypot(gx - qx, gy - qy)
    same = has_prev
    for c in range(cx.shape[0]):
        s = sweep[n, c] + _wrap1(ang_goal[c] - ang[n, c])
        cand_sw[m, c] = s
        if has_prev and abs(s - prev_ref[c]) >= math.pi:
            same = False
    cand_same[m] = same
    return m + 1


@njit(cache=True, nogil=True)
def extend_batch_kernel(nodes, parents, cost, ang, sweep, n, targets, ext, gx, gy, ang_goal, prev_ref,
                        has_prev, goal_connect, cx, cy, r2, x0, x1, y0, y1,
                        cand_idx, cand_cost, cand_sw, cand_same):  # pragma: no cover - compiled
    """Extend the tree (arrays filled up to `n`) towards `targets` (K, 2); returns (new n, number
    of goal candidates written into cand_*)."""
    n0 = n
    m = 0
    for i in range(targets.shape[0]):
        tx, ty = targets[i, 0], targets[i, 1]
        best = 0
        bd = np.inf
        for j in range(n0):
            ex, ey = tx - nodes[j, 0], ty - nodes[j, 1]
            d2 = ex * ex + ey * ey
            if d2 < bd:
                bd = d2
                best = j
        nx, ny = nodes[best, 0], nodes[best, 1]
        dx, dy = tx - nx, ty - ny
        dist = math.hypot(dx, dy)
        if dist <= 1e-9:
            continue
        scale = min(1.0, ext / max(dist, 1e-12))
        qx, qy = nx + dx * scale, ny + dy * scale
        if not _segment_free_kernel(nx, ny, qx, qy, cx, cy, r2, x0, x1, y0, y1):
            continue
        _add_node(nodes, parents, cost, ang, sweep, n, best, qx, qy, cx, cy)
        m = _goal_candidate(nodes, parents, cost, ang, sweep, n, ext, gx, gy, ang_goal, prev_ref, has_prev, goal_connect,
                            cx, cy, r2, x0, x1, y0, y1, cand_idx, cand_cost, cand_sw, cand_same, m)
        n += 1
    return n, m


@njit(cache=True, nogil=True)
def root_kernel(nodes, parents, cost, ang, sweep, sx, sy, gx, gy, cx, cy, ang_goal, prev, prev_ref):  # pragma: no cover
    """Node 0 = the start (bearings from the obstacle centres, zero winding), the goal's bearings,
    and, for a previous path `prev` (>= 2 corners), the winding reference of the loop candidate ->
    goal -> previous goal -> previous path reversed -> previous start -> start (see `_Tree`)."""
    nodes[0, 0], nodes[0, 1] = sx, sy
    parents[0] = -1
    cost[0] = 0.0
    k = cx.shape[0]
    for c in range(k):
        ang[0, c] = math.atan2(sy - cy[c], sx - cx[c])
        sweep[0, c] = 0.0
        ang_goal[c] = math.atan2(gy - cy[c], gx - cx[c])
    np_ = prev.shape[0]
    for c in range(k):
        prev_ref[c] = 0.0
    if np_ < 2:
        return
    for c in range(k):
        a0 = math.atan2(prev[0, 1] - cy[c], prev[0, 0] - cx[c])
        a = a0
        s = 0.0
        for i in range(1, np_):
            b = math.atan2(prev[i, 1] - cy[c], prev[i, 0] - cx[c])
            s += _wrap1(b - a)
            a = b
        prev_ref[c] = s - _wrap1(a - ang_goal[c]) - _wrap1(ang[0, c] - a0)


@njit(cache=True, nogil=True)
def replay_kernel(nodes, parents, cost, ang, sweep, n, cache, ext, gx, gy, ang_goal, prev_ref, has_prev,
                  goal_connect, cx, cy, r2, x0, x1, y0, y1, cand_idx, cand_cost, cand_sw, cand_same):  # pragma: no cover
    """Cache replay: extendTo each cached waypoint (L, 2) in path order for as long as the chain from
    node 0 stays free (each hangs below the one before); returns (new n, candidates, chain length)."""
    L = 0
    ax, ay = nodes[0, 0], nodes[0, 1]
    for i in range(cache.shape[0]):
        if not _segment_free_kernel(ax, ay, cache[i, 0], cache[i, 1], cx, cy, r2, x0, x1, y0, y1):
            break
        ax, ay = cache[i, 0], cache[i, 1]
        L += 1
    for j in range(L):
        _add_node(nodes, parents, cost, ang, sweep, n + j, 0 if j == 0 else n + j - 1, cache[j, 0], cache[j, 1], cx, cy)
    m = 0
    for j in range(L):
        m = _goal_candidate(nodes, parents, cost, ang, sweep, n + j, ext, gx, gy, ang_goal, prev_ref, has_prev, goal_connect,
                            cx, cy, r2, x0, x1, y0, y1, cand_idx, cand_cost, cand_sw, cand_same, m)
    return n + L, m, L


@njit(cache=True, nogil=True)
def search_kernel(nodes, parents, cost, ang, sweep, n, U, K, p, q, cache, lox, loy, spanx, spany, ext, gx, gy,
                  ang_goal, prev_ref, has_prev, goal_connect, cx, cy, r2, x0, x1, y0, y1, it, min_iter,
                  cache_search_iter, max_iter, m, same_found, cand_idx, cand_cost, cand_sw, cand_same):  # pragma: no cover
    """The RRT's batch loop over the draws U (B * K, 4), batch after batch, with the numpy loop's
    getTarget and stop rules; returns (n, it, m, same_found, stopped): `stopped` when the loop
    ended by its rules (else U ran out). Candidates are appended to cand_* from index m."""
    targets = np.empty((K, 2))
    nb = U.shape[0] // K
    nc = cache.shape[0]
    for b in range(nb):
        if not (it < max_iter and not (m > 0 and same_found)):
            return n, it, m, same_found, True
        for i in range(K):
            u = U[b * K + i]
            if u[0] < p:
                targets[i, 0], targets[i, 1] = gx, gy
            elif u[0] < p + q and nc > 0:
                j = min(int(u[1] * nc), nc - 1)
                targets[i, 0], targets[i, 1] = cache[j, 0], cache[j, 1]
            else:
                targets[i, 0], targets[i, 1] = lox + u[1] * spanx, loy + u[2] * spany
        n, mm = extend_batch_kernel(nodes, parents, cost, ang, sweep, n, targets, ext, gx, gy, ang_goal,
                                    prev_ref, has_prev, goal_connect, cx, cy, r2, x0, x1, y0, y1,
                                    cand_idx[m:], cand_cost[m:], cand_sw[m:], cand_same[m:])
        for c in range(m, m + mm):
            if cand_same[c]:
                same_found = True
        m += mm
        it += K
        if m > 0 and (same_found or (it >= min_iter and (not has_prev or it >= cache_search_iter))):
            return n, it, m, same_found, True
    return n, it, m, same_found, False


@njit(cache=True, nogil=True)
def branch_kernel(nodes, parents, i, gx, gy, step):  # pragma: no cover - compiled
    """Root-to-node path of node i (2-D), then the straight connection to the goal in pieces of
    at most `step` (the numpy `_branch`)."""
    depth = 0
    j = i
    while j >= 0:
        depth += 1
        j = parents[j]
    lx, ly = nodes[i, 0], nodes[i, 1]
    L = math.hypot(gx - lx, gy - ly)
    m = max(1, int(math.ceil(L / step)))
    out = np.empty((depth + m, 2))
    j = i
    for r in range(depth - 1, -1, -1):
        out[r, 0], out[r, 1] = nodes[j, 0], nodes[j, 1]
        j = parents[j]
    for k in range(m):
        s = (k + 1) / m
        out[depth + k, 0] = lx + s * (gx - lx)
        out[depth + k, 1] = ly + s * (gy - ly)
    return out


@njit(cache=True, nogil=True)
def _polyline_free(p, cx, cy, r2, x0, x1, y0, y1):  # pragma: no cover - compiled
    for i in range(p.shape[0] - 1):
        if not _segment_free_kernel(p[i, 0], p[i, 1], p[i + 1, 0], p[i + 1, 1], cx, cy, r2, x0, x1, y0, y1):
            return False
    return True


@njit(cache=True, nogil=True)
def _smoothed(nodes, parents, i, gx, gy, ext, do_shortcut, cx, cy, r2, x0, x1, y0, y1):  # pragma: no cover
    raw = branch_kernel(nodes, parents, i, gx, gy, ext)
    if not do_shortcut or raw.shape[0] <= 2:
        return raw, raw.copy()
    keep = shortcut_kernel(raw, cx, cy, r2, x0, x1, y0, y1)
    sc = np.empty((keep.shape[0], 2))
    for r in range(keep.shape[0]):
        sc[r, 0], sc[r, 1] = raw[keep[r], 0], raw[keep[r], 1]
    return raw, sc


@njit(cache=True, nogil=True)
def select_kernel(nodes, parents, order_idx, order_same, sigs, gx, gy, ext, do_shortcut, passes, alphas,
                  has_prev, switch_margin, cx, cy, r2, x0, x1, y0, y1):  # pragma: no cover - compiled
    """`RRTPlanner._select` for the 2-D RRT in a DiscWorld (without flip_detours): candidates in
    cost order (their node indices, same-as-previous flags, side signatures); the cheapest of each
    side class is shortcut, those within 4 % of the best (or on the previous sides) are
    tightened, the shortest wins with hysteresis towards the previous sides. Returns (raw, path)."""
    nc = order_idx.shape[0]
    rep = np.empty(nc, dtype=np.int64)
    rcost = np.empty(nc)
    nrep = 0
    have_same = not has_prev
    for o in range(nc):
        dup = False
        for r in range(nrep):
            eq = True
            for c in range(sigs.shape[1]):
                if sigs[rep[r], c] != sigs[o, c]:
                    eq = False
                    break
            if eq:
                dup = True
                break
        if dup:
            continue
        raw, sc = _smoothed(nodes, parents, order_idx[o], gx, gy, ext, do_shortcut, cx, cy, r2, x0, x1, y0, y1)
        rep[nrep] = o
        rcost[nrep] = _length(sc)
        nrep += 1
        have_same = have_same or order_same[o]
        if nrep >= 3 and have_same:
            break
    lowest = rcost[:nrep].min()
    # finalists: within 4 % of the lowest or on the previous sides, the two cheapest (stable order)
    f1, f2 = -1, -1
    for r in np.argsort(rcost[:nrep], kind="mergesort"):
        if rcost[r] <= 1.04 * lowest or order_same[rep[r]]:
            if f1 < 0:
                f1 = r
            elif f2 < 0:
                f2 = r
    best_raw = np.empty((0, 2))
    best_path = np.empty((0, 2))
    best_cost, best_same = np.inf, False
    same_raw = np.empty((0, 2))
    same_path = np.empty((0, 2))
    same_cost = np.inf
    for r in (f1, f2):
        if r < 0:
            continue
        o = rep[r]
        raw, path = _smoothed(nodes, parents, order_idx[o], gx, gy, ext, do_shortcut, cx, cy, r2, x0, x1, y0, y1)
        cost = rcost[r]
        if passes > 0:
            tight = tighten2d_kernel(np.ascontiguousarray(path), passes, alphas, cx, cy, r2, x0, x1, y0, y1)
            if _polyline_free(tight, cx, cy, r2, x0, x1, y0, y1):
                path, cost = tight, _length(tight)
        if cost < best_cost:
            best_raw, best_path, best_cost, best_same = raw, path, cost, order_same[o]
        if order_same[o] and cost < same_cost:
            same_raw, same_path, same_cost = raw, path, cost
    if has_prev and not best_same and same_cost < np.inf and same_cost <= best_cost * (1.0 + switch_margin):
        return same_raw, same_path
    return best_raw, best_path


@njit(cache=True, nogil=True)
def select_candidates_kernel(nodes, parents, cand_idx, cand_cost, cand_sw, cand_same, gx, gy, ext, do_shortcut,
                             passes, alphas, has_prev, switch_margin, cx, cy, r2, x0, x1, y0, y1):  # pragma: no cover
    """The eight cheapest goal candidates (stable order), their side signatures (winding
    differences to the cheapest in whole turns), then `select_kernel`."""
    order = np.argsort(cand_cost, kind="mergesort")[:8]
    no, k = order.shape[0], cand_sw.shape[1]
    sigs = np.empty((no, k), dtype=np.int64)
    idx = np.empty(no, dtype=np.int64)
    same = np.empty(no, dtype=np.bool_)
    for r in range(no):
        o = order[r]
        idx[r], same[r] = cand_idx[o], cand_same[o]
        for c in range(k):
            sigs[r, c] = np.int64(np.rint((cand_sw[o, c] - cand_sw[order[0], c]) / (2 * np.pi)))
    return select_kernel(nodes, parents, idx, same, sigs, gx, gy, ext, do_shortcut, passes, alphas, has_prev,
                         switch_margin, cx, cy, r2, x0, x1, y0, y1)


@njit(cache=True, nogil=True)
def as_poses_kernel(path, start_heading, goal_heading):  # pragma: no cover - compiled
    """(n, 2) path -> (n, 3) poses heading along the path, start / goal headings kept."""
    n = path.shape[0]
    out = np.zeros((n, 3))
    for i in range(n):
        out[i, 0], out[i, 1] = path[i, 0], path[i, 1]
    for i in range(n - 1):
        out[i, 2] = math.atan2(path[i + 1, 1] - path[i, 1], path[i + 1, 0] - path[i, 0])
    out[0, 2] = start_heading
    out[n - 1, 2] = goal_heading
    return out


@njit(cache=True, nogil=True)
def finish_kernel(path, raw, start_heading, goal_heading, knot_spacing, step, cx, cy, r2, x0, x1, y0, y1):  # pragma: no cover
    """What a found 2-D plan returns: corners and raw branch as poses, their lengths, the cubic
    spline's samples (`naokit.plan.spline`; k < 4 densified points: none, the caller falls back
    to `PathSpline`) and whether they are all free."""
    path3 = as_poses_kernel(path, start_heading, goal_heading)
    raw3 = as_poses_kernel(raw, start_heading, goal_heading)
    samples, k = _samples_2d_kernel(path, knot_spacing, step)
    ok = k >= 4 and _polyline_free(samples, cx, cy, r2, x0, x1, y0, y1)
    return path3, raw3, samples, k, ok, _length(path3), _length(raw3)
