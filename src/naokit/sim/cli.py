"""`naokit sim ...`: the built-in simulator from the command line.

    naokit sim stand --seconds 60 [--posture walkingStand] [--offsets FILE|SEED|none] [--seed N] [--json]
        JSON: {"fell": bool, "realtime_factor": float, "min_torso_height_m": float}
    naokit sim view --camera top|bottom --out img.png [--width 320 --height 240] [--x -1 --y 0 --yaw-deg 0]
                    [--head-yaw-deg 0 --head-pitch-deg 0] [--posture walkingStand]
                    [--camera-offset-deg ROLL TILT PAN] [--offsets FILE|SEED|none] [--seed N] [--json]
    naokit sim template --offsets FILE|SEED|none [--sigma-deg 1.0] [--json]
        JSON: {"currents_A": {leg motor: mean current}, "sum_A": float}
    naokit sim getup --from front|back|left|right [--trials 10] [--seed 1] [--realism realistic] [--json]
        JSON: {"from", "trials", "successes", "median_time_s", "runs": [...]}
    naokit sim serve-lola --socket PATH | --tcp HOST:PORT [--inject SEED|FILE] [--fixture template]
                    [--body v6] [--as-fast-as-client] [--truth HOST:PORT] [--once] [--seconds S]
        the simulated NAO served through LoLA (naokit.sim.lola_server)

`--body v5|v6` (stand, view, template; default v5): the NAO body (naokit.robot.description).

`--offsets`: the injected encoder offsets (factory calibration error) - an integer draws them
from N(0, sigma) with that seed (`--sigma-deg`, default 1 deg), `none` means a perfect robot,
anything else is a joint-calibration-format file (TOML `[offsets_deg]`, see
`naokit.robot.calibration`). For `stand` and `view` the default is the `--seed` draw.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from naokit import cli_common as cc
from naokit.errors import InputError
from naokit.fileio import atomic_write_bytes
from naokit.sim.realism import add_arguments as add_realism_args

PNG_SUFFIXES = (".png",)


def parse_offsets(value: str | None, sigma_deg: float, seed: int):
    """`--offsets` value -> Faults."""
    from naokit.sim.faults import Faults, load_encoder_offsets

    if not math.isfinite(sigma_deg) or sigma_deg < 0:
        raise InputError(f"--sigma-deg: expected a number >= 0, got {sigma_deg}")
    sigma = math.radians(sigma_deg)
    if value is None:
        return Faults.from_seed(seed, sigma_encoder=sigma)
    v = value.strip()
    if v.lower() == "none":
        return Faults.none()
    try:
        s = int(v)
    except ValueError:
        return Faults(load_encoder_offsets(Path(v)))
    if s < 0:
        raise InputError(f"--offsets: a seed must be >= 0, got {s}")
    return Faults.from_seed(s, sigma_encoder=sigma)


def _robot_options(p, offsets_required: bool = False, seed_help: str = "random seed") -> None:
    """The options every command on one simulated robot shares: its encoder offsets (`--offsets`,
    `--sigma-deg`), `--seed`, `--json` and the realism profile."""
    if offsets_required:
        p.add_argument("--offsets", required=True, help="encoder offsets: FILE, SEED or none")
    else:
        p.add_argument("--offsets", default=None, help="encoder offsets: FILE, SEED or none (default: drawn from --seed)")
    p.add_argument("--sigma-deg", type=cc.nonneg_float("deg", 45), default=1.0, help="sigma of drawn offsets [deg] (default: 1)")
    p.add_argument("--seed", type=cc.seed, default=1, help=f"{seed_help} (default: 1)")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    add_realism_args(p)
    p.add_argument("--body", default="v5", choices=("v5", "v6"), help="NAO body (default: v5)")


def register(sub) -> None:
    p = sub.add_parser("sim", help="the built-in MuJoCo NAO simulator (stand, camera view, template currents)")
    p.set_defaults(func=None, help_parser=p)
    s = p.add_subparsers(dest="sim_command", metavar="SUBCOMMAND")

    st = s.add_parser("stand", help="let the simulated robot stand; report fell/not, real-time factor, torso height")
    st.add_argument("--seconds", type=cc.positive_float("s", 3600), default=60.0, help="simulated seconds (default: 60)")
    st.add_argument("--posture", default="walkingStand", help="standStraight, walkingStand or standLC (default: walkingStand)")
    _robot_options(st)
    st.set_defaults(func=_stand)

    vw = s.add_parser("view", help="render a camera image of the simulated robot to a PNG file")
    vw.add_argument("--camera", choices=("top", "bottom"), default="top", help="camera (default: top)")
    vw.add_argument("--out", type=cc.output_file_with_suffix(".png"), required=True, help="output PNG file")
    vw.add_argument("--width", type=cc.int_range(1, 4096, "px"), default=320, help="image width [px] (default: 320; native 1280)")
    vw.add_argument("--height", type=cc.int_range(1, 4096, "px"), default=240, help="image height [px] (default: 240; native 960)")
    vw.add_argument("--x", type=cc.finite_float(-20, 20, "m"), default=-1.0, help="robot x on the field [m] (default: -1)")
    vw.add_argument("--y", type=cc.finite_float(-20, 20, "m"), default=0.0, help="robot y on the field [m] (default: 0)")
    vw.add_argument("--yaw-deg", type=cc.finite_float(-360, 360, "deg"), default=0.0, help="robot heading [deg] (default: 0 = towards +x)")
    vw.add_argument("--head-yaw-deg", type=cc.finite_float(-180, 180, "deg"), default=0.0, help="HeadYaw [deg] (default: 0)")
    vw.add_argument("--head-pitch-deg", type=cc.finite_float(-180, 180, "deg"), default=0.0, help="HeadPitch [deg] (default: 0)")
    vw.add_argument("--posture", default="walkingStand", help="posture to stand in (default: walkingStand)")
    vw.add_argument("--camera-offset-deg", type=cc.finite_float(-45, 45, "deg"), nargs=3, default=None, metavar=("ROLL", "TILT", "PAN"),
                    help="inject a mounting error of this camera [deg] (default: none)")
    _robot_options(vw)
    vw.set_defaults(func=_view)

    tp = s.add_parser("template", help="leg motor currents with both feet fixed in the calibration template")
    tp.add_argument("--settle", type=cc.nonneg_float("s", 600), default=1.5, help="settling time before averaging [s] (default: 1.5)")
    tp.add_argument("--average", type=cc.positive_float("s", 600), default=0.5, help="averaging time [s] (default: 0.5)")
    _robot_options(tp, offsets_required=True, seed_help="seed of the sensor noise")
    tp.set_defaults(func=_template)

    gu = s.add_parser("getup", help="get-up trials from the front, back or a side (keyframe motions, naokit.sim.getup)")
    gu.add_argument("--from", dest="side", required=True, help="front, back, left or right: how the robot is laid down")
    gu.add_argument("--trials", type=cc.int_range(1, 1000), default=10, help="number of trials, seeds S..S+N-1 (default: 10)")
    gu.add_argument("--seed", type=cc.seed, default=1, help="seed of the first trial (default: 1)")
    gu.add_argument("--json", action="store_true", help="print one JSON object")
    add_realism_args(gu, "realistic")
    gu.set_defaults(func=_getup)

    from naokit.sim.lola_server import register_cli as _register_serve_lola

    _register_serve_lola(s)  # naokit sim serve-lola (naokit.sim.lola_server)


def _stand(args) -> int:
    from naokit.cli import emit
    from naokit.sim.stand import run_stand

    faults = parse_offsets(args.offsets, args.sigma_deg, args.seed)
    r = run_stand(args.seconds, faults, seed=args.seed, posture=args.posture, body=args.body)
    out = {"fell": r.fell, "realtime_factor": round(r.realtime_factor, 2),
           "min_torso_height_m": round(r.min_torso_height_m, 5)}
    text = (f"{'FELL' if r.fell else 'stood'} for {r.seconds:.1f} s simulated ({args.posture}); "
            f"real-time factor {r.realtime_factor:.1f}x wall ({r.cpu_realtime_factor:.1f}x CPU); "
            f"torso height min {r.min_torso_height_m * 1000:.1f} mm, final {r.final_torso_height_m * 1000:.1f} mm; "
            f"max tilt {r.max_tilt_deg:.2f} deg")
    emit(out, args.json, text)
    return 0


def _view(args) -> int:
    import cv2

    from naokit.cli import emit
    from naokit.robot.port import JOINT_INDEX
    from naokit.robot.postures import posture
    from naokit.sim.robot import SimRobot

    out = Path(args.out)
    if out.suffix.lower() not in PNG_SUFFIXES:
        raise InputError(f"--out: expected a .png file, got {out}")
    for v, what in ((args.x, "--x"), (args.y, "--y"), (args.yaw_deg, "--yaw-deg"),
                    (args.head_yaw_deg, "--head-yaw-deg"), (args.head_pitch_deg, "--head-pitch-deg")):
        if not math.isfinite(v):
            raise InputError(f"{what}: expected a finite number")
    faults = parse_offsets(args.offsets, args.sigma_deg, args.seed)
    if args.camera_offset_deg is not None:
        if not all(math.isfinite(v) for v in args.camera_offset_deg):
            raise InputError("--camera-offset-deg: expected three finite numbers")
        faults.camera_offsets[args.camera] = tuple(math.radians(v) for v in args.camera_offset_deg)
    robot = SimRobot(faults=faults, seed=args.seed, pose=(args.x, args.y, math.radians(args.yaw_deg)),
                     posture=args.posture, body=args.body)
    q = posture(args.posture).angles
    q[JOINT_INDEX["HeadYaw"]] = math.radians(args.head_yaw_deg)
    q[JOINT_INDEX["HeadPitch"]] = math.radians(args.head_pitch_deg)
    robot.command(q)
    robot.step(50)
    img = robot.render(args.camera, args.width, args.height)
    ok, buf = cv2.imencode(".png", cv2.cvtColor(img, cv2.COLOR_RGB2BGR))
    if not ok:
        raise InputError(f"--out: could not encode {out}")
    atomic_write_bytes(out, buf.tobytes())
    res = {"out": str(out), "camera": args.camera, "width": args.width, "height": args.height,
           "mean_rgb": [round(float(c), 1) for c in img.reshape(-1, 3).mean(axis=0)]}
    emit(res, args.json, f"wrote {out} ({args.width}x{args.height}, camera {args.camera})")
    return 0


def _template(args) -> int:
    from naokit.cli import emit
    from naokit.sim.template import template_currents

    faults = parse_offsets(args.offsets, args.sigma_deg, args.seed)
    r = template_currents(faults, seed=args.seed, settle_s=args.settle, average_s=args.average, body=args.body)
    out = {"currents_A": r.currents_A, "sum_A": r.sum_A}
    rows = "\n".join(f"  {j:<14} {c:6.3f} A" for j, c in r.currents_A.items())
    from naokit.robot.port import JOINT_INDEX, LEG_JOINTS

    offs = np.degrees(faults.encoder_offsets)
    leg_idx = [JOINT_INDEX[j] for j in LEG_JOINTS]
    text = (f"template currents (standLC, {args.settle:g} s settle, {args.average:g} s mean), injected leg offsets "
            f"rms {float(np.sqrt(np.mean(offs[leg_idx] ** 2))):.2f} deg:\n{rows}\n  {'sum':<14} {r.sum_A:6.3f} A")
    emit(out, args.json, text)
    return 0


def _getup(args) -> int:
    from naokit.cli import emit
    from naokit.sim.getup import run_getup

    res = run_getup(args.side, args.trials, seed=args.seed,
                    progress=None if args.json else (lambda t: print(
                        f"  seed {t.seed}: " + (f"up after {t.time_s:.2f} s" if t.success else "FAILED"), flush=True)))
    out = res.to_json()
    med = f"{res.median_time_s:.2f} s" if res.median_time_s is not None else "-"
    emit(out, args.json, f"get-up from the {res.side}: {res.successes}/{res.trials} stood up "
                         f"(median {med}), seeds {args.seed}..{args.seed + args.trials - 1}, realism {res.realism}")
    return 0
