"""The odometry correction table's walks on the simulated NAO (report 4.1 protocol): survey walks
that build the table, held-out walks that judge it, and the same held-out walks with the cause
corrected (the robot's true joint offsets as its calibration, or a calibration file).

Every walk is `naokit.walk.evaluation.evaluate_straight_walk` from the penalty mark (-3.2, 0) m
towards the centre; the ground truth is MuJoCo's torso pose, the odometry the engine's own
(measured joints + FSR support foot), so the table is judged on walks it was not built from
and never on a model of itself. Survey walks use run seed = robot seed, held-out walks robot
seed + `HELDOUT_RUN_SEED` (their noise streams, start jitter and per-run realism draws differ;
the robot - its encoder offsets - is the same). The first k walks of an n-walk call are the
walks of a k-walk call (the plan is drawn in order), so a survey can be cut down afterwards.

A walk's record (`walk_record`): heading error [deg] of the report's odometry (rotation from
the legs) and of the gyro rotation (`naokit.walk.odometry_gyro`, the same walk; `gyro_fallback`:
no standstill bias, the legs' rotation used), odometry distance [m], achieved speed [mm/s],
duration [s], true heading change [deg], path deviation [deg/mm], fell.
"""

from __future__ import annotations

from naokit.walk.evaluation import evaluate_straight_walk
from naokit.walk.odometry_lut import OdometryLut, best_ratio, evaluate

HELDOUT_RUN_SEED = 10_000  # held-out walks of the same robot use run seed robot seed + this
PENALTY_MARK_MM = (-3200.0, 0.0)


LEGS, GYRO = "heading_error_deg", "gyro_heading_error_deg"  # a record's error keys per odometry rotation
ROTATION_KEYS = {"legs": LEGS, "gyro": GYRO}


def walk_record(r) -> dict:
    gyro = r.odometry_gyro_heading_error_deg
    return {"heading_error_deg": r.odometry_heading_error_deg, "odometry_distance_m": r.odometry_distance_m,
            # the gyro rotation's error; without a standstill bias it fell back to the legs' (gyro_fallback)
            "gyro_heading_error_deg": r.odometry_heading_error_deg if gyro is None else gyro,
            "gyro_fallback": gyro is None,
            "achieved_speed_mm_s": r.achieved_speed_mm_s, "duration_s": r.duration_s,
            "true_heading_change_deg": r.true_heading_change_deg, "deviation_deg_per_mm": r.deviation_deg_per_mm,
            "fell": bool(r.fell)}


def walks(speed_mm_s: float, runs: int, distance_mm: float, offsets: str, seed: int, params=None,
          run_seed: int | None = None, calibration: str | None = None, calibration_obj=None, executor=None) -> list[dict]:
    """`runs` 1 m (`distance_mm`) walks of robot `seed` at one speed -> their records."""
    res = evaluate_straight_walk(speed_mm_s, distance_mm, runs, offsets, calibration, seed, params,
                                 start_mm=PENALTY_MARK_MM, heading=0.0, run_seed=run_seed,
                                 calibration_obj=calibration_obj, executor=executor)
    return [walk_record(r) for r in res.runs]


def pairs(records: list[dict], key: str = LEGS) -> list[tuple[float, float]]:
    """(heading error, odometry distance) of the walks that did not fall (what a table uses);
    `key` the odometry rotation's error (LEGS: the report's, GYRO)."""
    return [(r[key], r["odometry_distance_m"]) for r in records if not r["fell"]]


def survey_walks(speeds_mm_s, runs: int, distance_mm: float, offsets: str, seed: int, params=None,
                 calibration: str | None = None, executor=None) -> dict[float, list[dict]]:
    """Survey walks per speed {speed: [record]} (run seed = robot seed)."""
    return {float(v): walks(v, runs, distance_mm, offsets, seed, params, None, calibration, executor=executor)
            for v in speeds_mm_s}


def oracle_calibration(offsets: str, seed: int):
    """The robot's true joint offsets as its calibration: the best any leg calibration can do."""
    from naokit.robot.calibration import JointCalibration
    from naokit.walk import simio

    return JointCalibration(simio.faults_for(offsets, seed).encoder_offsets)


