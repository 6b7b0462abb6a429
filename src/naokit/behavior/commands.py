"""`naokit behavior ...` and `naokit game ...` commands."""

from __future__ import annotations

import dataclasses
import sys
from pathlib import Path

from naokit import cli_common as cc
from naokit.errors import InputError


def register(sub) -> None:
    p = sub.add_parser("behavior", help="behaviour: ball-approach decision, weights, config, instability guard")
    p.set_defaults(help_parser=p)
    bsub = p.add_subparsers(dest="behavior_command", metavar="COMMAND")

    db = bsub.add_parser("decide-bench", help="ball-approach decision vs distance-only over seeded scenes")
    db.add_argument("--truth", choices=("model", "sim"), default="model",
                    help="judge on the walk-time model (fast) or on walks measured on the MuJoCo NAO (slow: "
                         "about 10-20 CPU s per scene; the headline) (default: model)")
    db.add_argument("--scenes", type=cc.positive_int(10**7), default=None, help="number of scenes (default: 1000 model, 30 sim)")
    db.add_argument("--seed", type=cc.seed, default=None, help="random seed (default: 1 model, 11 sim - held out from fit-weights)")
    db.add_argument("--cache", type=cc.output_file, default=None, help="--truth sim: resumable per-scene results file (JSON)")
    db.add_argument("--config", type=cc.input_file, default=None, help="behaviour config TOML (default: built-in defaults)")
    db.add_argument("--walk", choices=("limits", "measured"), default="limits",
                    help="truth speeds: the walking engine's limits, or measured on the simulated walk (default: limits)")
    db.add_argument("--json", action="store_true", help="print the result as JSON")
    db.set_defaults(func=_decide_bench)

    fk = bsub.add_parser("fit-walk", help="measure the walking engine's achieved speeds on the simulated NAO")
    fk.add_argument("--seconds", type=cc.finite_float(2, 3600, "s"), default=6.0,
                    help="walk per axis [s] (default: 6; at least 2 s: a shorter walk is too short to measure a speed)")
    fk.add_argument("--seed", type=cc.seed, default=1, help="robot seed (default: 1)")
    fk.add_argument("--json", action="store_true", help="print the result as JSON")
    fk.set_defaults(func=_fit_walk)

    fw = bsub.add_parser("fit-weights", help="least-squares fit of the weight components to the walk-time model")
    fw.add_argument("--scenes", type=cc.positive_int(10**7), default=150, help="number of scenes (default: 150)")
    fw.add_argument("--seed", type=cc.seed, default=5, help="random seed, not the benchmark's (default: 5)")
    fw.add_argument("--write", type=cc.output_file, default=None, help="write a behaviour config TOML with the fitted weights")
    fw.add_argument("--json", action="store_true", help="print the result as JSON")
    fw.set_defaults(func=_fit_weights)

    wc = bsub.add_parser("weight", help="ball-approach weight of one robot pose")
    wc.add_argument("--pose", required=True, help="robot pose x,y,theta in mm,mm,deg (field frame)")
    wc.add_argument("--ball", required=True, help="ball position x,y in mm")
    wc.add_argument("--obstacle", action="append", default=[], help="obstacle x,y in mm (repeatable)")
    wc.add_argument("--config", type=cc.input_file, default=None, help="behaviour config TOML")
    wc.add_argument("--json", action="store_true", help="print the result as JSON")
    wc.set_defaults(func=_weight)

    cf = bsub.add_parser("config", help="write the default behaviour config file")
    cf.add_argument("--write", type=cc.output_file, required=True, help="path of the TOML file to write")
    cf.set_defaults(func=_config)

    gb = bsub.add_parser("guard-bench", help="instability stop on the simulated walking robot with pushes (report 7.1)")
    gb.add_argument("--trials", type=cc.positive_int(10**5), default=20,
                    help="pushed walks per variant, directions alternating right/left/behind/front (default: 20)")
    gb.add_argument("--free-trials", type=cc.nonneg_int(10**5), default=5,
                    help="undisturbed walks per variant for the speed loss (default: 5)")
    gb.add_argument("--seconds", type=cc.positive_float("s", 3600), default=6.0, help="walking time per trial [s] (default: 6)")
    gb.add_argument("--speed", type=cc.positive_float("mm/s", 1000), default=300.0, help="walking speed [mm/s] (default: 300)")
    gb.add_argument("--seed", type=cc.seed, default=1, help="random seed (default: 1)")
    gb.add_argument("--also-seed", type=cc.seed, action="append", default=None, metavar="SEED",
                    help="a further robot seed set walked with the same levels and speeds, reported apart "
                    "(repeatable; the top-level figures stay --seed's)")
    gb.add_argument("--also-trials", type=cc.positive_int(10**5), default=None,
                    help="pushed walks per variant of each --also-seed set (default: --trials)")
    gb.add_argument("--also-free-trials", type=cc.nonneg_int(10**5), default=None,
                    help="undisturbed walks per variant of each --also-seed set (default: --free-trials)")
    gb.add_argument("--levels", default=None, help="push levels FORCE@SPEED (N@mm/s), comma-separated, every one "
                    "on the same scenarios (default: 20@<--speed>)")
    gb.add_argument("--headline", default=None, help="the push level of the top-level figures (default: the first)")
    gb.add_argument("--free-speeds", type=cc.float_list(1.0, 1000.0, "mm/s"), default=None,
                    help="speeds of the undisturbed walks [mm/s], comma-separated (default: --speed)")
    gb.add_argument("--config", default=None, help="behaviour config TOML whose [guard] table sets the stop "
                    "(default: the built-in defaults)")
    gb.add_argument("--out", type=cc.output_dir, default="out/guard", help="folder for the angle/stop plot (default: out/guard)")
    gb.add_argument("--json", action="store_true", help="print the result as JSON")
    from naokit.sim.realism import add_arguments as add_realism_args

    add_realism_args(gb, default="realistic")
    from naokit.executor import add_executor_options

    add_executor_options(gb)
    gb.set_defaults(func=_guard_bench)

    g = sub.add_parser("game", help="a small simulated game: GameController stand-in, team messages, decision")
    g.add_argument("--sim", action="store_true", default=True, help="run on the built-in simulation (default)")
    g.add_argument("--players", type=cc.int_range(1, 7), default=3,
                   help="players of the own team: 1..5 on the walk-time model, 1..7 with --opponents (default: 3)")
    g.add_argument("--opponents", type=cc.int_range(0, 7), default=None,
                   help="opponent robots 0..7: play with every robot in one MuJoCo world on its own walking "
                        "engine (naokit.sim.world_game; e.g. 4 for 4 v 4, 7 for 7 v 7) instead of the walk-time model")
    g.add_argument("--field", default=None, help="with --opponents: field model (default: hsl2026-small)")
    g.add_argument("--seconds", type=cc.positive_float("s", 3600), default=60.0, help="simulated game time [s] (default: 60)")
    g.add_argument("--seed", type=cc.seed, default=1, help="random seed of the perception noise (default: 1)")
    g.add_argument("--engine-stop", action="store_true",
                   help="with --opponents: the own players' engines run under the Player's instability stop every "
                        "control cycle (the guard-bench's halt); default: the stop on the behaviour frame's angles, "
                        "a stand request (fewer falls in these games, docs/behavior.md)")
    g.add_argument("--speed-control", choices=["smooth", "full"], default=None,
                   help="with --opponents: how the path controller's speeds become engine requests - smooth (default): "
                        "forward at most 0.35 m/s, slower in tight turns, the turn request low-passed; full: the "
                        "engine's limits, unshaped (the previous game)")
    g.add_argument("--walk-params", type=cc.input_file, default=None, metavar="FILE",
                   help="with --opponents: walking-engine parameter TOML for every robot (default: the engine's)")
    g.add_argument("--gc-version", type=cc.int_range(12, 19), default=None,
                   help="RoboCupGameControlData version 12-19 (default: the league's - 19 for the HSL 2026 "
                        "field and team-message rules, 18 for spl2025)")
    g.add_argument("--gc-port", type=cc.port, default=3838, help="GameController data port (default: 3838)")
    g.add_argument("--return-port", type=cc.port, default=3939, help="GameController return port (default: 3939)")
    g.add_argument("--team", type=cc.int_range(0, 255), default=5, help="own team number; team messages on 10000+team (default: 5)")
    g.add_argument("--config", type=cc.input_file, default=None, help="behaviour config TOML")
    g.add_argument("--out", type=cc.output_dir, default="out/game", help="output folder for game.gif/png/json (default: out/game)")
    g.add_argument("--json", action="store_true", help="print the summary as JSON")
    g.set_defaults(func=_game)


