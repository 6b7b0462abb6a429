"""`naokit walk ...`: walking engine on the simulator, straight-walk evaluation, odometry survey.

Units at this edge: mm, mm/s, deg/s; inside SI.
"""

from __future__ import annotations

import math
import statistics
import sys

from naokit import cli_common as cc
from naokit.cli import emit
from naokit.errors import InputError
from naokit.sim.realism import add_arguments as add_realism_args
from naokit.sim.realism import current as current_realism


def register(sub) -> None:
    p = sub.add_parser("walk", help="ZMP walking engine: walk, straight-walk evaluation, odometry")
    p.set_defaults(help_parser=p)
    ws = p.add_subparsers(dest="walk_command", metavar="SUBCOMMAND")

    s = ws.add_parser("straight", help="report 4.3.6: walk straight across the field and measure the deviation")
    s.add_argument("--speed", type=cc.positive_float("mm/s", 1000), default=150.0, help="walking speed [mm/s] (default 150)")
    s.add_argument("--distance", type=cc.positive_float("mm", 100000), default=2000.0, help="path length to walk [mm] (default 2000)")
    s.add_argument("--runs", type=cc.positive_int(10000), default=10, help="number of walks (default 10, as in the report)")
    s.add_argument("--offsets", default="factory",
                   help="simulated encoder offsets: zero, factory (seeded draw, sigma 1 deg) or a calibration-format FILE")
    s.add_argument("--calibration", type=cc.input_file, default=None, help="joint calibration file applied to the robot (naokit legs output)")
    _common(s)
    s.add_argument("--png", type=cc.output_file_with_suffix(".png"), default=None, help="plot the paths on the field (like Fig. 4.7) into this PNG")
    _robot_args(s, straight=True)
    add_realism_args(s)
    s.set_defaults(func=_straight)

    o = ws.add_parser("odometry", help="report 4.1: odometry heading error after 1 m at 50/100/150/200 mm/s")
    o.add_argument("--speeds", type=cc.float_list(0, 1000, "mm/s", lo_open=True), default="50,100,150,200", help="comma-separated speeds [mm/s]")
    o.add_argument("--runs", type=cc.positive_int(10000), default=3, help="walks per speed (default 3; the report used 40)")
    o.add_argument("--distance", type=cc.positive_float("mm", 100000), default=1000.0, help="path length per walk [mm] (default 1000)")
    o.add_argument("--offsets", default="factory", help="zero, factory or FILE (see walk straight)")
    o.add_argument("--calibration", type=cc.input_file, default=None, help="joint calibration file applied to the robot")
    o.add_argument("--out", type=cc.output_file_with_suffix(".json"), default=None,
                   help="build the correction table (heading error per m per speed) from the survey and save it (JSON)")
    o.add_argument("--apply-lut", default=None, metavar="FILE",
                   help="apply a correction table to held-out walks of the same robot: heading error before/after, "
                        "and with the cause corrected (true joint offsets; --calibration FILE too if given)")
    o.add_argument("--model", choices=["auto", "speed", "linear", "constant"], default=None,
                   help="with --out: the table's fit over the survey walks: auto (default: the fit with the smallest "
                        "leave-one-out error), speed (the report's mean per speed), linear in speed, constant")
    o.add_argument("--rotation", choices=["gyro", "legs"], default=None,
                   help="with --out: the odometry the table is built for: gyro (default: the engine's odometry, rotation "
                        "from the bias-corrected gyro) or legs (the report's, rotation from the joint angles); with "
                        "--apply-lut: must match the table's (default: the table's)")
    _common(o)
    add_realism_args(o)
    o.set_defaults(func=_odometry)

    r = ws.add_parser("run", help="walk with an omnidirectional speed request and report what happened")
    r.add_argument("--vx", type=cc.finite_float(-1000, 1000, "mm/s"), default=150.0, help="forward speed [mm/s]")
    r.add_argument("--vy", type=cc.finite_float(-1000, 1000, "mm/s"), default=0.0, help="sideways speed [mm/s] (+ = left)")
    r.add_argument("--vtheta", type=cc.finite_float(-360, 360, "deg/s"), default=0.0, help="turn rate [deg/s] (+ = left)")
    r.add_argument("--seconds", type=cc.positive_float("s", 3600), default=10.0, help="walking time [s]")
    r.add_argument("--offsets", default="zero", help="zero, factory or FILE")
    r.add_argument("--push", type=cc.finite_float(-1000, 1000, "N"), default=0.0, help="lateral push [N] for 0.1 s at mid-walk (0 = none)")
    _robot_args(r)
    _common(r)
    add_realism_args(r)
    r.set_defaults(func=_run)

    fw = ws.add_parser("fastest", help="HSL 2026 Fastest Walk test: touchline to touchline across the field (simulator)")
    fw.add_argument("--field", default="hsl2026-small", help="field model (naokit field list; default hsl2026-small)")
    fw.add_argument("--speed", type=cc.finite_float(-10000, 10000, "mm/s"), default=None,
                    help="forward request [mm/s] (default 350, the fastest without falls on the tuning seeds; "
                         "beyond the engine's maxSpeedX: clipped and reported)")
    fw.add_argument("--timeout", type=cc.positive_float("s", 3600), default=60.0, help="a run that has not finished after this is ended [s]")
    _common(fw)
    add_realism_args(fw)
    fw.set_defaults(func=_fastest)

    b = ws.add_parser("bench", help="run a walking benchmark (falls, push, deviation, odometry, compute)")
    b.add_argument("name", choices=["falls", "push", "deviation", "odometry", "compute"])
    b.add_argument("--runs", type=cc.positive_int(10000), default=None, help="runs/trials per case (default: the benchmark's)")
    b.add_argument("--seconds", type=cc.positive_float("s", 3600), default=None, help="seconds per run (falls, compute)")
    b.add_argument("--case", action="append", default=None,
                   help="falls: only the cases whose name contains this text (repeatable), e.g. --case 350")
    b.add_argument("--seed", type=cc.seed, default=1)
    b.add_argument("--json", action="store_true", help="print one JSON object")
    add_realism_args(b, default="realistic")
    from naokit.executor import add_executor_options

    add_executor_options(b)  # falls, push, deviation, odometry: the runs as executor jobs
    b.set_defaults(func=_bench)

    # the pattern generator / walk tuning area contributes `walk follow` and `walk tune`
    from naokit.walk import pattern_cli

    pattern_cli.register(ws)

    pp = ws.add_parser("params", help="print the walking parameters (defaults or --params FILE) as TOML")
    pp.add_argument("--params", type=cc.input_file, default=None, help="parameter TOML file to read")
    pp.add_argument("--write", type=cc.output_file, default=None, help="write the parameters to this TOML file")
    pp.set_defaults(func=_params)


