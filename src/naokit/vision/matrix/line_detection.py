"""Field-line points in a camera image: green/white segmentation and scan lines.

Like the scan-line detectors of the SPL teams, the image is scanned along every `step`-th
column (and row): a run of white pixels with field green on both sides, at most `max_width`
pixels long, is a piece of a field line; its centre, with both edges located to a fraction of
a pixel at the white threshold (linear interpolation of the brightness between the last green
and the first white pixel), is one line point. Vertical scans find lines running across the
image, horizontal scans lines running along it.

Segmentation (8-bit RGB): white = brightness Y >= `white_y` and chroma (max - min channel) <=
`white_chroma`; green = G - max(R, B) >= `green_margin`. Runs whose ends are not green within
`gap` pixels (sky, goal posts seen against the background, the image border) are dropped.

Returns pixel coordinates (u, v) in OpenCV's convention (pixel centres at integers).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from naokit.errors import InputError


@dataclass(frozen=True)
class LineDetectorParams:
    step: int = 4  # scan every step-th column / row [px]
    white_y: float = 175.0  # brightness threshold of white [0-255]
    white_chroma: float = 70.0
    green_margin: float = 25.0
    gap: int = 3  # green must be within this many pixels of a run's ends
    max_width_frac: float = 0.12  # longest run, fraction of the image height


def _luma(rgb: np.ndarray) -> np.ndarray:
    return rgb[..., 0] * 0.299 + rgb[..., 1] * 0.587 + rgb[..., 2] * 0.114


def _scan(y: np.ndarray, white: np.ndarray, green: np.ndarray, thr: float, gap: int, max_w: int) -> np.ndarray:
    """Runs along axis 1 of (L, N) arrays -> (K, 2) [line index, subpixel centre along the line]."""
    n_lines, n = white.shape
    pad = np.zeros((n_lines, 1), dtype=np.int8)
    d = np.diff(np.concatenate([pad, white.astype(np.int8), pad], axis=1), axis=1)
    sl, si = np.nonzero(d == 1)  # run starts (first white index)
    el, ei = np.nonzero(d == -1)  # run ends (first index after the run)
    if sl.size == 0:
        return np.zeros((0, 2))
    length = ei - si
    ok = (length <= max_w) & (si >= 1) & (ei <= n - 1)
    # green within `gap` pixels before the start and after the end
    g_before = np.zeros(sl.size, dtype=bool)
    g_after = np.zeros(sl.size, dtype=bool)
    for k in range(1, gap + 1):
        b = np.clip(si - k, 0, n - 1)
        a = np.clip(ei - 1 + k, 0, n - 1)
        g_before |= green[sl, b] & (si - k >= 0)
        g_after |= green[sl, a] & (ei - 1 + k <= n - 1)
    ok &= g_before & g_after
    sl, si, ei = sl[ok], si[ok], ei[ok]
    if sl.size == 0:
        return np.zeros((0, 2))
    y0, y1 = y[sl, si - 1], y[sl, si]  # below / above the threshold
    t0 = (si - 1) + np.clip((thr - y0) / np.maximum(y1 - y0, 1e-6), 0.0, 1.0)
    z0, z1 = y[sl, ei - 1], y[sl, ei]  # above / below
    t1 = (ei - 1) + np.clip((z0 - thr) / np.maximum(z0 - z1, 1e-6), 0.0, 1.0)
    return np.column_stack([sl, 0.5 * (t0 + t1)])


def detect_line_points(rgb: np.ndarray, params: LineDetectorParams | None = None) -> np.ndarray:
    """(N, 2) pixel coordinates (u, v) of field-line centre points in an RGB uint8 image."""
    return detect_line_scans(rgb, params)[0]


def detect_line_scans(rgb: np.ndarray, params: LineDetectorParams | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Line centre points (N, 2) and, per point, whether it came from a vertical scan (a column:
    its v is the run centre) or a horizontal one (a row: its u is the run centre)."""
    p = params or LineDetectorParams()
    img = np.asarray(rgb)
    if img.ndim != 3 or img.shape[2] != 3:
        raise InputError(f"line detection: expected an RGB image (H, W, 3), got shape {img.shape}")
    f = img.astype(np.float32)
    y = _luma(f)
    chroma = f.max(axis=2) - f.min(axis=2)
    white = (y >= p.white_y) & (chroma <= p.white_chroma)
    green = (f[..., 1] - np.maximum(f[..., 0], f[..., 2])) >= p.green_margin
    h, w = y.shape
    max_w = max(3, int(p.max_width_frac * h))
    cols = np.arange(p.step // 2, w, p.step)
    rows = np.arange(p.step // 2, h, p.step)
    out, vertical = [], []
    v = _scan(y[:, cols].T, white[:, cols].T, green[:, cols].T, p.white_y, p.gap, max_w)  # along columns
    if len(v):
        out.append(np.column_stack([cols[v[:, 0].astype(int)], v[:, 1]]))
        vertical.append(np.ones(len(v), dtype=bool))
    hz = _scan(y[rows, :], white[rows, :], green[rows, :], p.white_y, p.gap, max_w)  # along rows
    if len(hz):
        out.append(np.column_stack([hz[:, 1], rows[hz[:, 0].astype(int)]]))
        vertical.append(np.zeros(len(hz), dtype=bool))
    if not out:
        return np.zeros((0, 2)), np.zeros(0, dtype=bool)
    return np.concatenate(out).astype(float), np.concatenate(vertical)
