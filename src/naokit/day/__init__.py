"""`naokit day`: a robot's calibration day - camera settings, camera matrix, leg offsets, the
proof that it walks straight, and the exports for team frameworks (report chapters 3 and 4).

    naokit day [--robot sim|lola:ADDRESS] [--robot-seed S] [--out DIR] [--only STAGE ...] [--json]
               [--camera-top DEV --camera-bottom DEV --camera-regions FILE --end-mm X Y ... | --sim-truth H:P]

The stages and the artefacts they pass are in `naokit.day.stages`, the pipeline (resume,
`--only`, failures, the folder layout) in `naokit.day.pipeline`, the simulated robot with its
hidden factory errors in `naokit.day.robots`, the HTML report in `naokit.day.report`.
Benchmarks are not part of the day: `naokit bench` (`naokit.day.bench`).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

from naokit import cli_common as cc

DEFAULT_OUT = "out/day"
DEFAULT_SEED = 1


def register(sub) -> None:
    from naokit.day.bench import register as register_bench
    from naokit.day.stages import STAGES
    from naokit.sim.realism import add_arguments as add_realism_args

    names = ", ".join(s.name for s in STAGES)
    p = sub.add_parser("day", help="a robot's calibration day: camera settings, camera matrix, legs, walk check, export",
                       description=f"Run the calibration day of one robot. Stages in order: {names}. "
                                   "Finished stages are kept in DIR and skipped when the day is run again.")
    p.add_argument("--robot", default="sim", help="sim (the simulated NAO, default), lola:PATH or lola+tcp://HOST:PORT (a NAO over LoLA)")
    p.add_argument("--robot-seed", type=cc.seed, default=None,
                   help=f"seed of the simulated robot's hidden factory errors (default {DEFAULT_SEED}; sim only)")
    p.add_argument("--seed", type=cc.seed, default=None, dest="legacy_seed", help="same as --robot-seed")
    p.add_argument("--sim", action="store_true", help="same as --robot sim (kept for old scripts)")
    p.add_argument("--out", type=cc.output_dir, default=DEFAULT_OUT, help=f"output folder (default {DEFAULT_OUT})")
    p.add_argument("--only", nargs="*", default=None, metavar="STAGE",
                   help=f"rerun only these stages with the artefacts already in DIR ({names})")
    p.add_argument("--json", action="store_true", help="print one JSON object at the end")
    r = p.add_argument_group("real robot (--robot lola:...; see naokit.day.real_robot)")
    r.add_argument("--camera-top", default=None, metavar="DEVICE",
                   help="the robot's top camera (V4L2, e.g. /dev/video-top): camera-settings and camera-matrix")
    r.add_argument("--camera-bottom", default=None, metavar="DEVICE",
                   help="the robot's bottom camera (V4L2, e.g. /dev/video-bottom): camera-matrix")
    r.add_argument("--camera-regions", type=cc.input_file, default=None, metavar="FILE",
                   help="colour regions marked on the regions page (`naokit ui --camera-device DEVICE`, page /camera)")
    r.add_argument("--end-mm", type=cc.finite_float(-20000, 20000, "mm"), nargs=2, action="append", default=None,
                   metavar=("X", "Y"),
                   help="walk-check: the measured end point of one walk (tape from the start, x forward, y left, mm); "
                        "once per walk, the walks without the calibration first (default: asked after each walk)")
    r.add_argument("--sim-truth", type=cc.host_port, default=None, metavar="HOST:PORT",
                   help="SIMULATOR ONLY: walk-check end points from `naokit sim serve-lola --truth HOST:PORT`")
    add_realism_args(p, default="realistic")  # --realism / --realism-off / --noise-scale of the simulated robot
    p.set_defaults(func=_run)
    register_bench(sub)


def _run(args) -> int:
    from naokit.day.pipeline import DayFolder, check_stage_names, cpu_seconds, run_day
    from naokit.day.robots import open_day_robot, parse_robot
    from naokit.day.stages import STAGES, DayContext
    from naokit.errors import InputError

    t0, c0 = time.perf_counter(), cpu_seconds()
    only = check_stage_names(STAGES, args.only)
    robot_spec = "sim" if args.sim and args.robot == "sim" else args.robot
    kind, _ = parse_robot(robot_spec)
    seed = args.robot_seed if args.robot_seed is not None else args.legacy_seed
    if kind != "sim" and seed is not None:
        raise InputError("--robot-seed is for the simulated robot only")
    real = {"camera_top": args.camera_top, "camera_bottom": args.camera_bottom, "regions": args.camera_regions,
            "end_mm": [tuple(p) for p in args.end_mm or []], "sim_truth": args.sim_truth}
    if kind == "sim" and any(v for v in real.values()):
        raise InputError("--camera-top/--camera-bottom/--camera-regions/--end-mm/--sim-truth are for a real robot "
                         "(--robot lola:...)")
    if args.end_mm and args.sim_truth:
        raise InputError("--end-mm and --sim-truth both give the walk-check end points: choose one")
    if real["regions"] is not None:
        real["regions"] = str(real["regions"])
    seed = DEFAULT_SEED if seed is None else seed
    folder = DayFolder(Path(args.out))
    identity = {"robot": "sim", "robot_seed": seed} if kind == "sim" else {"robot": robot_spec}
    if kind == "sim":
        from naokit.sim.realism import from_args

        identity["realism"] = from_args(args).label()
    folder.claim(identity)  # refuses a folder of another robot before any work
    robot = open_day_robot(robot_spec, seed, **({} if kind == "sim" else real))

    def say(msg: str) -> None:
        print(msg, file=sys.stderr if args.json else sys.stdout, flush=True)

    say(f"naokit day: robot {robot_spec}" + (f" (seed {seed})" if kind == "sim" else "") + f", folder {folder.root}")
    ctx = DayContext(robot, folder.root, say)
    interrupted = False
    try:
        records = run_day(STAGES, folder, ctx, only, say)
    except KeyboardInterrupt:
        interrupted = True
        records = None
    wall, cpu = time.perf_counter() - t0, cpu_seconds() - c0
    report = _write_report(folder, robot, wall, cpu, say)
    if interrupted:
        say(f"naokit day: interrupted after {wall:.0f} s; finished stages are kept in {folder.root} "
            "- run the same command again to resume")
        return 130
    failed = [r for r in records if r.status == "failed"]
    result = _result(robot_spec, seed if kind == "sim" else None, records, wall, cpu, report, folder)
    if args.json:
        from naokit.cli import emit

        emit(result, True)
    else:
        print("\nstage            status     wall s   CPU s  result")
        for r in records:
            print(f"{r.name:<16} {r.status:<9} {r.wall_seconds:7.1f} {r.cpu_seconds:7.1f}  {r.summary}")
        print(f"\ntotal: {wall:.1f} s wall, {cpu:.1f} s CPU (this run)")
        print(f"report: {report}" if report else "report: not written")
    if failed:
        say(f"naokit day: stage {failed[0].name} failed: {failed[0].error} - the finished stages are kept; "
            "fix the cause and run the same command again to resume")
        return 2
    return 0


def _write_report(folder, robot, wall: float, cpu: float, say) -> str | None:
    try:
        from naokit.day.report import write_report

        return str(write_report(folder.root, robot.truth(), wall, cpu))
    except Exception as exc:  # the report must never lose the day's results
        import traceback

        traceback.print_exc()
        say(f"naokit day: the report could not be written ({type(exc).__name__}: {exc})")
        return None


def _result(robot_spec: str, seed, records, wall: float, cpu: float, report, folder) -> dict:
    from naokit.day.artefacts import Exports
    from naokit.fileio import read_json

    exports: dict = {}
    p = folder.artefact_path(Exports)
    if p.exists():
        exports = {k: [str(folder.root / f) for f in v] for k, v in read_json(p).get("exports", {}).items()}
    return {"robot": robot_spec, "robot_seed": seed, "out": str(folder.root), "wall_seconds": round(wall, 2),
            "cpu_seconds": round(cpu, 2), "stages": [r.to_json() for r in records], "report": report,
            "exports": exports}