def _emit(result, as_json: bool, text: str) -> None:
    from naokit.cli import emit

    emit(result, as_json, text)


def _decide_bench(args) -> int:
    from naokit.behavior.config import load_config
    from naokit.behavior.decide_bench import run_decide_bench

    if args.truth == "sim":
        return _decide_sim(args)
    args.scenes = 1000 if args.scenes is None else args.scenes
    args.seed = 1 if args.seed is None else args.seed
    if args.scenes < 1:
        raise InputError("--scenes must be at least 1")
    cfg = load_config(args.config)
    limits = None
    if args.walk == "measured":
        from naokit.behavior.walkfit import fit_walk

        fit = fit_walk()
        if not fit.available:
            raise InputError(f"--walk measured: {fit.reason}")
        limits = fit.limits()
    res = run_decide_bench(args.scenes, args.seed, cfg.approach, limits=limits,
                           progress=None if args.json else lambda k, n: print(f"  truth {k}/{n} scenes", file=sys.stderr, flush=True))
    out = {"weight_pick_rate": res.weight_pick_rate, "distance_pick_rate": res.distance_pick_rate,
           "by_noise": [dataclasses.asdict(n) for n in res.by_noise], "scenes": res.scenes, "seed": res.seed,
           "walk_limits": res.limits, "mean_true_time": res.mean_true_time, "target_met": res.target_met}
    lines = [f"ball-approach decision, {res.scenes} scenes (seed {res.seed}), mean fastest time {res.mean_true_time:.1f} s",
             "sigma_xy[m] sigma_th[deg]  weight  distance  weight_loss[s]  distance_loss[s]"]
    for n in res.by_noise:
        lines.append(f"{n.sigma_xy:10.2f} {n.sigma_theta_deg:13.0f}  {n.weight_pick_rate:6.1%}  {n.distance_pick_rate:8.1%}"
                     f"  {n.weight_mean_loss:14.2f}  {n.distance_mean_loss:16.2f}")
    lines.append(f"target (>= 95 % without noise, better than distance-only at every level): {'met' if res.target_met else 'NOT met'}")
    _emit(out, args.json, "\n".join(lines))
    return 0