def _robot_args(p, straight: bool = False) -> None:
    """--robot (and for straight: --end-mm, --sim-truth): walk a NAO over LoLA (naokit.robot.lola_tasks)."""
    p.add_argument("--robot", default="sim", help="sim (default) | lola:PATH | lola+tcp://HOST:PORT (one walk on a NAO "
                   "V6 over LoLA, at its 12 ms cycle)")
    if straight:
        p.add_argument("--end-mm", type=cc.finite_float(-20000, 20000, "mm"), nargs=2, default=None, metavar=("X", "Y"),
                       help="with --robot: the true end point measured with a tape from the start, x forward, y left [mm] "
                            "(default: asked at the prompt after the walk)")
        p.add_argument("--sim-truth", type=cc.host_port, default=None, metavar="HOST:PORT",
                       help="SIMULATOR ONLY: with --robot on `naokit sim serve-lola --truth HOST:PORT`, take the end "
                            "point from the simulator's ground truth")


def _calibration_arg(path):
    from naokit.walk.simio import load_calibration_arg

    return load_calibration_arg(path)


def _common(p) -> None:
    p.add_argument("--params", type=cc.input_file, default=None, help="walking parameter TOML file (naokit walk params)")
    p.add_argument("--no-feedback", action="store_true", help="switch the gyro feedback off")
    p.add_argument("--seed", type=cc.seed, default=1, help="random seed (robot and sensor noise)")
    p.add_argument("--json", action="store_true", help="print one JSON object")


