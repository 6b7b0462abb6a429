"""Path-planning benchmark: naokit RRT vs visibility graph, potential field and
(when `pip install ompl` is present) OMPL RRT / RRTConnect on the same scenes and collision model.
OMPL rows: OMPL's solve plus naokit's shortcut + tighten smoothing of its path (same post-processing
as naokit's RRT), range = max_extension, RRT goal bias = goal_probability.

    .venv/bin/python benchmarks/plan_bench.py                 # 200 random + 100 wall scenes, seed 1
    .venv/bin/python benchmarks/plan_bench.py --n 300 --seed 7 --json
    .venv/bin/python benchmarks/plan_bench.py --workers 2      # scenes in jobs of 10 on 2 processes (--ray: Ray)

Prints: the planner table over the random scenes (success, time, length ratio vs the exact
optimum, jumping rate over jittered replans, iterations first plan vs replans), the wall-scene
table (potential-field failures), the rotation-aware study (walking time of rrt_rot paths vs the
visibility-graph path walked turn-walk-turn) and the target check list.
"""

from __future__ import annotations

import sys
import time

from naokit import cli_common as cc
from naokit.benchmark import run_script
from naokit.executor import add_executor_options, executor_from_args
from naokit.fileio import atomic_write_text
from naokit.plan.bench import manoeuvre_scenes, rotation_study, run_bench
from naokit.plan.cli import format_table
from naokit.plan.config import PlanConfig
from naokit.plan.generate import generate
from naokit.plan.ompl_adapter import available
from naokit.plan.scene import load_scenes


def targets(rand: dict, wall: dict) -> list[dict]:
    by = {r["name"]: r for r in rand["planners"]}
    rrt, noc = by["rrt"], by.get("rrt_nocache", {})
    out = [
        {"target": "success 100% within 20 ms", "value": rrt["success_within_limit_rate"], "met": rrt["success_within_limit_rate"] == 1.0},
        {"target": "median planning time <= 1 ms", "value": rrt["median_ms"], "met": rrt["median_ms"] <= 1.0},
        {"target": "p95 length ratio <= 1.10", "value": rrt["p95_length_ratio"], "met": rrt["p95_length_ratio"] <= 1.10,
         "p95_on_blocked_scenes_only": rrt["p95_length_ratio_blocked"], "max": rrt["max_length_ratio"]},
        {"target": "jumping rate with cache <= 2%", "value": rrt["jumping_rate"], "met": (rrt["jumping_rate"] or 0) <= 0.02,
         "without_cache": noc.get("jumping_rate")},
        {"target": "replans need clearly fewer iterations (mean replan <= 0.6 x mean first, blocked scenes)",
         "value": [rrt["mean_iterations_replan"], rrt["mean_iterations_first_blocked"]],
         "met": rrt["mean_iterations_replan"] <= 0.6 * rrt["mean_iterations_first_blocked"]},
    ]
    for o in ("ompl_RRT", "ompl_RRTConnect"):
        if o in by:
            out.append({"target": f"side by side with {o}: naokit/OMPL ratios of median wall time, p95 CPU time, "
                                  "median length, p95 length",
                        "value": [rrt["median_ms"] / by[o]["median_ms"], rrt["p95_cpu_ms"] / by[o]["p95_cpu_ms"],
                                  rrt["median_length_ratio"] / by[o]["median_length_ratio"],
                                  rrt["p95_length_ratio"] / by[o]["p95_length_ratio"]], "met": None})
    pw = {r["name"]: r for r in wall["planners"]}
    out.append({"target": "potential-field failure rate on wall scenes (expected high)",
                "value": 1 - pw["potential"]["success_rate"], "met": None, "rrt_success_on_walls": pw["rrt"]["success_rate"]})
    return out


