"""`naokit plan ...`: plan a path (rrt), benchmark planners (bench), generate scenes (scenes),
print the documented parameter file (config)."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np

from naokit import cli_common as cc
from naokit.cli import emit
from naokit.errors import InputError
from naokit.executor import add_executor_options
from naokit.fileio import atomic_write_text
from naokit.plan.config import PLANNERS, default_config_toml, load_config
from naokit.plan.scene import load_scenes, save_scenes


def register(sub) -> None:
    p = sub.add_parser("plan", help="path planning on the field: RRT, visibility graph, potential field")
    p.set_defaults(func=None, help_parser=p)
    ps = p.add_subparsers(dest="plan_command", metavar="SUBCOMMAND")

    r = ps.add_parser("rrt", help="plan one path on a scene file and optionally draw it")
    r.add_argument("--scene", type=cc.input_file, required=True, help="scene JSON file (one scene or {\"scenes\": [...]})")
    r.add_argument("--index", type=cc.nonneg_int(), default=0, help="which scene of a list (default 0)")
    r.add_argument("--config", type=cc.input_file, default=None, help="planner TOML file (default: built-in defaults)")
    r.add_argument("--planner", choices=PLANNERS, default=None, help="override [planner] planner")
    r.add_argument("--seed", type=cc.seed, default=1, help="random seed (default 1)")
    r.add_argument("--png", type=cc.output_file_with_suffix(".png"), default=None, help="draw field, obstacles, tree, raw path and spline to this PNG")
    r.add_argument("--json", action="store_true", help="print one JSON object")
    r.set_defaults(func=_cmd_rrt)

    b = ps.add_parser("bench", help="run a planner set over many scenes; blocked scenes are the headline")
    src = b.add_mutually_exclusive_group()
    src.add_argument("--scenes", type=cc.input_file, default=None, help="scene JSON file with a list of scenes (instead of --set)")
    src.add_argument("--set", choices=("cluttered", "random", "wall"), default=None,
                     help="generate the scene set in the run (default: cluttered - 12-18 obstacles, "
                          "start-goal >= 4 m, ~70 %% of the straight lines blocked)")
    b.add_argument("--n", type=cc.positive_int(100000), default=200, help="scenes of --set (default 200)")
    b.add_argument("--scene-seed", type=cc.seed, default=1, help="seed of the --set generator (default 1)")
    b.add_argument("--field", default="hsl2026-small",
                   help="field model of the --set scenes (naokit field list; default hsl2026-small)")
    b.add_argument("--config", type=cc.input_file, default=None, help="planner TOML file")
    b.add_argument("--seed", type=cc.seed, default=1, help="planner random seed (default 1)")
    b.add_argument("--replans", type=cc.nonneg_int(10000), default=5, help="jittered replans per blocked scene (default 5)")
    b.add_argument("--jitter", type=cc.nonneg_float("m", 10), default=0.03, help="goal jitter sigma per axis [m] (default 0.03)")
    b.add_argument("--planners", default=None,
                   help="comma list of rrt, rrt_nocache, rrt_seq, rrt_flip, rrt_rot, visgraph, potential, ompl_RRT, ompl_RRTConnect "
                        "(default: all but rrt_rot; OMPL ones when `ompl` is installed)")
    b.add_argument("--no-ompl", action="store_true", help="leave out OMPL even if installed")
    b.add_argument("--scenes-per-job", type=cc.positive_int(100000), default=10,
                   help="scenes per executor job (default 10; the numbers do not depend on it)")
    add_executor_options(b)
    b.add_argument("--json", action="store_true", help="print one JSON object")
    b.set_defaults(func=_cmd_bench)

    s = ps.add_parser("scenes", help="generate seeded random, cluttered or wall scenes")
    g = s.add_mutually_exclusive_group(required=True)
    g.add_argument("--random", type=cc.positive_int(100000), metavar="N", help="N random scenes (3-10 obstacles r=0.25 m, start-goal >= 3 m)")
    g.add_argument("--cluttered", type=cc.positive_int(100000), metavar="N", help="N cluttered scenes (12-18 obstacles r=0.25 m, start-goal >= 4 m)")
    g.add_argument("--wall", type=cc.positive_int(100000), metavar="N", help="N wall scenes (4 obstacles in a line across start-goal)")
    s.add_argument("--seed", type=cc.seed, default=1, help="random seed (default 1)")
    s.add_argument("--field", default="hsl2026-small", help="field model (naokit field list; default hsl2026-small)")
    s.add_argument("--out", type=cc.output_file, required=True, help="output JSON file")
    s.add_argument("--json", action="store_true", help="print a JSON summary")
    s.set_defaults(func=_cmd_scenes)

    c = ps.add_parser("config", help="print (or write) the documented planner TOML with defaults")
    c.add_argument("--out", type=cc.output_file, default=None, help="write to this file instead of printing")
    c.set_defaults(func=_cmd_config)


def _cmd_rrt(args) -> int:
    from naokit.plan import plan_path

    scenes = load_scenes(args.scene)
    if not 0 <= args.index < len(scenes):
        raise InputError(f"{args.scene}: --index {args.index}: the file holds {len(scenes)} scene(s)")
    scene = scenes[args.index]
    cfg = load_config(args.config)
    if args.planner:
        cfg = replace(cfg, planner=args.planner)
    res = plan_path(scene, config=cfg, rng=np.random.default_rng(args.seed)).raise_for_input()
    if args.png:
        from naokit.plan.draw import draw_plan

        draw_plan(scene, res, args.png, cfg.clearance)
    out = res.to_json()
    if args.png:
        out["png"] = str(args.png)
    if res.found:
        text = (f"{res.planner}: path found, {res.length_m:.3f} m ({len(res.path)} corners, raw "
                f"{res.raw_length_m:.3f} m), {res.iterations} iterations, {res.restarts} restarts, {res.ms:.2f} ms")
    else:
        text = f"{res.planner}: no path ({res.status.value}) - {res.message} ({res.iterations} iterations, {res.ms:.2f} ms)"
    if args.png:
        text += f"\ndrawing: {args.png}"
    emit(out, args.json, text)
    return 0 if res.found else 1


def _f(v, fmt: str, scale: float = 1.0) -> str:
    return "-" if v is None else format(v * scale, fmt)


def _table_text(t: dict) -> list[str]:
    cols = t["columns"]
    w = [max(len(str(c)), 7) + 2 for c in cols]
    w[0] = max(16, *(len(str(r[0])) for r in t["rows"]))
    cell = lambda v: "-" if v is None else (f"{v:.3f}" if isinstance(v, float) else str(v))  # noqa: E731
    lines = [t["title"], "".join(f"{c:>{w[i]}}" if i else f"{c:<{w[0]}}" for i, c in enumerate(cols))]
    for r in t["rows"]:
        lines.append("".join(f"{cell(v):>{w[i]}}" if i else f"{v:<{w[0]}}" for i, v in enumerate(r)))
    return lines


def format_table(result: dict) -> str:
    lines = [f"{result['scenes']} scenes ({result['blocked_scenes']} blocked), {result['replans_per_blocked_scene']} "
             f"replans per blocked scene, goal jitter {result['goal_jitter_m']} m, seed {result['seed']}"]
    for t in result.get("tables", []):
        lines += [""] + _table_text(t)
    lines += ["", "All scenes:",
              f"{'planner':<16}{'success':>8}{'<=20ms':>8}{'med ms':>8}{'p95 ms':>8}{'max ms':>8}{'med cpu':>8}{'p95 cpu':>8}"
              f"{'med len':>9}{'p95 len':>9}{'jumping':>9}{'it first':>9}{'it repl':>9}{'spl ok':>8}"]
    for r in result["planners"]:
        jr = "-" if r["jumping_rate"] is None else f"{100 * r['jumping_rate']:.1f}%"
        itf = r.get("mean_iterations_first_blocked")
        itr = r.get("mean_iterations_replan")
        lines.append(
            f"{r['name']:<16}{100 * r['success_rate']:>7.1f}%{100 * r['success_within_limit_rate']:>7.1f}%"
            f"{_f(r['median_ms'], '.2f'):>8}{_f(r['p95_ms'], '.2f'):>8}{_f(r['max_ms'], '.2f'):>8}"
            f"{_f(r.get('median_cpu_ms'), '.2f'):>8}{_f(r.get('p95_cpu_ms'), '.2f'):>8}"
            f"{_f(r['median_length_ratio'], '.3f'):>9}{_f(r['p95_length_ratio'], '.3f'):>9}{jr:>9}"
            f"{_f(itf, '.0f'):>9}{_f(itr, '.0f'):>9}{_f(r.get('spline_collision_free_rate'), '.0%'):>8}")
    lines.append("ms = wall clock, cpu = planning thread's CPU time [ms]; length ratios against the visibility "
                 "graph's exact optimum; it first / it repl = mean iterations of first plans / replans on blocked scenes; "
                 "spl ok = B-splines clear of every obstacle (robot radius, no clearance)")
    return "\n".join(lines)


def _cmd_bench(args) -> int:
    from naokit.plan.bench import default_planners, run_bench

    if args.n < 1:
        raise InputError(f"--n: expected a positive number of scenes, got {args.n}")
    if args.scenes:
        scenes = load_scenes(args.scenes)
        scene_set = f"scene file {args.scenes}"
    else:
        from naokit.plan.generate import KINDS, field_from_model, generate

        kind = args.set or "cluttered"
        scenes = generate(args.n, args.scene_seed, kind, field_from_model(args.field))
        scene_set = f"{KINDS[kind]}, {args.n} scenes, scene seed {args.scene_seed}, field {args.field}"
    cfg = load_config(args.config)
    if args.planners:
        names = [n.strip() for n in args.planners.split(",") if n.strip()]
        known = ["rrt", "rrt_nocache", "rrt_seq", "rrt_flip", "rrt_rot", "visgraph", "potential", "ompl_RRT", "ompl_RRTConnect"]
        for n in names:
            if n not in known:
                raise InputError(f"--planners: unknown planner {n!r} (known: {', '.join(known)})")
        if any(n.startswith("ompl_") for n in names):
            from naokit.plan.ompl_adapter import available

            if not available():
                raise InputError("--planners: OMPL planners need `pip install ompl` (the bench extra)")
    else:
        names = default_planners(with_ompl=not args.no_ompl)
    if args.replans < 0 or args.jitter < 0:
        raise InputError("--replans and --jitter must be >= 0")
    for sc in scenes:  # the planners report bad poses as a status; a bad scene file is the user's error
        sc.check_poses(cfg.clearance)
    from naokit.executor import executor_from_args

    n_jobs = -(-len(scenes) // args.scenes_per_job)
    res = run_bench(scenes, cfg, args.seed, args.replans, args.jitter, names, scene_set=scene_set,
                    executor=executor_from_args(args, n_jobs), scenes_per_job=args.scenes_per_job, progress=True)
    cmd = ["naokit", "plan", "bench"] + (["--scenes", str(args.scenes)] if args.scenes else
                                         ["--set", args.set or "cluttered", "--n", str(args.n),
                                          "--scene-seed", str(args.scene_seed), "--field", args.field])
    cmd += ["--seed", str(args.seed), "--replans", str(args.replans), "--jitter", str(args.jitter)]
    if args.planners:
        cmd += ["--planners", args.planners]
    if args.scenes_per_job != 10:
        cmd += ["--scenes-per-job", str(args.scenes_per_job)]
    if args.workers is not None:
        cmd += ["--workers", str(args.workers)]
    if args.ray is not None:
        cmd += ["--ray"] + ([args.ray] if args.ray else [])
    res["command"] = " ".join(cmd + (["--json"] if args.json else []))
    res["seeds"] = {"planner": args.seed, **({} if args.scenes else {"scenes": args.scene_seed})}
    emit(res, args.json, format_table(res))
    return 0


def _cmd_scenes(args) -> int:
    from naokit.plan.generate import generate

    kind, n = next((k, getattr(args, k)) for k in ("random", "cluttered", "wall") if getattr(args, k) is not None)
    if n < 1:
        raise InputError(f"--{kind}: expected a positive number of scenes, got {n}")
    from naokit.plan.generate import field_from_model

    scenes = generate(n, args.seed, kind, field_from_model(args.field))
    save_scenes(args.out, scenes, {"kind": kind, "n": n, "seed": args.seed, "field": args.field})
    emit({"kind": kind, "scenes": n, "seed": args.seed, "out": str(args.out)}, args.json,
         f"wrote {n} {kind} scenes (seed {args.seed}) to {args.out}")
    return 0


def _cmd_config(args) -> int:
    text = default_config_toml()
    if args.out:
        atomic_write_text(Path(args.out), text)
        print(f"wrote {args.out}")
    else:
        print(text, end="")
    return 0