def _load(args):
    from naokit.walk.params import load_params

    params = load_params(args.params)
    if getattr(args, "no_feedback", False):
        params.balance.gyroFeedback = False
    return params


def _progress(quiet: bool):
    def cb(i, n, run):
        if not quiet:
            print(f"  run {i}/{n}: deviation {run.deviation_deg:+.2f} deg, {run.deviation_deg_per_mm:+.5f} deg/mm"
                  + (" FELL" if run.fell else ""), file=sys.stderr, flush=True)
    return cb


def _straight(args) -> int:
    from naokit.walk.evaluation import evaluate_straight_walk

    if args.robot != "sim":
        from naokit.robot.lola_tasks import walk_straight_on_robot

        res = walk_straight_on_robot(args.robot, args.speed, args.distance, _load(args),
                                     _calibration_arg(args.calibration), args.end_mm, args.sim_truth)
        emit(res, args.json, f"straight walk on {res['robot']}: end {res['end_mm']} mm ({res['end_point_source']}), "
             f"deviation {res['deviation_deg']:.2f} deg = {res['deviation_deg_per_mm']:.5f} deg/mm"
             + (" FELL" if res["fell"] else ""))
        return 0

    res = evaluate_straight_walk(args.speed, args.distance, args.runs, args.offsets, args.calibration,
                                 args.seed, _load(args), progress=_progress(args.json))
    if args.png:
        from naokit.walk.plot import plot_paths

        plot_paths(args.png, [r.path_mm for r in res.runs],
                   f"straight walk {args.speed:.0f} mm/s, offsets {args.offsets}: "
                   f"mean |dev| {res.mean_abs_deviation_deg_per_mm:.4f} deg/mm", [r.fell for r in res.runs])
    text = res.table() + (f"\npaths plotted to {args.png}" if args.png else "")
    out = res.to_json()
    ok = [r.deviation_deg_per_mm for r in res.runs if not r.fell]
    out["std_deviation_deg_per_mm"] = statistics.stdev(ok) if len(ok) > 1 else 0.0  # over the runs
    out["realism"] = current_realism().to_json()
    emit(out, args.json, text)
    return 0


def _odometry(args) -> int:
    from naokit.walk.evaluation import odometry_survey

    speeds = args.speeds  # validated by cc.float_list: positive, finite [mm/s]
    if args.out and args.apply_lut:
        raise InputError("--out builds a table, --apply-lut evaluates one: give one of them")
    if args.model and not args.out:
        raise InputError("--model chooses the fit of a table being built: it needs --out FILE")
    if args.rotation and not (args.out or args.apply_lut):
        raise InputError("--rotation chooses the odometry of a table: it needs --out FILE or --apply-lut FILE "
                         "(the survey prints the report's odometry, rotation from the legs)")
    if args.apply_lut:
        return _odometry_apply(args, speeds)
    if args.out:
        return _odometry_build(args, speeds)
    rows = odometry_survey(speeds, args.runs, args.distance, args.offsets, args.calibration, args.seed, _load(args))
    lines = [f"odometry survey: {args.runs} runs of {args.distance:.0f} mm per speed, offsets {args.offsets}",
             f"{'speed':>6} {'MIN':>8} {'MAX':>8} {'MEAN':>8} {'MEDIAN':>8} {'STD':>8}  [rad, heading error]  dist err [%]  falls"]
    def f(x):
        return f"{x:8.4f}" if x is not None else f"{'-':>8}"

    for r in rows:
        h = r.heading_error_rad
        lines.append(f"{r.speed_mm_s:6.0f} {f(h['min'])} {f(h['max'])} {f(h['mean'])} {f(h['median'])} {f(h['std'])}"
                     f"  {'':20} {f(r.distance_error_pct_mean)}  {r.falls}")
    from dataclasses import asdict

    emit({"speeds": [asdict(r) for r in rows], "realism": current_realism().to_json()}, args.json, "\n".join(lines))
    return 0