def _decide_sim(args) -> int:
    from naokit.behavior.config import load_config
    from naokit.behavior.decide_sim import run_decide_sim

    scenes = 30 if args.scenes is None else args.scenes
    seed = 11 if args.seed is None else args.seed
    if scenes < 1:
        raise InputError("--scenes must be at least 1")
    if args.walk != "limits":
        raise InputError("--walk applies to --truth model only (with --truth sim the walks are measured)")
    cfg = load_config(args.config)
    res = run_decide_sim(scenes, seed, cfg.approach, cache=args.cache,
                         progress=None if args.json else lambda k, n: print(f"  walked scene {k}/{n}", file=sys.stderr, flush=True))
    out = dataclasses.asdict(res)
    cmd = f"naokit behavior decide-bench --truth sim --scenes {scenes} --seed {seed}"
    out.update({"command": cmd + (" --json" if args.json else ""), "seeds": {"scenes": seed},
                "scene_set": res.scene_set})
    lines = [f"ball-approach decision judged on walks measured on the simulator: {scenes} scenes (seed {seed}), "
             f"{res.walks} walks ({res.capped} stopped at the cap, {res.falls} falls), {res.cpu_s:.0f} CPU s",
             "sigma_xy[m] sigma_th[deg]  weight  distance  weight_loss[s]  distance_loss[s]  | on the model: weight  distance"]
    for b in res.by_noise:
        lines.append(f"{b['sigma_xy']:10.2f} {b['sigma_theta_deg']:13.0f}  {b['weight_pick_rate_sim']:6.1%}  "
                     f"{b['distance_pick_rate_sim']:8.1%}  {b['weight_mean_loss_sim_s']:14.2f}  {b['distance_mean_loss_sim_s']:16.2f}"
                     f"  |  {b['weight_pick_rate_model']:6.1%}  {b['distance_pick_rate_model']:8.1%}")
    lines.append(f"model oracle (lowest model time) picks the measured fastest in {res.model_oracle_pick_rate:.1%}; "
                 f"rank correlation model/sim {res.model_vs_sim_rank_correlation:.2f}; measured/model time "
                 f"{res.median_sim_over_model_time:.2f} (median)")
    _emit(out, args.json, "\n".join(lines))
    return 0


