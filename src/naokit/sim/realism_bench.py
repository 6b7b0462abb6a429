"""Shared pieces of the realism benchmarks (`benchmarks/realism_*.py`).

* `walk_job(case, speed_mm_s, robot_seed, run_seed)` - one 1 m straight walk of the report's
  odometry protocol (Table 4.1: from (-3.2, 0) m towards the centre, factory offsets of
  `robot_seed`) under the realism `case` ("ideal", "realistic" or "off:SOURCE"); a top-level
  function, so `naokit.executor` can run many of them on worker processes. Returns the
  odometry heading error [rad] and whether the robot fell.
* `variance_shares(...)` - each source's share of the spread (1 - var(without it) / var(all
  on)) with a paired bootstrap confidence interval: run k of every case uses the same run seed,
  so resampling run indices keeps the pairs together.
* `runs_for_halfwidth(...)`, `runs_for_power(...)` - how many runs a metric needs (a CI
  half-width shrinks as 1/sqrt(n); a two-sample comparison's power from the measured effect).
* `tables_text(result)` - the plain-text form of a benchmark result's `"tables"` (`naokit.benchmark`).
"""

from __future__ import annotations

import math

import numpy as np

from naokit.benchmark import tables_text  # noqa: F401 (re-exported for the realism benchmarks)
from naokit.errors import InputError
from naokit.sim.realism import SOURCES, Realism, use

REPORT_START_MM = (-3200.0, 0.0)  # report 4.1: the penalty mark, towards the centre


def realism_of(case: str) -> Realism:
    """'ideal', 'realistic' or 'off:SOURCE' -> a `Realism` (`InputError` naming the choices)."""
    if case == "ideal":
        return Realism.ideal()
    if case == "realistic":
        return Realism.realistic()
    if case.startswith("off:"):
        return Realism.realistic(off=(case[4:],))  # InputError for an unknown source
    raise InputError(f"unknown case {case!r}; expected ideal, realistic or off:SOURCE "
                     f"(SOURCE one of {', '.join(SOURCES)})")


def walk_job(case: str, speed_mm_s: float, robot_seed: int, run_seed: int, distance_mm: float = 1000.0) -> dict:
    """One walk of the odometry survey under `case` (see the module docstring)."""
    from naokit.walk.evaluation import evaluate_straight_walk

    with use(realism_of(case)):
        res = evaluate_straight_walk(speed_mm_s, distance_mm, 1, "factory", None, robot_seed,
                                     start_mm=REPORT_START_MM, heading=0.0, run_seed=run_seed)
    r = res.runs[0]
    return {"heading_error_rad": math.radians(r.odometry_heading_error_deg), "fell": bool(r.fell),
            "deviation_deg_per_mm": r.deviation_deg_per_mm}


def _std(x: np.ndarray, axis=-1) -> np.ndarray:
    return np.std(x, axis=axis, ddof=1)


def bootstrap_std(values, n_boot: int = 2000, seed: int = 0, level: float = 0.95) -> tuple[float, float, float]:
    """Sample std of `values` and its percentile bootstrap CI."""
    v = np.asarray(values, dtype=float)
    if len(v) < 2:
        raise InputError("a spread needs at least two runs")
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, len(v), (n_boot, len(v)))
    b = _std(v[idx])
    a = (1.0 - level) / 2.0
    return float(_std(v)), float(np.quantile(b, a)), float(np.quantile(b, 1.0 - a))


def variance_shares(all_on, without: dict[str, list], n_boot: int = 2000, seed: int = 0,
                    level: float = 0.95) -> dict[str, dict]:
    """Share of each source in the variance of `all_on`: 1 - var(without[s]) / var(all_on), in %,
    with a paired percentile bootstrap CI (run k of every list is the same run seed; runs where
    any of the pair fell are dropped by the caller, so the lists have equal length)."""
    base = np.asarray(all_on, dtype=float)
    n = len(base)
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, n, (n_boot, n))
    vb = np.var(base[idx], axis=1, ddof=1)
    a = (1.0 - level) / 2.0
    out = {}
    for s, vals in without.items():
        w = np.asarray(vals, dtype=float)
        if len(w) != n:
            raise InputError(f"source {s!r}: {len(w)} runs, expected {n} (paired runs)")
        share = 100.0 * (1.0 - np.var(w, ddof=1) / np.var(base, ddof=1))
        with np.errstate(divide="ignore", invalid="ignore"):
            sb = 100.0 * (1.0 - np.var(w[idx], axis=1, ddof=1) / vb)
        sb = sb[np.isfinite(sb)]  # a resample of identical runs has no spread
        lo, hi = (float(np.quantile(sb, a)), float(np.quantile(sb, 1.0 - a))) if len(sb) else (math.nan, math.nan)
        out[s] = {"share_pct": float(share), "ci_low": lo, "ci_high": hi, "std_without": float(np.std(w, ddof=1))}
    return out


def runs_for_halfwidth(n: int, halfwidth: float, target: float) -> int | None:
    """Runs for a CI of half-width `target`, given `halfwidth` measured at n runs (~1/sqrt(n))."""
    if not math.isfinite(halfwidth) or target <= 0:
        return None
    if halfwidth <= 0:
        return n
    return int(math.ceil(n * (halfwidth / target) ** 2))


def runs_for_power(effect_d: float, alpha: float = 0.05, power: float = 0.8) -> int | None:
    """Runs per case for a one-sided two-sample t-test to detect a standardised effect `effect_d`
    (Cohen's d from the measured means and pooled std) at `alpha` with `power` (normal
    approximation n = 2 ((z_a + z_b) / d)^2, plus one run for the t distribution)."""
    from scipy.stats import norm

    if not math.isfinite(effect_d) or effect_d == 0:
        return None
    z = norm.ppf(1.0 - alpha) + norm.ppf(power)
    return int(math.ceil(2.0 * (z / abs(effect_d)) ** 2)) + 1


def runs_for_proportions(p1: float, p2: float, alpha: float = 0.05, power: float = 0.8) -> int | None:
    """Trials per arm for a one-sided two-proportion z-test of fall rates p1 vs p2 (Fleiss)."""
    from scipy.stats import norm

    if p1 == p2:
        return None
    za, zb = norm.ppf(1.0 - alpha), norm.ppf(power)
    pm = 0.5 * (p1 + p2)
    num = za * math.sqrt(2 * pm * (1 - pm)) + zb * math.sqrt(p1 * (1 - p1) + p2 * (1 - p2))
    return int(math.ceil((num / abs(p1 - p2)) ** 2))


def runs_for_power_paired(effect_dz: float, alpha: float = 0.05, power: float = 0.8) -> int | None:
    """Pairs for a one-sided paired t-test to detect a standardised mean difference `effect_dz`
    (mean / std of the paired differences) at `alpha` with `power`: the smallest n whose power
    under the noncentral t distribution (df n - 1, noncentrality d_z sqrt(n)) reaches `power`."""
    from scipy.stats import nct
    from scipy.stats import t as student_t

    if not math.isfinite(effect_dz) or effect_dz == 0:
        return None
    d = abs(effect_dz)
    for n in range(2, 100_000):
        if 1.0 - nct.cdf(student_t.ppf(1.0 - alpha, n - 1), n - 1, d * math.sqrt(n)) >= power:
            return n
    return None
