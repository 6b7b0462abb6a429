"""The NAO's head pitch range as a function of head yaw (the shell's anti-collision limits).

The joints alone allow HeadYaw +-119.5 deg and HeadPitch -38.5 .. 29.5 deg, but with the head
turned the head's shell meets the shoulders' shell, so the manufacturer limits the pitch
according to the yaw. The table below is Aldebaran's ("Head joints - Anti collision
limitation", doc.aldebaran.com/2-5/family/nao_t2/joints_t2.html, also for the NAO V5/V6
heads): HeadYaw, HeadPitch min, HeadPitch max [deg], the limits in between interpolated
linearly (as NAOqi's motion module does). Pitch positive = looking down.

LoLA does not enforce these limits (NAOqi's ALMotion did): a program that sends a pose
outside them drives the head into the shell. Planners (the field-line head sweep, chessboard
head poses) keep their poses inside `head_pitch_range(yaw)`.
"""

from __future__ import annotations

import math

import numpy as np

# HeadYaw, HeadPitch min, HeadPitch max [deg] (Aldebaran, see the module docstring)
ANTI_COLLISION_DEG = np.array([
    (-119.52, -25.73, 18.91),
    (-87.49, -18.91, 11.46),
    (-62.45, -24.64, 17.19),
    (-51.74, -27.50, 18.91),
    (-43.32, -31.40, 21.20),
    (-27.85, -38.50, 24.18),
    (0.0, -38.50, 29.51),
    (27.85, -38.50, 24.18),
    (43.32, -31.40, 21.20),
    (51.74, -27.50, 18.91),
    (62.45, -24.64, 17.19),
    (87.49, -18.91, 11.46),
    (119.52, -25.73, 18.91),
])
_YAW = np.radians(ANTI_COLLISION_DEG[:, 0])
_LO = np.radians(ANTI_COLLISION_DEG[:, 1])
_HI = np.radians(ANTI_COLLISION_DEG[:, 2])
HEAD_YAW_LIMIT = math.radians(119.52)


def head_pitch_range(head_yaw: float) -> tuple[float, float]:
    """(min, max) HeadPitch [rad] allowed at this HeadYaw [rad]; a yaw beyond the joint's range
    is an error (ValueError): no pitch is safe there."""
    y = float(head_yaw)
    if not math.isfinite(y) or abs(y) > HEAD_YAW_LIMIT + 1e-9:
        raise ValueError(f"HeadYaw {y!r} rad is outside the NAO's +-{HEAD_YAW_LIMIT:.4f} rad")
    return float(np.interp(y, _YAW, _LO)), float(np.interp(y, _YAW, _HI))


def within_head_limits(head_yaw: float, head_pitch: float, margin: float = 0.0) -> bool:
    """True if (yaw, pitch) [rad] lies inside the anti-collision range shrunk by `margin` [rad]."""
    if not (math.isfinite(head_yaw) and math.isfinite(head_pitch)) or abs(head_yaw) > HEAD_YAW_LIMIT:
        return False
    lo, hi = head_pitch_range(head_yaw)
    return lo + margin <= head_pitch <= hi - margin


def clamp_head_pitch(head_yaw: float, head_pitch: float, margin: float = 0.0) -> float:
    """`head_pitch` [rad] moved into the range allowed at `head_yaw` (shrunk by `margin`)."""
    lo, hi = head_pitch_range(max(-HEAD_YAW_LIMIT, min(HEAD_YAW_LIMIT, head_yaw)))
    return float(min(max(head_pitch, lo + margin), hi - margin))