def _fit_walk(args) -> int:
    from naokit.behavior.walkfit import fit_walk

    res = fit_walk(seconds=args.seconds, seed=args.seed)
    if not res.available:
        text = f"walk fit not available: {res.reason}"
    else:
        text = "\n".join(f"{k}: requested {res.requested[k]:.3f}, measured {res.measured[k]:.3f}" for k in res.requested)
    _emit(dataclasses.asdict(res), args.json, text)
    return 0 if res.available else 1


def _fit_weights(args) -> int:
    from naokit.behavior.config import BehaviorConfig, write_config
    from naokit.behavior.decide_bench import fit_weights

    res = fit_weights(args.scenes, args.seed)
    if args.write:
        cfg = BehaviorConfig()
        cfg.approach.w_distance = res.w_distance
        cfg.approach.w_rotation_to_pose = res.w_rotation_to_pose
        cfg.approach.w_rotation_at_pose = res.w_rotation_at_pose
        cfg.approach.w_obstacles = 1.0
        cfg.approach.obstacle_cost = res.obstacle_cost
        write_config(args.write, cfg)
    text = (f"fit over {res.samples} robot/kick-pose samples of {res.scenes} scenes (seed {res.seed}):\n"
            f"  w_distance={res.w_distance:.3f} w_rotation_to_pose={res.w_rotation_to_pose:.3f} "
            f"w_rotation_at_pose={res.w_rotation_at_pose:.3f} obstacle_cost={res.obstacle_cost:.3f} s "
            f"(offset {res.offset:.3f} s)\n  RMSE {res.rmse:.3f} s (unit weights: {res.rmse_unit_weights:.3f} s)"
            + (f"\n  written to {args.write}" if args.write else ""))
    _emit(dataclasses.asdict(res), args.json, text)
    return 0


def _parse_mm(text: str, n: int, what: str) -> list[float]:
    try:
        vals = [float(v) for v in text.split(",")]
    except ValueError:
        raise InputError(f"{what}: expected {n} comma-separated numbers, got {text!r}") from None
    if len(vals) != n:
        raise InputError(f"{what}: expected {n} comma-separated numbers, got {text!r}")
    return vals


def _weight(args) -> int:
    import math

    from naokit.behavior.approach import approach_weight, distance_only
    from naokit.behavior.config import load_config

    cfg = load_config(args.config)
    x, y, th = _parse_mm(args.pose, 3, "--pose")
    bx, by = _parse_mm(args.ball, 2, "--ball")
    obs = [tuple(v / 1000.0 for v in _parse_mm(o, 2, "--obstacle")) for o in args.obstacle]
    pose = (x / 1000.0, y / 1000.0, math.radians(th))
    w = approach_weight(pose, (bx / 1000.0, by / 1000.0), obs, cfg.approach)
    out = {"weight": w.weight, "components": list(w.components),
           "kick": {"kind": w.kick.kind, "x_mm": w.kick.x * 1000, "y_mm": w.kick.y * 1000, "theta_deg": math.degrees(w.kick.theta)},
           "distance_to_ball_mm": distance_only(pose, (bx / 1000.0, by / 1000.0)) * 1000}
    text = (f"weight {w.weight:.2f} s = distance {w.components[0]:.2f} + rotation to pose {w.components[1]:.2f} + "
            f"rotation at pose {w.components[2]:.2f} + obstacles {w.components[3]:.2f} (before weighting)\n"
            f"kick pose: {w.kick.kind} at ({w.kick.x * 1000:.0f}, {w.kick.y * 1000:.0f}) mm, {math.degrees(w.kick.theta):.0f} deg")
    _emit(out, args.json, text)
    return 0


def _config(args) -> int:
    from naokit.behavior.config import write_config

    path = write_config(args.write)
    print(f"default behaviour config written to {path}")
    return 0