def options(ap) -> None:
    ap.add_argument("--n", type=cc.positive_int(10**6), default=200, help="random scenes (default 200)")
    ap.add_argument("--walls", type=cc.positive_int(10**6), default=100, help="wall scenes (default 100)")
    ap.add_argument("--scenes", type=cc.input_file, default=None, help="use this scene file instead of generated random scenes")
    ap.add_argument("--replans", type=cc.nonneg_int(10000), default=5)
    ap.add_argument("--no-ompl", action="store_true")
    ap.add_argument("--out", type=cc.output_file, default=None, help="also write the JSON result to this file (atomically)")
    add_executor_options(ap)


def run(a, progress) -> dict:
    t0 = time.perf_counter()
    cfg = PlanConfig()
    scenes = load_scenes(a.scenes) if a.scenes else generate(a.n, a.seed, "random")
    walls = generate(a.walls, a.seed + 1, "wall")
    names = ["rrt", "rrt_nocache", "rrt_seq", "rrt_flip", "visgraph", "potential"]
    if not a.no_ompl and available():
        names += ["ompl_RRT", "ompl_RRTConnect"]
    ex = executor_from_args(a, -(-max(len(scenes), len(walls)) // 10))
    rand = run_bench(scenes, cfg, a.seed, a.replans, planners=names, executor=ex, progress=True)
    wall = run_bench(walls, cfg, a.seed, 0, planners=["rrt", "visgraph", "potential"], executor=ex, progress=True)
    rot_short = rotation_study(manoeuvre_scenes(100, a.seed + 2), cfg, a.seed)
    rot_long = rotation_study(scenes[:100], cfg, a.seed)
    tg = targets(rand, wall)
    result = {"random": rand, "wall": wall, "rotation": {"short_manoeuvres": rot_short, "random_scenes": rot_long},
              "targets": tg, "command": "benchmarks/plan_bench.py " + " ".join(sys.argv[1:]),
              "wall_time_s": time.perf_counter() - t0, "executor": rand["executor"], "wall_seconds": time.perf_counter() - t0}
    if a.out:
        atomic_write_text(a.out, cc.to_json(result) + "\n")
    return result


def text(result: dict) -> str:
    rand, wall, tg = result["random"], result["wall"], result["targets"]
    rot_short, rot_long = result["rotation"]["short_manoeuvres"], result["rotation"]["random_scenes"]
    lines = ["== random scenes (rrt = naokit RRT with waypoint cache; rrt_seq = batch_size 1, the report's loop)",
             format_table(rand), "\n== wall scenes (4 obstacles in a line across start-goal)", format_table(wall),
             "\n== rotation-aware RRT (rrt_rot) vs the optimal 2-D path walked turn-walk-turn (twt) or with the",
             "   same heading optimisation (vis+dp); walking-time model of naokit.plan.walkmodel, median seconds",
             f"{'scene set':<18}{'n':>5}{'rrt_rot':>9}{'vis twt':>9}{'vis+dp':>9}{'rot<twt':>9}{'rot<vis+dp':>12}"]
    for k, r in (("short manoeuvres", rot_short), ("random (long)", rot_long)):
        lines.append(f"{k:<18}{r['scenes']:>5}{r['median_walk_s_rrt_rot']:>9.2f}{r['median_walk_s_vis_turn_walk_turn']:>9.2f}"
                     f"{r['median_walk_s_vis_heading_dp']:>9.2f}{100 * r['rrt_rot_faster_than_turn_walk_turn_rate']:>8.0f}%"
                     f"{100 * r['rrt_rot_faster_than_vis_heading_dp_rate']:>11.0f}%")
    lines.append("\n== targets")
    for t in tg:
        met = "-" if t["met"] is None else ("MET" if t["met"] else "NOT MET")
        extra = {k: v for k, v in t.items() if k not in ("target", "value", "met")}
        val = t["value"]
        val = [round(v, 4) for v in val] if isinstance(val, list) else (round(val, 4) if isinstance(val, float) else val)
        lines.append(f"  [{met:>7}] {t['target']}: {val} {extra if extra else ''}")
    lines.append(f"\n{rand['machine']}, OMPL {rand['ompl']}, {result['wall_time_s']:.1f} s")
    return "\n".join(lines)


if __name__ == "__main__":
    raise SystemExit(run_script(__doc__, options, run, text))
