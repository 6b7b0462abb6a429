"""2026 walking speed benchmark: falls and achieved speed at 350 / 400 mm/s forward,
133 mm/s sideways and 80 deg/s turning (20 runs of 30 s each), and the HSL Fastest Walk test
across the hsl2026-small field (touchline to touchline, 6 m) on 10 seeds.

    nice .venv/bin/python benchmarks/walk_speed.py [--runs 20] [--seconds 30] [--fastest-runs 10]
        [--fastest-seeds 5000,7000] [--fastest-speed MM_S]
        [--seed 1] [--realism ideal|realistic] [--workers N | --ray [ADDRESS]] [--json]

Seeds are held out from the speed experiments that chose the defaults (robot seeds 201-204,
301-308, 2000-2009): the falls runs use robot seeds 1000 x seed + i (i = 0..runs-1), the
Fastest Walk runs B x seed + i for each first seed B of `--fastest-seeds` (default 5000; 6000-6009
and 7000-7009 are tuning seeds - 7000-7009 was held out until seed 7005's fall was traced, its row
says "(tuning seeds)"; 8000-8009 is the fresh held-out set of the swing timing). The runs are executor jobs (`--workers`, `--ray`). Scene:
the request walks start at `naokit.walk.run.CLEAR_LANE_START` (-5, 3), clear of the goal posts;
the Fastest Walk crosses the field at x = -2 m. Takes ~25 min of CPU with the defaults: run it
with nice.
"""

from __future__ import annotations

import argparse
import statistics

from naokit import cli_common as cc
from naokit.benchmark import run_script
from naokit.executor import Job, add_executor_options
from naokit.sim.realism import add_arguments, context_from_args, from_args
from naokit.walk.bench import FALL_CASES, _sweep, bench_falls, run_on_executor
from naokit.walk.fastest import IDEAL_SPEED, fastest_walk

CASES = ("forward 350 mm/s", "forward 400 mm/s", "sideways 133 mm/s", "turning 80 deg/s")


def _fastest_job(seed: int, speed: float | None) -> dict:
    return fastest_walk(seed=seed, speed=speed).to_json()


TUNING_BASES = (6000, 7000)  # Fastest Walk seed sets looked at while tuning (7000-7009: seed 7005's fall)


def _fastest_row(fw: list[dict], first: int) -> list:
    times = [r["time_s"] for r in fw if r["finished"]]
    tag = " (tuning seeds)" if first in TUNING_BASES else ""
    return [f"hsl2026-small, seeds {first}-{first + len(fw) - 1}{tag}", round(fw[0]["requested_mm_s"]), len(fw),
            sum(r["fell"] for r in fw), sum(r["finished"] for r in fw),
            round(statistics.median(times), 2) if times else None, round(max(times), 2) if times else None,
            round(fw[0]["distance_m"] / statistics.median(times) * 1000.0) if times else None,
            round(fw[0]["ideal_time_s"], 2)]


def run(runs: int, seconds: float, fastest_runs: int, seed: int, progress=None, executor=None,
        fastest_bases: tuple[int, ...] = (5000,), fastest_speed: float | None = None) -> dict:
    cases = [c for c in FALL_CASES if c[0] in CASES]
    falls = bench_falls(runs, seconds, seed, cases, progress=progress, executor=executor) if runs > 0 else {"rows": []}
    firsts = [b * seed for b in fastest_bases]
    fw = _sweep([Job(f"fastest/{f + i}", _fastest_job, (f + i, fastest_speed), seed=f + i)
                 for f in firsts for i in range(fastest_runs)], executor, "Fastest Walk run")
    if progress:
        for r in fw:
            progress(f"Fastest Walk seed {r['seed']}: fell={r['fell']} time {r['time_s']}")
    rows_f = [[r["case"], r["runs"], r["seconds"], r["falls"],
               None if r["speed_error_pct_mean"] is None else round(r["speed_error_pct_mean"], 1),
               None if r["speed_error_pct_max_abs"] is None else round(r["speed_error_pct_max_abs"], 1)]
              for r in falls["rows"]]
    rows_w = [_fastest_row(fw[k * fastest_runs:(k + 1) * fastest_runs], f) for k, f in enumerate(firsts)]
    return {
        "benchmark": "walk_speed",
        "seeds": {**({"falls": f"{1000 * seed}..{1000 * seed + runs - 1}"} if runs else {}),
                  "fastest": ", ".join(f"{f}..{f + fastest_runs - 1}" for f in firsts),
                  "tuning (excluded)": "201-204, 301-308, 2000-2009, 3000-3019, 6000-6009, 7000-7009"},
        "scene_set": "straight request walks from (-5, 3) (clear of the goal posts) on the simulator field; "
                     "Fastest Walk across hsl2026-small at x = -2 m",
        "falls": falls, "fastest": fw,
        "tables": [
            {"name": "speed", "title": f"Falls and achieved speed, {runs} runs of {seconds:.0f} s per case",
             "columns": ["case", "runs", "seconds", "falls", "speed error mean [%]", "speed error max |%|"],
             "rows": rows_f},
            {"name": "fastest", "title": f"Fastest Walk (touchline to touchline), ideal = 6 m at {IDEAL_SPEED * 1000:.0f} mm/s",
             "columns": ["field", "request [mm/s]", "runs", "falls", "finished", "median time [s]", "max time [s]",
                         "median speed [mm/s]", "ideal time [s]"],
             "rows": rows_w},
        ],
    }


def _bases(text: str) -> tuple[int, ...]:
    try:
        out = tuple(int(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated seeds, got {text!r}") from None
    if not out or any(v < 0 for v in out):
        raise argparse.ArgumentTypeError(f"seeds must be >= 0, got {text!r}")
    return out


def options(ap) -> None:
    ap.add_argument("--runs", type=cc.nonneg_int(10000), default=20,
                    help="runs per falls case (0 = Fastest Walk only)")
    ap.add_argument("--seconds", type=cc.positive_float("s", 3600), default=30.0, help="seconds per falls run")
    ap.add_argument("--fastest-runs", type=cc.positive_int(10000), default=10, help="Fastest Walk runs per seed set")
    ap.add_argument("--fastest-seeds", type=_bases, default=(5000,),
                    help="comma-separated first robot seeds of the Fastest Walk seed sets (x --seed), one table "
                         "row each (default 5000; e.g. 5000,7000)")
    ap.add_argument("--fastest-speed", type=cc.positive_float("mm/s", 1000), default=None,
                    help="Fastest Walk request [mm/s] (default: the test's default, naokit.walk.fastest.FASTEST_SPEED)")
    add_executor_options(ap)
    add_arguments(ap, default="realistic")


def _main(a, progress) -> dict:
    with context_from_args(a):
        n = a.runs * len(CASES) + a.fastest_runs * len(a.fastest_seeds)
        speed = None if a.fastest_speed is None else a.fastest_speed / 1000.0
        res = run_on_executor(a, n, lambda ex: run(a.runs, a.seconds, a.fastest_runs, a.seed, progress, ex,
                                                   a.fastest_seeds, speed))
    return res | {"realism": from_args(a).to_json()}


def _text(res: dict) -> str:
    out = []
    for t in res["tables"]:
        out += [t["title"], " | ".join(t["columns"])] + [" | ".join(str(v) for v in row) for row in t["rows"]]
    return "\n".join(out)


if __name__ == "__main__":
    raise SystemExit(run_script(__doc__, options, _main, _text))