def _guard_bench(args) -> int:
    from naokit.behavior.guard_bench import job_count, parse_levels, run_guard_bench

    if args.seconds <= 3.6:
        raise InputError("--seconds must be longer than 3.6 s (the push comes at 3.0-3.5 s)")
    levels = parse_levels(args.levels or f"20@{args.speed:g}")
    headline = parse_levels(args.headline)[0] if args.headline else levels[0]
    if headline not in levels:
        raise InputError(f"--headline {args.headline} is not one of --levels {args.levels}")
    free_speeds = [v / 1000.0 for v in (args.free_speeds or [args.speed])]
    from naokit.behavior.config import load_config
    from naokit.behavior.instability import InstabilityGuard

    if args.seed in (args.also_seed or []) or len(set(args.also_seed or [])) < len(args.also_seed or []):
        raise InputError("--also-seed: each seed set once, and not --seed's")
    cfg = load_config(args.config).guard
    InstabilityGuard(cfg)  # a bad [guard] table is an InputError here, before any walk
    from naokit.executor import executor_from_args

    executor = executor_from_args(args, job_count(args.trials, args.free_trials, len(levels), len(free_speeds),
                                                  len(args.also_seed or []), args.also_trials, args.also_free_trials))
    try:
        res = run_guard_bench(trials=args.trials, seconds=args.seconds, seed=args.seed, out_dir=Path(args.out),
                              speed=args.speed / 1000.0, free_trials=args.free_trials, executor=executor,
                              levels=levels, headline=headline, free_speeds=free_speeds, cfg=cfg,
                              also_seeds=args.also_seed, also_trials=args.also_trials,
                              also_free_trials=args.also_free_trials,
                              progress=None if args.json else (lambda m: print(m, file=sys.stderr, flush=True)))
    finally:
        executor.close()
    res.command = (f"naokit behavior guard-bench --trials {args.trials} --free-trials {args.free_trials} "
                   f"--seconds {args.seconds:g} --speed {args.speed:g} --seed {args.seed} --realism {args.realism}"
                   + (f" --levels {args.levels}" if args.levels else "") + (f" --headline {args.headline}" if args.headline else "")
                   + (f" --free-speeds {','.join(f'{v:g}' for v in args.free_speeds)}" if args.free_speeds else "")
                   + (f" --config {args.config}" if args.config else "")
                   + "".join(f" --also-seed {sd}" for sd in args.also_seed or [])
                   + (f" --also-trials {args.also_trials}" if args.also_trials is not None else "")
                   + (f" --also-free-trials {args.also_free_trials}" if args.also_free_trials is not None else ""))
    _emit(dataclasses.asdict(res), args.json, res.text())
    return 0 if res.available else 1


def _game(args) -> int:
    from naokit.behavior.config import load_config
    from naokit.behavior.demo import run_game

    if args.opponents is not None:
        return _world_game(args, load_config(args.config))
    for opt in ("field", "speed_control", "walk_params"):
        if getattr(args, opt) is not None:
            raise InputError(f"--{opt.replace('_', '-')} needs --opponents (the walk-time-model game has no such option)")

    res = run_game(players=args.players, seconds=args.seconds, seed=args.seed, out_dir=args.out,
                   gc_version=args.gc_version, team=args.team, gc_port=args.gc_port,
                   return_port=args.return_port, cfg=load_config(args.config))
    text = res.summary + "\n" + "\n".join(f"  {k}: {v}" for k, v in res.files.items())
    _emit(dataclasses.asdict(res), args.json, text)
    return 0


def _world_game(args, cfg) -> int:
    from naokit.fileio import atomic_write_json
    from naokit.sim.world_game import DEFAULT_SPEED_CONTROL, run_world_game
    from naokit.walk.params import load_params

    out = Path(args.out)
    params = load_params(args.walk_params) if args.walk_params else None  # a bad file: its InputError first
    res = run_world_game(players=args.players, opponents=args.opponents, seconds=args.seconds, field_name=args.field,
                         seed=args.seed, gc_version=args.gc_version, team=args.team, gc_port=args.gc_port,
                         return_port=args.return_port, cfg=cfg, engine_stop=args.engine_stop,
                         walk_params=params, speed_control=args.speed_control or DEFAULT_SPEED_CONTROL,
                         progress=None if args.json else (lambda m: print(m, file=sys.stderr, flush=True)))
    d = res.to_json()
    out.mkdir(parents=True, exist_ok=True)
    d["files"] = {"json": str(atomic_write_json(out / "world_game.json", d))}
    _emit(d, args.json, res.summary + f"\n  json: {d['files']['json']}")
    return 0
