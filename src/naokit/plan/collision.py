"""Collision model shared by every planner: inflated discs inside a rectangle.

`DiscWorld` is naokit's `ValidityChecker` (`naokit.plan.validity`: bounds, points_free,
segments_free, plus the optional explain / centers / segment_free).

The robot is a disc of radius `robot_radius`; each obstacle disc is inflated by that radius
(plus an optional `clearance`), so the robot becomes a point. A point is free if it is inside
the field bounds and outside every inflated disc (strictly: distance >= inflated radius); a
straight segment is free if every point of it is (exact test via the closest point of the
segment to each centre - no sampling). Every check takes a whole batch (one call checks a
batch of extensions) and runs as a compiled loop (numba) with an early exit per segment.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from naokit.plan.scene import Scene

# ---------------------------------------------------------------- compiled kernels
# One segment test (`_segment_free_kernel`: the box, then the closest point to each centre,
# `_hits_disc`, with an early exit at the first disc that blocks) serves every batch form
# (segments, fans, polylines) and the smoothing and RRT kernels; compiled with numba because the
# numpy form computes every segment against every disc and pays ~15 array operations of call
# overhead per query, which dominated the RRT's time.


@njit(cache=True, nogil=True)
def _hits_disc(ax, ay, dx, dy, dd, cx, cy, r2):  # pragma: no cover - compiled
    """The segment from (ax, ay) along (dx, dy) (dd = its squared length, 1 for a point) passes
    strictly inside the disc at (cx, cy) of squared radius r2: its closest point to the centre."""
    qx, qy = cx - ax, cy - ay
    t = (qx * dx + qy * dy) / dd
    if t < 0.0:
        t = 0.0
    elif t > 1.0:
        t = 1.0
    ex, ey = qx - t * dx, qy - t * dy
    return ex * ex + ey * ey < r2


@njit(cache=True, nogil=True)
def _segments_free_kernel(a, b, cx, cy, r2, x0, x1, y0, y1):  # pragma: no cover - compiled
    out = np.empty(a.shape[0], dtype=np.bool_)
    for i in range(a.shape[0]):
        out[i] = _segment_free_kernel(a[i, 0], a[i, 1], b[i, 0], b[i, 1], cx, cy, r2, x0, x1, y0, y1)
    return out


@njit(cache=True, nogil=True)
def _points_free_kernel(p, cx, cy, r2, x0, x1, y0, y1):  # pragma: no cover - compiled
    n = p.shape[0]
    out = np.empty(n, dtype=np.bool_)
    for i in range(n):
        px, py = p[i, 0], p[i, 1]
        free = x0 <= px <= x1 and y0 <= py <= y1
        if free:
            for j in range(cx.shape[0]):
                ex, ey = px - cx[j], py - cy[j]
                if ex * ex + ey * ey < r2[j]:
                    free = False
                    break
        out[i] = free
    return out


@njit(cache=True, nogil=True)
def _segment_free_kernel(ax, ay, bx, by, cx, cy, r2, x0, x1, y0, y1):  # pragma: no cover - compiled
    if not (x0 <= ax <= x1 and x0 <= bx <= x1 and y0 <= ay <= y1 and y0 <= by <= y1):
        return False
    dx, dy = bx - ax, by - ay
    dd = dx * dx + dy * dy
    if dd == 0.0:
        dd = 1.0
    for j in range(cx.shape[0]):
        if _hits_disc(ax, ay, dx, dy, dd, cx[j], cy[j], r2[j]):
            return False
    return True


@njit(cache=True, nogil=True)
def _blocking_kernel(ax, ay, bx, by, cx, cy, r2):  # pragma: no cover - compiled
    dx, dy = bx - ax, by - ay
    dd = dx * dx + dy * dy
    if dd == 0.0:
        dd = 1.0
    out = np.empty(cx.shape[0], dtype=np.bool_)
    for j in range(cx.shape[0]):
        out[j] = _hits_disc(ax, ay, dx, dy, dd, cx[j], cy[j], r2[j])
    return out


@njit(cache=True, nogil=True)
def _fan_free_kernel(ax, ay, bs, cx, cy, r2, x0, x1, y0, y1):  # pragma: no cover - compiled
    out = np.empty(bs.shape[0], dtype=np.bool_)
    for i in range(bs.shape[0]):
        out[i] = _segment_free_kernel(ax, ay, bs[i, 0], bs[i, 1], cx, cy, r2, x0, x1, y0, y1)
    return out


def _xy(p) -> np.ndarray:
    """Points as an (n, 2) float array (x, y of (n, >=2) rows; a flat array is read as pairs)."""
    a = np.asarray(p, dtype=np.float64)
    return a[:, :2] if a.ndim == 2 else a.reshape(-1, 2)


class DiscWorld:
    """Inflated obstacle discs (k of them) and the box the robot's centre may use."""

    def __init__(self, obstacles: np.ndarray, bounds: tuple[float, float, float, float], inflate: float):
        obs = np.array(obstacles, dtype=float).reshape(-1, 3)  # an own copy
        self.centers = obs[:, :2]
        self.radii = obs[:, 2] + float(inflate)
        self.radii2 = self.radii**2
        x0, x1, y0, y1 = bounds
        self.bounds = (float(x0), float(x1), float(y0), float(y1))
        # the kernels' contiguous columns
        self._kx, self._ky, self._kr2 = obs[:, 0].copy(), obs[:, 1].copy(), self.radii2

    @classmethod
    def from_scene(cls, scene: Scene, clearance: float = 0.0, obstacles: np.ndarray | None = None) -> DiscWorld:
        obs = scene.obstacle_array() if obstacles is None else obstacles
        return cls(obs, scene.field.bounds(scene.robot_radius), scene.robot_radius + clearance)

    @property
    def lo(self) -> np.ndarray:
        """(xmin, ymin) [m] of the box the robot's centre may use."""
        return np.array([self.bounds[0], self.bounds[2]])

    @property
    def hi(self) -> np.ndarray:
        """(xmax, ymax) [m]."""
        return np.array([self.bounds[1], self.bounds[3]])

    @property
    def k(self) -> int:
        return len(self.radii)

    def explain(self, p, what: str) -> str | None:
        """Why point `p` is not free (outside the box / inside disc i), or None if it is free."""
        x, y = float(p[0]), float(p[1])
        xmin, xmax, ymin, ymax = self.bounds
        if not (xmin <= x <= xmax and ymin <= y <= ymax):
            return (f"{what} ({x:.3f}, {y:.3f}) is outside the field: the robot's centre must stay in "
                    f"x [{xmin:.2f}, {xmax:.2f}], y [{ymin:.2f}, {ymax:.2f}] m")
        if self.k:
            d = np.hypot(self.centers[:, 0] - x, self.centers[:, 1] - y)
            bad = np.nonzero(d < self.radii)[0]
            if len(bad):
                i = int(bad[0])
                return (f"{what} ({x:.3f}, {y:.3f}) is inside obstacle {i} at ({self.centers[i, 0]:.3f}, "
                        f"{self.centers[i, 1]:.3f}): {d[i]:.3f} m from its centre, the robot needs "
                        f"{self.radii[i]:.3f} m")
        return None

    def points_free(self, p: np.ndarray) -> np.ndarray:
        """(n, 2) points -> (n,) bool, True where the point is free."""
        x0, x1, y0, y1 = self.bounds
        return _points_free_kernel(_xy(p), self._kx, self._ky, self._kr2, x0, x1, y0, y1)

    def segments_free(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Segments a[i] -> b[i], (n, 2) each -> (n,) bool, True where the whole segment is free
        (exact: closest point of the segment to each centre - no sampling)."""
        x0, x1, y0, y1 = self.bounds
        return _segments_free_kernel(_xy(a), _xy(b), self._kx, self._ky, self._kr2, x0, x1, y0, y1)

    def segment_free(self, a, b) -> bool:
        """One segment a -> b."""
        x0, x1, y0, y1 = self.bounds
        return _segment_free_kernel(float(a[0]), float(a[1]), float(b[0]), float(b[1]), self._kx, self._ky,
                                    self._kr2, x0, x1, y0, y1)

    def fan_free(self, a, bs: np.ndarray) -> np.ndarray:
        """Segments from one point `a` to each of `bs` (n, 2) -> (n,) bool."""
        x0, x1, y0, y1 = self.bounds
        return _fan_free_kernel(float(a[0]), float(a[1]), _xy(bs), self._kx, self._ky, self._kr2, x0, x1, y0, y1)

    def polyline_free(self, pts: np.ndarray) -> bool:
        pts = np.asarray(pts, dtype=float)[:, :2]
        if len(pts) < 2:
            return bool(self.points_free(pts).all())
        return bool(self.segments_free(pts[:-1], pts[1:]).all())

    def blocking(self, a, b) -> np.ndarray:
        """Indices of the inflated discs the segment a -> b passes through."""
        return np.nonzero(_blocking_kernel(float(a[0]), float(a[1]), float(b[0]), float(b[1]), self._kx, self._ky,
                                           self._kr2))[0]


@njit(cache=True, nogil=True)
def _length_kernel(p):  # pragma: no cover - compiled
    L = 0.0
    for i in range(p.shape[0] - 1):
        L += math.hypot(p[i + 1, 0] - p[i, 0], p[i + 1, 1] - p[i, 1])
    return L


def polyline_length(pts: np.ndarray) -> float:
    """Length [m] of an (n, >=2) polyline, x-y only."""
    pts = np.asarray(pts, dtype=float)
    if len(pts) < 2:
        return 0.0
    return float(_length_kernel(pts))


@njit(cache=True, nogil=True)
def _resample_kernel(pts, max_seg, wrap_col):  # pragma: no cover - compiled
    n, d = pts.shape
    cnt = np.empty(n - 1, dtype=np.int64)
    total = 0
    for i in range(n - 1):
        L = math.hypot(pts[i + 1, 0] - pts[i, 0], pts[i + 1, 1] - pts[i, 1])
        m = max(1, int(math.ceil(L / max_seg)))
        cnt[i] = m
        total += m
    out = np.empty((total, d))
    r = 0
    for i in range(n - 1):
        m = cnt[i]
        for c in range(d):
            dv = pts[i + 1, c] - pts[i, c]
            if wrap_col and c == 2:
                dv = (dv + math.pi) % (2 * math.pi) - math.pi
            for j in range(m):
                out[r + j, c] = pts[i, c] + ((j + 1) / m) * dv
        r += m
    return out


def resample_segments(pts: np.ndarray, max_seg: float, wrap_heading: bool = False) -> np.ndarray:
    """Points along the polyline (n, d) every <= `max_seg` [m] (x-y length), first point excluded:
    segment i is cut into m_i = max(1, ceil(L_i / max_seg)) equal pieces (at fractions 1/m_i ..
    m_i/m_i). With `wrap_heading`, column 2 is a heading interpolated the shorter way round."""
    pts = np.ascontiguousarray(pts, dtype=np.float64)
    return _resample_kernel(pts, float(max_seg), bool(wrap_heading and pts.shape[1] > 2))
