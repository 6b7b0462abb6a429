"""Odometry correction table (report 4.1): the heading error of the odometry per walking speed.

The report surveyed 1 m straight walks per speed and planned a look-up table of the rotation
error to correct the odometry with; it then rejected the idea as treating symptoms. Here the
table is built and applied, to show what it does and does not do.

Table (JSON, written by `naokit walk odometry --out FILE`)::

    {"format": "naokit-odometry-lut", "version": 1, "robot": "...", "offsets": "...",
     "rotation": "legs", "model": "constant", "cv_rmse_deg_per_m": {"speed": 3.1, "linear": 3.0, "constant": 2.9},
     "rows": [{"mode": "forward", "speed_mm_s": 150.0, "heading_error_deg_per_m": -2.1,
               "std_deg_per_m": 0.3, "se_deg_per_m": 0.1, "runs": 5}, ...]}

A survey walk's error rate is (odometry heading change - true heading change) per metre of
odometry distance. The row value at a surveyed speed comes from one of three fits over the
survey walks (`model`): `speed` - the mean of that speed's walks (the report's table, one
number per speed), `linear` - one straight line rate = a + b x speed through all walks,
`constant` - one rate for every speed (all walks pooled). `auto` (the default) takes the fit
with the smallest leave-one-out prediction error on the survey walks themselves (each walk
predicted from the others), so pooling is used exactly when the speeds do not differ by more
than their scatter shows. `std_deg_per_m` is the scatter of that speed's walks,
`se_deg_per_m` the standard error of the row value. Only `heading_error_deg_per_m` and
`speed_mm_s` are needed to apply a table; the other keys are information, but for `rotation`:
the odometry the table was built for and corrects, "legs" (the report's: rotation from the joint
angles; the default when the key is missing) or "gyro" (rotation from the gyro,
`naokit.walk.odometry_gyro`).
Correction: over a walk at speed v that the odometry measured as d metres long, the odometry
heading is reduced by rate(v) x d; rate(v) is interpolated linearly between the rows and held
constant beyond the first and the last (`extrapolated` says so).

What the table cannot fix (the report's "symptoms"): the robot still walks the same curve -
only its belief about its heading is corrected, the walk itself is not straighter; the
run-to-run scatter around the mean stays (`evaluate` measures it: the scatter floor is what a
table that knew the held-out walks' own mean would leave, `best_ratio` predicts from the survey
alone how far a perfect table can bring the error down); it is valid for one robot, its current
joint offsets and the surveyed speeds and gaits only (a recalibration, a motor change, wear or
another walk parameter set invalidates it); distance errors are not corrected. Correcting the
cause - the joint offsets, `naokit legs` - fixes both the walk and the odometry.

A table that is not valid JSON, has the wrong format tag, no rows, an unknown mode, non-finite
or duplicated speeds is an `InputError` naming the file and the problem. No simulator import.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field
from pathlib import Path

from naokit.errors import InputError

FORMAT = "naokit-odometry-lut"
VERSION = 1
MODES = ("forward", "sideways", "turn")
MODELS = ("auto", "speed", "linear", "constant")
ROTATIONS = ("legs", "gyro")  # the odometry a table corrects (its rotation's source)
MIN_DISTANCE_M = 0.05  # survey walks shorter than this (odometry distance) are left out


@dataclass
class LutRow:
    mode: str
    speed_mm_s: float  # forward/sideways speed [mm/s], turn: [deg/s]
    heading_error_deg_per_m: float
    std_deg_per_m: float
    runs: int
    se_deg_per_m: float = 0.0


@dataclass
class OdometryLut:
    rows: list[LutRow]
    robot: str = ""
    offsets: str = ""
    model: str = "speed"
    cv_rmse_deg_per_m: dict = field(default_factory=dict)
    rotation: str = "legs"  # the odometry it corrects: "legs" (the report's) or "gyro" (odometry_gyro)

    def to_json(self) -> dict:
        return {"format": FORMAT, "version": VERSION, "robot": self.robot, "offsets": self.offsets,
                "rotation": self.rotation, "model": self.model, "cv_rmse_deg_per_m": self.cv_rmse_deg_per_m,
                "rows": [asdict(r) for r in self.rows]}

    def save(self, path: str | Path) -> Path:
        from naokit.fileio import atomic_write_text

        return atomic_write_text(path, json.dumps(self.to_json(), indent=2) + "\n")

    def rate(self, speed_mm_s: float, mode: str = "forward") -> tuple[float, bool]:
        """(heading error [deg per m of odometry distance], extrapolated) at `speed_mm_s`."""
        rows = sorted((r for r in self.rows if r.mode == mode), key=lambda r: r.speed_mm_s)
        if not rows:
            raise InputError(f"odometry table: no {mode!r} rows")
        if speed_mm_s <= rows[0].speed_mm_s:
            return rows[0].heading_error_deg_per_m, speed_mm_s < rows[0].speed_mm_s
        if speed_mm_s >= rows[-1].speed_mm_s:
            return rows[-1].heading_error_deg_per_m, speed_mm_s > rows[-1].speed_mm_s
        for a, b in zip(rows, rows[1:], strict=False):
            if a.speed_mm_s <= speed_mm_s <= b.speed_mm_s:
                f = (speed_mm_s - a.speed_mm_s) / (b.speed_mm_s - a.speed_mm_s)
                return a.heading_error_deg_per_m + f * (b.heading_error_deg_per_m - a.heading_error_deg_per_m), False
        raise AssertionError("unreachable")

    def corrected_heading_error(self, heading_error_deg: float, speed_mm_s: float, odometry_distance_m: float,
                                mode: str = "forward") -> float:
        """The odometry heading error of a walk after the correction (see the module docstring)."""
        r, _ = self.rate(speed_mm_s, mode)
        return heading_error_deg - r * odometry_distance_m


# --- fits ------------------------------------------------------------------------------------

def _mean(v: list[float]) -> float:
    return sum(v) / len(v)


def _std(v: list[float]) -> float:
    if len(v) < 2:
        return 0.0
    m = _mean(v)
    return math.sqrt(sum((x - m) ** 2 for x in v) / (len(v) - 1))


def _fit(model: str, pts: list[tuple[float, float]]):
    """`pts` = [(speed, rate)] -> (predict(speed) -> rate, se(speed) -> standard error), or None
    when the points do not determine the model."""
    if not pts:
        return None
    if model == "constant":
        m, s = _mean([r for _, r in pts]), _std([r for _, r in pts])
        return (lambda v: m), (lambda v: s / math.sqrt(len(pts)))
    if model == "speed":
        by: dict[float, list[float]] = {}
        for v, r in pts:
            by.setdefault(v, []).append(r)
        means = {v: _mean(rs) for v, rs in by.items()}
        ses = {v: _std(rs) / math.sqrt(len(rs)) for v, rs in by.items()}
        return (lambda v: means.get(v)), (lambda v: ses.get(v))
    if model == "linear":
        xs = [v for v, _ in pts]
        n, mx = len(pts), _mean(xs)
        sxx = sum((x - mx) ** 2 for x in xs)
        if n < 3 or sxx <= 0:
            return None
        my = _mean([r for _, r in pts])
        b = sum((x - mx) * (r - my) for x, r in pts) / sxx
        a = my - b * mx
        s2 = sum((r - a - b * x) ** 2 for x, r in pts) / (n - 2)
        return (lambda v: a + b * v), (lambda v: math.sqrt(s2 * (1.0 / n + (v - mx) ** 2 / sxx)))
    raise InputError(f"odometry table: unknown model {model!r} (expected one of {', '.join(MODELS)})")


def _cv_rmse(model: str, pts: list[tuple[float, float]]) -> float | None:
    """Leave-one-out RMS prediction error of `model` on the survey walks (None: not defined)."""
    errs = []
    for i, (v, r) in enumerate(pts):
        fit = _fit(model, pts[:i] + pts[i + 1:])
        p = fit[0](v) if fit else None
        if p is None:
            return None
        errs.append((p - r) ** 2)
    return math.sqrt(_mean(errs)) if errs else None


def survey_points(survey: dict[float, list[tuple[float, float]]]) -> list[tuple[float, float]]:
    """[(speed, heading error per m)] of the survey walks that finished (odometry distance > 5 cm)."""
    return [(float(v), e / d) for v in sorted(survey) for e, d in survey[v]
            if d > MIN_DISTANCE_M and math.isfinite(e) and math.isfinite(d)]


def build_lut(survey: dict[float, list[tuple[float, float]]], robot: str = "", offsets: str = "",
              model: str = "auto", rotation: str = "legs") -> OdometryLut:
    """Table from survey walks: {speed [mm/s]: [(heading error [deg], odometry distance [m]), ...]};
    `model` auto|speed|linear|constant (see the module docstring)."""
    if model not in MODELS:
        raise InputError(f"odometry table: unknown model {model!r} (expected one of {', '.join(MODELS)})")
    pts = survey_points(survey)
    if not pts:
        raise InputError("odometry table: no survey walk finished (all fell?) - nothing to build")
    cv = {m: _cv_rmse(m, pts) for m in ("speed", "linear", "constant")}
    if model == "auto":
        usable = {m: e for m, e in cv.items() if e is not None}
        # the simplest fit wins a tie: constant, linear, speed
        model = min(usable, key=lambda m: (usable[m], ("constant", "linear", "speed").index(m))) if usable else "speed"
    fit = _fit(model, pts)
    if fit is None:
        raise InputError(f"odometry table: the survey does not determine a {model!r} fit "
                         "(linear needs 3 walks at 2 speeds or more)")
    predict, se = fit
    rows = []
    for v in sorted({v for v, _ in pts}):
        rs = [r for u, r in pts if u == v]
        rows.append(LutRow("forward", v, float(predict(v)), _std(rs), len(rs), float(se(v))))
    return OdometryLut(rows, robot, offsets, model, {m: (round(e, 4) if e is not None else None) for m, e in cv.items()},
                       rotation)


# --- judging a table on held-out walks ---------------------------------------------------------

def expected_abs(mu: float, sigma: float) -> float:
    """E|X| for X ~ N(mu, sigma^2) (the folded normal's mean)."""
    if sigma <= 0:
        return abs(mu)
    z = mu / sigma
    return sigma * math.sqrt(2.0 / math.pi) * math.exp(-0.5 * z * z) + mu * math.erf(z / math.sqrt(2.0))


def best_ratio(survey: dict[float, list[tuple[float, float]]]) -> float | None:
    """From the survey alone: the smallest after/before ratio of the mean |heading error| that
    any per-speed correction can reach if the walks scatter normally around a per-speed mean:
    sum E|N(0, s_v)| / sum E|N(m_v, s_v)| over the speeds (m_v, s_v the survey's mean and std
    of the error at speed v). A ratio above 0.5 means halving is out of reach even for a
    perfect table: the systematic error is not large against the scatter."""
    num = den = 0.0
    for v in survey:
        e = [x for x, d in survey[v] if d > MIN_DISTANCE_M and math.isfinite(x)]
        if len(e) < 2:
            continue
        m, s = _mean(e), _std(e)
        num += expected_abs(0.0, s)
        den += expected_abs(m, s)
    return num / den if den > 0 else None


def evaluate(lut: OdometryLut, heldout: dict[float, list[tuple[float, float]]]) -> dict:
    """The table on held-out walks {speed: [(heading error [deg], odometry distance [m])]}: per
    speed and overall the mean |error| before and after, the signed mean (the systematic part,
    with its standard error) before and after, the held-out scatter (std) and the scatter floor
    (mean |error - the held-out walks' own mean|: what a per-speed table that knew that mean
    would leave)."""
    per_speed, before, after, floor = [], [], [], []
    for v in sorted(heldout):
        runs = [(e, d) for e, d in heldout[v] if math.isfinite(e)]
        if not runs:  # every walk fell
            per_speed.append({"speed_mm_s": v, "runs": 0, "extrapolated": lut.rate(v)[1]}
                             | dict.fromkeys(("heading_error_before_deg", "heading_error_after_deg", "mean_before_deg",
                                              "mean_after_deg", "se_mean_deg", "std_deg", "scatter_floor_deg")))
            continue
        b = [e for e, _ in runs]
        a = [lut.corrected_heading_error(e, v, d) for e, d in runs]
        mb, ma = _mean(b), _mean(a)
        fl = [abs(x - mb) for x in b]
        n = len(b)
        per_speed.append({"speed_mm_s": v, "runs": n, "extrapolated": lut.rate(v)[1],
                          "heading_error_before_deg": _mean([abs(x) for x in b]),
                          "heading_error_after_deg": _mean([abs(x) for x in a]),
                          "mean_before_deg": mb, "mean_after_deg": ma, "se_mean_deg": _std(b) / math.sqrt(n),
                          "std_deg": _std(b), "scatter_floor_deg": _mean(fl)})
        before += [abs(x) for x in b]
        after += [abs(x) for x in a]
        floor += fl
    if not before:
        return {"heading_error_before_deg": None, "heading_error_after_deg": None, "speeds": per_speed}
    rows = [r for r in per_speed if r["runs"]]
    return {"heading_error_before_deg": _mean(before), "heading_error_after_deg": _mean(after),
            "scatter_floor_deg": _mean(floor),
            "systematic_before_deg": math.sqrt(_mean([r["mean_before_deg"] ** 2 for r in rows])),
            "systematic_after_deg": math.sqrt(_mean([r["mean_after_deg"] ** 2 for r in rows])),
            "systematic_after_se_deg": math.sqrt(_mean([r["se_mean_deg"] ** 2 for r in rows])),
            "speeds": per_speed}


def load_lut(path: str | Path) -> OdometryLut:
    """Read and check a table; anything broken is an `InputError` naming `path`."""
    p = Path(path)
    try:
        data = json.loads(p.read_text())
    except FileNotFoundError:
        raise InputError(f"{p}: odometry table not found") from None
    except IsADirectoryError:
        raise InputError(f"{p}: is a folder, not an odometry table") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise InputError(f"{p}: not a readable JSON odometry table ({exc})") from None
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise InputError(f"{p}: not an odometry table (expected \"format\": \"{FORMAT}\")")
    if data.get("version") != VERSION:
        raise InputError(f"{p}: unsupported odometry table version {data.get('version')!r} (expected {VERSION})")
    raw = data.get("rows")
    if not isinstance(raw, list) or not raw:
        raise InputError(f"{p}: the odometry table has no rows")
    rows: list[LutRow] = []
    seen = set()
    for i, r in enumerate(raw):
        if not isinstance(r, dict):
            raise InputError(f"{p}: row {i} is not an object")
        mode = r.get("mode", "forward")
        if mode not in MODES:
            raise InputError(f"{p}: row {i}: unknown mode {mode!r} (expected one of {', '.join(MODES)})")
        vals = {}
        for key in ("speed_mm_s", "heading_error_deg_per_m"):
            v = r.get(key)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise InputError(f"{p}: row {i}: {key} must be a finite number, got {v!r}")
            vals[key] = float(v)
        if vals["speed_mm_s"] <= 0 and mode != "turn":
            raise InputError(f"{p}: row {i}: speed_mm_s must be positive")
        if (mode, vals["speed_mm_s"]) in seen:
            raise InputError(f"{p}: row {i}: speed {vals['speed_mm_s']} appears twice for mode {mode!r}")
        seen.add((mode, vals["speed_mm_s"]))

        def num(key, r=r):
            x = r.get(key, 0.0)
            return float(x) if isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) else 0.0

        runs = r.get("runs", 0)
        rows.append(LutRow(mode, vals["speed_mm_s"], vals["heading_error_deg_per_m"], num("std_deg_per_m"),
                           int(runs) if isinstance(runs, int) else 0, num("se_deg_per_m")))
    model = data.get("model", "speed")
    cv = data.get("cv_rmse_deg_per_m", {})
    rotation = data.get("rotation", "legs")
    if rotation not in ROTATIONS:
        raise InputError(f"{p}: unknown rotation {rotation!r} (expected one of {', '.join(ROTATIONS)})")
    return OdometryLut(rows, str(data.get("robot", "")), str(data.get("offsets", "")),
                       model if isinstance(model, str) else "speed", cv if isinstance(cv, dict) else {}, rotation)