def heldout_walks(speeds_mm_s, runs: int, distance_mm: float, offsets: str, seed: int, params=None,
                  calibration: str | None = None, oracle: bool = True, oracle_runs: int | None = None,
                  executor=None) -> dict[str, dict[float, list[dict]]]:
    """Held-out walks {"plain"|"oracle"|"calibration": {speed: [record]}}: the robot as it is
    (what the table corrects), with its true offsets as calibration (`oracle`, first
    `oracle_runs` walks) and with a `calibration` file (if given), all on the same run seeds."""
    rs = seed + HELDOUT_RUN_SEED
    out: dict[str, dict[float, list[dict]]] = {"plain": {}}
    for v in speeds_mm_s:
        v = float(v)
        out["plain"][v] = walks(v, runs, distance_mm, offsets, seed, params, rs, executor=executor)
        if oracle:
            out.setdefault("oracle", {})[v] = walks(v, oracle_runs or runs, distance_mm, offsets, seed, params, rs,
                                                    calibration_obj=oracle_calibration(offsets, seed), executor=executor)
        if calibration:
            out.setdefault("calibration", {})[v] = walks(v, runs, distance_mm, offsets, seed, params, rs,
                                                         calibration=calibration, executor=executor)
    return out


def _mean_abs(records: list[dict], key: str) -> float | None:
    ok = [abs(r[key]) for r in records if not r["fell"] and r.get(key) is not None]
    return sum(ok) / len(ok) if ok else None


def judge(lut: OdometryLut, held: dict[str, dict[float, list[dict]]], survey: dict[float, list[dict]] | None = None,
          key: str = LEGS) -> dict:
    """The `--apply-lut` result: `evaluate` on the plain held-out walks, plus per speed and
    overall the path deviation and the cause corrected (oracle / calibration file), falls,
    and (given the survey) the best ratio a perfect table could reach (`best_ratio`); `key` the
    odometry rotation whose error is judged (LEGS or GYRO), the other one's mean |error| on the
    same walks is added as `heading_error_legs_deg` / `heading_error_gyro_deg`."""
    plain = held["plain"]
    res = evaluate(lut, {v: pairs(rs, key) for v, rs in plain.items()})
    for rot, k in ROTATION_KEYS.items():
        res[f"heading_error_{rot}_deg"] = _mean_abs([r for rs in plain.values() for r in rs], k)
    falls = 0
    by_speed = {r["speed_mm_s"]: r for r in res["speeds"]}
    for v, rs in plain.items():
        row = by_speed[v]
        row["falls"] = sum(r["fell"] for r in rs)
        row["path_deviation_deg_per_mm"] = _mean_abs(rs, "deviation_deg_per_mm")
        falls += row["falls"]
        for label in ("oracle", "calibration"):
            if label in held:
                row[f"heading_error_{label}_deg"] = _mean_abs(held[label][v], key)
                row[f"path_deviation_{label}_deg_per_mm"] = _mean_abs(held[label][v], "deviation_deg_per_mm")
                falls += sum(r["fell"] for r in held[label][v])
    for label in ("oracle", "calibration"):
        if label in held:
            allr = [r for rs in held[label].values() for r in rs]
            res[f"heading_error_{label}_calibration_deg" if label == "oracle" else "heading_error_calibration_deg"] = \
                _mean_abs(allr, key)
    res["falls"] = falls
    if survey is not None:
        res["best_ratio_from_survey"] = best_ratio({v: pairs(rs, key) for v, rs in survey.items()})
    return res


def correlations(lut: OdometryLut, plain: dict[float, list[dict]], key: str = LEGS) -> dict:
    """Is any of the corrected error explained by a per-walk quantity the table does not index?
    Pearson r, pooled within speeds (each quantity and the corrected error minus their speed's
    mean), of the corrected heading error with the achieved speed, the duration and the true
    heading change."""
    keys = ("achieved_speed_mm_s", "duration_s", "true_heading_change_deg")
    xs: dict[str, list[float]] = {k: [] for k in keys}
    ys: list[float] = []
    for v, rs in plain.items():
        ok = [r for r in rs if not r["fell"]]
        if len(ok) < 3:
            continue
        e = [lut.corrected_heading_error(r[key], v, r["odometry_distance_m"]) for r in ok]
        me = sum(e) / len(e)
        ys += [x - me for x in e]
        for k in keys:
            m = sum(r[k] for r in ok) / len(ok)
            xs[k] += [r[k] - m for r in ok]
    out = {}
    for k in keys:
        sxy = sum(a * b for a, b in zip(xs[k], ys, strict=True))
        sxx, syy = sum(a * a for a in xs[k]), sum(b * b for b in ys)
        out[k] = sxy / (sxx * syy) ** 0.5 if sxx > 0 and syy > 0 else None
    out["walks"] = len(ys)
    return out
