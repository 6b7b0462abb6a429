"""The report's odometry correction table (4.1) on simulated robots: per robot (factory encoder
offsets of robot seed S) survey walks build the table (`naokit walk odometry --out`), then
held-out walks of the same robot (run seeds + 10000) measure the mean |heading error| of the
odometry after 1 m without the table, with it, and with the cause corrected instead (the
robot's true joint offsets as its calibration: the best any leg calibration can do). Same as
`naokit walk odometry ... --out lut.json` then `... --apply-lut lut.json`, per robot.

Run: nice .venv/bin/python benchmarks/walk_odometry_lut.py [--robots 1,2,3] [--runs 3]
     [--speeds 100,200,300] [--workers N] [--json]
"""

from __future__ import annotations

from naokit import cli_common as cc
from naokit.benchmark import run_script
from naokit.executor import add_executor_options
from naokit.sim.realism import add_arguments, context_from_args, from_args
from naokit.walk.bench import run_on_executor
from naokit.walk.evaluation import HELDOUT_RUN_SEED, odometry_lut_heldout, odometry_lut_survey
from naokit.walk.odometry_lut import build_lut


def _ints(text: str) -> list[int]:
    try:
        v = [int(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise ValueError(f"expected comma-separated integers, got {text!r}") from None
    if not v:
        raise ValueError("expected at least one value")
    return v


def options(ap) -> None:
    ap.add_argument("--robots", type=_ints, default=[1, 2, 3], help="robot seeds (factory offsets), comma-separated")
    ap.add_argument("--runs", type=cc.positive_int(1000), default=3, help="survey and held-out walks per speed")
    ap.add_argument("--speeds", type=_ints, default=[100, 200, 300], help="walking speeds [mm/s], comma-separated")
    ap.add_argument("--distance", type=cc.positive_float("mm", 10000), default=1000.0, help="walk length [mm]")
    add_executor_options(ap)
    add_arguments(ap, default="realistic")


def bench(a, executor) -> dict:
    rows, per_robot = [], []
    for robot in a.robots:
        survey, sfalls = odometry_lut_survey(a.speeds, a.runs, a.distance, "factory", robot, executor=executor)
        lut = build_lut(survey, robot=f"simulated NAO, seed {robot}", offsets="factory")
        res = odometry_lut_heldout(lut, a.speeds, a.runs, a.distance, "factory", robot, executor=executor)
        b, f, o = res["heading_error_before_deg"], res["heading_error_after_deg"], res.get("heading_error_oracle_calibration_deg")
        dev = [s["path_deviation_deg_per_mm"] for s in res["speeds"] if s["path_deviation_deg_per_mm"] is not None]
        devo = [s.get("path_deviation_oracle_deg_per_mm") for s in res["speeds"] if s.get("path_deviation_oracle_deg_per_mm") is not None]
        rows.append([robot, round(b, 2) if b is not None else None, round(f, 2) if f is not None else None,
                     round(o, 2) if o is not None else None,
                     round(f / b, 2) if b and f is not None else None,
                     round(sum(dev) / len(dev), 5) if dev else None, round(sum(devo) / len(devo), 5) if devo else None,
                     sfalls + res["falls"]])
        per_robot.append({"robot": robot, "lut": lut.to_json(), "heldout": res, "survey_falls": sfalls})
    return {
        "benchmark": "walk_odometry_lut",
        "seeds": {"robots": a.robots, "survey runs": "robot seed", "held-out runs": f"robot seed + {HELDOUT_RUN_SEED}"},
        "scene_set": f"{a.distance / 1000:.0f} m straight walks from the penalty mark towards the centre at "
                     f"{', '.join(map(str, a.speeds))} mm/s, factory encoder offsets",
        "robots": per_robot, "realism": from_args(a).to_json(),
        "tables": [{"name": "heading", "title": f"Odometry heading error after {a.distance / 1000:.0f} m on held-out walks "
                                                f"({a.runs} per speed and robot): table vs correcting the cause",
                    "columns": ["robot seed", "without table [deg]", "with table [deg]", "true offsets as calibration [deg]",
                                "with / without", "path deviation [deg/mm]", "path deviation calibrated [deg/mm]", "falls"],
                    "rows": rows}],
    }


def _main(a, progress) -> dict:
    with context_from_args(a):
        return run_on_executor(a, a.runs * len(a.speeds), lambda ex: bench(a, ex))


def _text(res: dict) -> str:
    t = res["tables"][0]
    return "\n".join([t["title"], " | ".join(t["columns"])] + [" | ".join(str(v) for v in r) for r in t["rows"]])


if __name__ == "__main__":
    raise SystemExit(run_script(__doc__, options, _main, _text))