def _odometry_build(args, speeds) -> int:
    from pathlib import Path

    from naokit.walk.odometry_experiment import ROTATION_KEYS, pairs, survey_walks
    from naokit.walk.odometry_lut import build_lut

    out = Path(args.out)
    if out.is_dir() or not out.parent.is_dir():
        raise InputError(f"--out {args.out}: not a writable file path (does the folder exist?)")
    survey = survey_walks(speeds, args.runs, args.distance, args.offsets, args.seed, _load(args), args.calibration)
    falls = sum(r["fell"] for rs in survey.values() for r in rs)
    rotation = args.rotation or "gyro"
    lut = build_lut({v: pairs(rs, ROTATION_KEYS[rotation]) for v, rs in survey.items()},
                    robot=f"simulated NAO, seed {args.seed}", offsets=args.offsets, model=args.model or "auto",
                    rotation=rotation)
    lut.save(out)
    lines = [f"odometry correction table ({args.runs} survey walks of {args.distance:.0f} mm per speed, robot seed "
             f"{args.seed}, offsets {args.offsets}; {falls} falls; fit {lut.model}; odometry rotation {rotation}) -> {out}",
             f"{'speed [mm/s]':>12} {'heading error [deg/m]':>22} {'se':>6} {'std':>6} {'runs':>5}"]
    lines += [f"{r.speed_mm_s:12.0f} {r.heading_error_deg_per_m:22.2f} {r.se_deg_per_m:6.2f} {r.std_deg_per_m:6.2f} {r.runs:5d}"
              for r in lut.rows]
    res = lut.to_json()
    res.update({"file": str(out), "falls": falls, "realism": current_realism().to_json()})
    emit(res, args.json, "\n".join(lines))
    return 0


def _odometry_apply(args, speeds) -> int:
    from naokit.walk.odometry_experiment import (
        HELDOUT_RUN_SEED,
        ROTATION_KEYS,
        heldout_walks,
        judge,
    )
    from naokit.walk.odometry_lut import load_lut

    lut = load_lut(args.apply_lut)  # a broken table fails here, before any walk
    if args.rotation and args.rotation != lut.rotation:
        raise InputError(f"--apply-lut {args.apply_lut}: the table corrects the {lut.rotation} odometry, "
                         f"not --rotation {args.rotation}")
    res = judge(lut, heldout_walks(speeds, args.runs, args.distance, args.offsets, args.seed, _load(args),
                                   args.calibration), key=ROTATION_KEYS[lut.rotation])
    res["rotation"] = lut.rotation
    res.update({"heldout_run_seed": args.seed + HELDOUT_RUN_SEED, "robot_seed": args.seed, "offsets": args.offsets,
                "distance_mm": args.distance})
    res["realism"] = current_realism().to_json()
    res["table"] = args.apply_lut

    def f(x):
        return f"{x:8.2f}" if x is not None else f"{'-':>8}"

    lines = [f"odometry table {args.apply_lut} ({lut.rotation} odometry) on held-out walks ({args.runs} x {args.distance:.0f} "
             f"mm per speed, same robot, run seed {res['heldout_run_seed']}): mean |heading error| [deg]",
             f"{'speed':>6} {'before':>8} {'after':>8} {'offsets fixed':>13}" + ("  calibration" if args.calibration else "")]
    for r in res["speeds"]:
        lines.append(f"{r['speed_mm_s']:6.0f} {f(r['heading_error_before_deg'])} {f(r['heading_error_after_deg'])} "
                     f"{f(r.get('heading_error_oracle_deg')):>13}" + (f"  {f(r.get('heading_error_calibration_deg'))}" if args.calibration else "")
                     + ("  (beyond the table: held at its last row)" if r["extrapolated"] else ""))
    lines.append(f"all    {f(res['heading_error_before_deg'])} {f(res['heading_error_after_deg'])} "
                 f"{f(res.get('heading_error_oracle_calibration_deg')):>13}; falls {res['falls']}")
    if res.get("scatter_floor_deg") is not None:
        lines.append(f"systematic part (rms of the per-speed mean error) {res['systematic_before_deg']:.2f} -> "
                     f"{res['systematic_after_deg']:.2f} deg (se {res['systematic_after_se_deg']:.2f}); scatter floor "
                     f"{res['scatter_floor_deg']:.2f} deg (no per-speed table gets below it)")
    lines.append(f"the same walks without a table: rotation from the legs (the report's) {f(res['heading_error_legs_deg'])}, "
                 f"from the gyro (the default) {f(res['heading_error_gyro_deg'])}")
    lines.append("the table corrects the odometry's belief only: the robot still walks the same curve "
                 "(path deviation unchanged); fixing the joint offsets straightens the walk and the odometry")
    emit(res, args.json, "\n".join(lines))
    return 0


