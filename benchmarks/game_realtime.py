"""Real-time factor of a whole game in one MuJoCo world (`naokit game --sim --players N
--opponents M`, naokit.sim.world_game): every robot on its own walking engine (50 Hz), one
mj_step for all robots (2 ms), the own team on the real behaviour with GameController and team
messages over UDP, the opponents on a chase behaviour.

Reports simulated seconds per wall-clock second and per CPU second of this single-threaded
process (time.process_time), the walking engines' share of the CPU, falls, get-ups and the time
robots spent in physical contact. The wall-clock figure depends on the machine's load (the
development machine has 2 cores shared with other jobs); the CPU figure is the one to compare.

    nice .venv/bin/python benchmarks/game_realtime.py [--seconds 60] [--configs 4v4,7v7] [--seed 1] [--json]
"""

from __future__ import annotations

import os
import platform
import warnings

from naokit import cli_common as cc
from naokit.benchmark import run_script, tables_text
from naokit.errors import InputError

os.environ.setdefault("MUJOCO_GL", "egl")


def _configs(text: str) -> list[tuple[int, int]]:
    out = []
    for part in text.split(","):
        try:
            a, b = part.lower().split("v")
            out.append((int(a), int(b)))
        except ValueError:
            raise InputError(f"--configs: expected e.g. 4v4,7v7, got {text!r}") from None
    return out


def options(ap) -> None:
    ap.add_argument("--seconds", type=cc.positive_float("s", 3600), default=60.0,
                    help="simulated game time per configuration (default: 60)")
    ap.add_argument("--configs", default="4v4,7v7", help="players v opponents, comma separated (default: 4v4,7v7)")


def run(a, progress) -> dict:
    from naokit.sim.world_game import run_world_game

    rows, runs = [], []
    load = round(os.getloadavg()[0], 1)  # the machine's 1-min load at the start: wall figures need a quiet machine
    for players, opponents in _configs(a.configs):
        progress(f"{players} v {opponents}: {a.seconds:g} s simulated ...")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)
            r = run_world_game(players, opponents, a.seconds, seed=a.seed)
        d = r.to_json()
        d.pop("per_robot")
        runs.append(d)
        rows.append([f"{players} v {opponents}", r.robots, r.seconds, r.realtime_factor, r.cpu_realtime_factor,
                     round(100 * r.engine_cpu_share), r.falls, r.getups, r.robot_contact_s, f"{r.goals_own}:{r.goals_opponent}"])
    head = next((x for x in runs if x["players"] == 4 and x["opponents"] == 4), runs[0])
    return {
        "machine": platform.processor() or platform.machine(), "cpus": os.cpu_count(), "load_average_at_start": load,
        "scene_set": "hsl2026-small field, own team (Player) v opponents (chase), kick-off positions",
        "seeds": str(a.seed), "seconds": a.seconds, "runs": runs,
        "target": "4 v 4 >= 1.0x real time", "target_met_cpu": head["cpu_realtime_factor"] >= 1.0,
        "target_met_wall": head["realtime_factor"] >= 1.0,
        "tables": [{"name": "realtime", "title": f"Whole games in one MuJoCo world, {a.seconds:g} s simulated each "
                                                 f"(seed {a.seed}; {os.cpu_count()} cores, load average {load} at the start)",
                    "columns": ["game", "robots", "simulated [s]", "real-time factor (wall)",
                                "real-time factor (per CPU s)", "engines' CPU share [%]", "falls", "get-ups",
                                "robots in contact [s]", "goals"],
                    "rows": rows}],
    }


if __name__ == "__main__":
    raise SystemExit(run_script(__doc__, options, run, tables_text, seed_default=1))
