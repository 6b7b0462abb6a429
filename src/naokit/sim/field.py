"""The simulated field: geometry from the field models of `naokit.field` [m].

The scene draws the field named by `ModelParams.field` (default `naokit.field.DEFAULT_FIELD`,
`hsl2026-small`); the module constants below are those of the default field (kept for code
that places things relative to the goals). The field frame has its origin on the centre mark,
x towards the opponent goal, y to the left, z up. `field_line_segments(name)` lists every white
line as (x0, y0, x1, y1) centre-line segments of width `line_width`; the centre circle is
approximated by `CIRCLE_SEGMENTS` straight segments.
"""

from __future__ import annotations

from naokit.field import DEFAULT_FIELD, Field, load_field

_F = load_field(DEFAULT_FIELD)
FIELD_LENGTH = _F.length
FIELD_WIDTH = _F.width
LINE_WIDTH = _F.line_width
BORDER_STRIP = _F.border
PENALTY_AREA_LENGTH = _F.penalty_area_length
PENALTY_AREA_WIDTH = _F.penalty_area_width
GOAL_AREA_LENGTH = _F.goal_area_length
GOAL_AREA_WIDTH = _F.goal_area_width
CENTER_CIRCLE_DIAMETER = _F.center_circle_diameter
PENALTY_MARK_DISTANCE = _F.penalty_mark_distance  # from the goal line
PENALTY_MARK_SIZE = _F.mark_size
GOAL_INNER_WIDTH = _F.goal_inner_width
GOAL_POST_DIAMETER = _F.goal_post_diameter
GOAL_HEIGHT = _F.goal_height
BALL_RADIUS = 0.05
BALL_MASS = 0.044  # [kg]
CIRCLE_SEGMENTS = 96  # the circle drawn as a 96-gon (1.5 mm from the true circle at r = 0.725 m)


def field_model(name: str | Field | None = None) -> Field:
    """The field model for a name (None: the default field)."""
    if isinstance(name, Field):
        return name
    return load_field(name or DEFAULT_FIELD)


def field_line_segments(name: str | Field | None = None) -> list[tuple[float, float, float, float]]:
    """All white lines of the field as (x0, y0, x1, y1) segments along the line centres [m]."""
    return field_model(name).drawn_segments(CIRCLE_SEGMENTS)