def _run(args) -> int:
    from naokit.walk.run import walk_with_request

    if args.robot != "sim":
        from naokit.robot.lola_tasks import walk_run_on_robot

        res = walk_run_on_robot(args.robot, args.vx / 1000.0, args.vy / 1000.0, math.radians(args.vtheta),
                                args.seconds, _load(args))
        o = res["odometry_mm_s_deg_s"]
        emit(res, args.json, f"walked on {res['robot']} for {args.seconds:g} s: odometry vx {o[0]:.0f} mm/s, vy {o[1]:.0f} "
             f"mm/s, vtheta {o[2]:.1f} deg/s; fell: {'yes' if res['fell'] else 'no'}; engine "
             f"{res['engine_compute_ms']['median']} ms median per {res['cycle_ms']:g} ms cycle")
        return 0

    res = walk_with_request(args.vx / 1000.0, args.vy / 1000.0, math.radians(args.vtheta), args.seconds,
                            offsets=args.offsets, seed=args.seed, params=_load(args), push_n=args.push)
    emit(res.to_json(), args.json, res.text())
    return 0


def _fastest(args) -> int:
    from naokit.walk.fastest import fastest_walk

    if not (math.isfinite(args.timeout) and args.timeout > 0):
        raise InputError(f"--timeout must be a positive number of seconds, got {args.timeout}")
    speed = None if args.speed is None else args.speed / 1000.0
    res = fastest_walk(args.field, speed, args.seed, _load(args), args.timeout)
    out = res.to_json()
    out["realism"] = current_realism().to_json()
    emit(out, args.json, res.text())
    return 0


def _bench(args) -> int:
    from naokit.walk import bench

    fn = bench.BENCHMARKS[args.name]
    kw: dict = {"seed": args.seed}
    if args.runs is not None:
        if args.runs < 1:
            raise InputError("--runs must be at least 1")
        kw["trials" if args.name == "push" else "runs"] = args.runs
    if args.seconds is not None and args.name in ("falls", "compute"):
        kw["seconds"] = args.seconds
    if args.case:
        if args.name != "falls":
            raise InputError("--case applies to the falls benchmark only")
        cases = [c for c in bench.FALL_CASES if any(t in c[0] for t in args.case)]
        if not cases:
            raise InputError(f"--case {args.case}: no falls case matches (cases: {', '.join(c[0] for c in bench.FALL_CASES)})")
        kw["cases"] = cases
    if args.name != "compute":
        kw["progress"] = (lambda m: None) if args.json else (lambda m: print(m, file=sys.stderr, flush=True))
    elif args.runs is not None:
        kw.pop("runs")
    if args.name == "compute":  # CPU time per cycle: one process, never on workers
        res = fn(**kw)
    else:
        n_jobs = kw.get("runs", kw.get("trials", 20)) * len(kw.get("cases", bench.FALL_CASES) if args.name == "falls" else [0])
        res = bench.run_on_executor(args, n_jobs, lambda ex: fn(**kw, executor=ex))
    emit(res, args.json, bench.format_table(res))
    return 0


def _params(args) -> int:
    from naokit.walk.params import load_params, params_toml, write_params

    p = load_params(args.params)
    if args.write:
        write_params(args.write, p)
        print(f"wrote {args.write}")
        return 0
    print(params_toml(p))
    return 0
