"""Falls in whole games in one MuJoCo world over game seeds and variants (naokit.sim.game_falls):
every robot on its own walking engine, the own team on the real behaviour (Player, GameController
and team messages over UDP, each game on its own ports), the opponents on a chase behaviour.

A variant is a speed control of the world game (`smooth`, the default; `full`, the previous game:
the engine's limits, unshaped), optionally with walking-engine parameters:
`full/gait.startRampTime=0.6`. The games run on the executor (`--workers N`, `--ray`).
Tuning seeds of the speed control: 21-24; the headline's held-out game seeds: 31-38.

    nice .venv/bin/python benchmarks/game_falls.py [--seeds 31-38] [--variants smooth,full] [--players 4]
        [--opponents 4] [--seconds 60] [--workers 2] [--json]
"""

from __future__ import annotations

import argparse
import os

from naokit import cli_common as cc
from naokit.benchmark import run_script
from naokit.executor import add_executor_options

os.environ.setdefault("MUJOCO_GL", "egl")


def _seeds(text: str) -> list[int]:
    out: list[int] = []
    try:
        for part in text.split(","):
            a, dash, b = part.strip().partition("-")
            out += list(range(int(a), int(b) + 1)) if dash else [int(a)]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected e.g. 31-38 or 1,2,5, got {text!r}") from None
    if not out or min(out) < 0:
        raise argparse.ArgumentTypeError(f"expected non-negative game seeds, got {text!r}")
    return out


def options(ap) -> None:
    ap.add_argument("--seeds", type=_seeds, default=_seeds("31-38"), help="game seeds (default: 31-38, held out)")
    ap.add_argument("--variants", default="smooth,full",
                    help="comma-separated variants CONTROL[/group.key=value...] (default: smooth,full)")
    ap.add_argument("--players", type=cc.int_range(1, 7), default=4, help="own players (default: 4)")
    ap.add_argument("--opponents", type=cc.int_range(0, 7), default=4, help="opponents (default: 4)")
    ap.add_argument("--seconds", type=cc.positive_float("s", 3600), default=60.0, help="game time (default: 60)")
    add_executor_options(ap)


def run(a, progress) -> dict:
    from naokit.sim.game_falls import bench_game_falls
    from naokit.walk.bench import run_on_executor

    variants = [v.strip() for v in a.variants.split(",") if v.strip()]
    return run_on_executor(a, len(variants) * len(a.seeds), lambda ex: bench_game_falls(
        variants, a.seeds, a.players, a.opponents, a.seconds, executor=ex, progress=True))


if __name__ == "__main__":
    raise SystemExit(run_script(__doc__, options, run, seed_default=None))
