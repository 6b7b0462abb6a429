"""The README's headline table, built from the benchmarks' own result files (results/*.json).

Every naokit figure in the table is read out of one result table (named in the row, with the
command that produced it), so a headline is never typed by hand and never older than the result
it comes from. The "2012 report / target" column quotes the report (the specification) or the
issue's target; it is a citation, not a measurement.

    python scripts/headlines.py            # write results/headlines.json (then render_results.py)
    python scripts/headlines.py --check    # exit 1 if results/headlines.json is not what the results give

`make bench` runs it after the benchmarks; tests/test_headlines.py checks it is current.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


class Missing(Exception):
    """A result file, table, row or column a headline needs is not there."""


class Results:
    def __init__(self, folder: Path):
        self.folder = folder
        self._cache: dict[str, dict] = {}

    def result(self, bench: str) -> dict:
        if bench not in self._cache:
            p = self.folder / f"{bench}.json"
            if not p.exists():
                raise Missing(f"{p} (run `naokit bench {bench}`)")
            self._cache[bench] = json.loads(p.read_text())
        return self._cache[bench]

    def table(self, bench: str, name: str) -> dict:
        for t in self.result(bench).get("tables", []):
            if t.get("name") == name:
                return t
        raise Missing(f"results/{bench}.json: no table {name!r}")

    def cell(self, bench: str, name: str, row, column: str):
        """The cell of the row whose first cell equals `row` (or starts with it, for text)."""
        t = self.table(bench, name)
        if column not in t["columns"]:
            raise Missing(f"results/{bench}.json table {name!r}: no column {column!r}")
        j = t["columns"].index(column)
        for r in t["rows"]:
            if r[0] == row or (isinstance(row, str) and isinstance(r[0], str) and r[0].startswith(row)):
                return r[j]
        raise Missing(f"results/{bench}.json table {name!r}: no row {row!r}")

    def column(self, bench: str, name: str, column: str, rows: list | None = None) -> list:
        t = self.table(bench, name)
        if column not in t["columns"]:
            raise Missing(f"results/{bench}.json table {name!r}: no column {column!r}")
        j = t["columns"].index(column)
        return [r[j] for r in t["rows"] if rows is None or r[0] in rows]


def _num(v, fmt: str = "{}") -> str:
    return fmt.format(v) if isinstance(v, (int, float)) else str(v)


def _seeds(r: Results, bench: str) -> str:
    if bench == "walk_speed":  # the Fastest Walk's held-out seed sets (the rows the figure sums)
        t = r.table("walk_speed", "fastest")
        return ", ".join(str(row[0]).split("seeds ")[-1] for row in t["rows"] if "tuning" not in str(row[0]))
    s = r.result(bench).get("seeds")
    if isinstance(s, list):
        return ", ".join(map(str, s)) if len(s) <= 4 else f"{s[0]}..{s[-1]}"
    if isinstance(s, dict):
        return "; ".join(f"{k} {v}" for k, v in s.items())
    return str(s) if s is not None else "-"


# (system, what is measured, bench, how to read naokit's figure, report / target)
Row = tuple[str, str, str, Callable[[Results], str], str]


def _day(col: str) -> Callable[[Results], str]:
    """One figure per robot of the day bench (its summary row "all" left out); text cells are
    cut at their first " (" (the detail stays in the day's own table)."""
    def read(r: Results) -> str:
        seeds = r.column("day_bench", "day", "robot seed")
        values = r.column("day_bench", "day", col)
        return ", ".join(f"robot {s}: {_num(v).split(' (')[0]}" for s, v in zip(seeds, values, strict=True)
                         if isinstance(s, int))

    return read


def _lines(r: Results) -> str:
    b, row = "camera_lines_bench", "field lines, hulks9"
    return (f"median {r.cell(b, 'methods', row, 'median RMS error [deg]')} deg RMS (max "
            f"{r.cell(b, 'methods', row, 'max RMS error [deg]')}), worst offset "
            f"{r.cell(b, 'methods', row, 'worst offset error [deg]')} deg, {r.cell(b, 'methods', row, 'robots')} robots; "
            f"report's 5-parameter EA {r.cell(b, 'methods', 'report', 'median RMS error [deg]')} deg")


def _chessboard(r: Results) -> str:
    b, m, c = "camera_chessboard", "methods", "median RMS error [deg]"
    person, exact = "chessboard, MuJoCo shots, person-placed, robot pose fitted", "chessboard, MuJoCo shots, exact placement"
    return (f"person-placed boards: {r.cell(b, m, person, 'calibrated')} robots calibrated, median "
            f"{r.cell(b, m, person, c)} deg RMS; exact placement (floor) {r.cell(b, m, exact, c)} deg; old homography "
            f"shots {r.cell(b, m, 'chessboard LSQ, homography', c)} deg")


def _lowbudget(r: Results) -> str:
    t = "lowbudget_f1"
    return (f"{r.cell('camera_lowbudget', t, 'cobyqa', 'median')} of the optimum (default) vs "
            f"{r.cell('camera_lowbudget', t, 'es-3+9', 'median')} (report's (3+9)-EA)")


def _legs_fresh(r: Results) -> str:
    b, t, c = "legs_fresh", "variants", "RMS error, all 11 [deg]"
    loads, sweep = "soles' loads (FSR)", "currents along the patterns"
    return (f"straight template {r.cell(b, t, 'straight template only', c)} -> + knees bent, soles' loads "
            f"{r.cell(b, t, loads, c)} (worst robot {r.cell(b, t, loads, 'worst robot [deg]')}; current sweeps "
            f"{r.cell(b, t, sweep, c)}) deg RMS")


def _straight(r: Results) -> str:
    t = "deviation"
    c = "mean |dev| [deg/mm]"
    p = r.cell("realism_straight", "test", r.table("realism_straight", "test")["rows"][0][0], "Welch p")
    return (f"zero {r.cell('realism_straight', t, 'zero', c)}, factory {r.cell('realism_straight', t, 'factory', c)}, "
            f"calibrated {r.cell('realism_straight', t, 'calibrated', c)} deg/mm (calibrated < factory: p {p})")


def _falls(r: Results) -> str:
    runs = r.cell("walk_falls", "falls", "forward 350", "runs")
    return f"{r.cell('walk_falls', 'falls', 'forward 350', 'falls')} falls in {runs} runs of 30 s"


def _fastest(r: Results) -> str:
    f = "fastest"  # every held-out seed set's row (walk_speed --fastest-seeds), medians per set
    t = r.table("walk_speed", f)
    c = {k: t["columns"].index(k) for k in ("finished", "runs", "falls", "median time [s]")}
    rows = [row for row in t["rows"] if "tuning" not in str(row[0])]  # sets the engine was tuned on: not a headline
    total = {k: sum(row[c[k]] for row in rows) for k in ("finished", "runs", "falls")}
    medians = " / ".join(f"{row[c['median time [s]']]}" for row in rows)
    return f"{total['finished']}/{total['runs']} finished, {total['falls']} falls, median {medians} s"


def _push(r: Results) -> str:
    t = r.table("walk_push", "push_sets")  # the default engine on every seed set (the first: the classic 1000..1019)
    return ", ".join(f"{row[-1]} ({str(row[0]).split(',')[0]})" for row in t["rows"]) + " survived"


def _guard(r: Results) -> str:
    falls = (r.cell("behavior_guard", "pushes", "all", "falls without"), r.cell("behavior_guard", "pushes", "all", "falls with"))
    sp = r.table("behavior_guard", "speed")
    loss = max(row[sp["columns"].index("speed loss [%]")] for row in sp["rows"])  # the worst undisturbed speed
    level = r.result("behavior_guard").get("headline")
    return ((f"{level}: " if level else "") + f"falls {falls[0]} -> {falls[1]} of "
            f"{r.cell('behavior_guard', 'pushes', 'all', 'trials')} pushed walks, speed loss {loss} %")


def _getup(r: Results) -> str:
    g = "getup"
    return " / ".join(f"{side} {r.cell('sim_getup', g, side, 'successes')}/{r.cell('sim_getup', g, side, 'trials')}"
                      for side in ("front", "back"))


def _odometry_groups(r: Results, table: str, before: str, after: str, halved: str) -> str:
    """Per robot group (hard cases apart, the ", all" row left out): median before -> after, halved."""
    t = r.table("walk_odometry_lut", table)
    c = t["columns"]
    i, j, h = c.index(before), c.index(after), c.index(halved)
    return "; ".join(f"{row[0]} {row[1]}: median {row[i]} -> {row[j]} deg, halved {row[h]}"
                     for row in t["rows"] if not row[0].endswith(", all"))


def _lut(r: Results) -> str:
    return _odometry_groups(r, "summary", "without table [deg]", "with table [deg]", "halved")


def _gyro(r: Results) -> str:  # the same walks, the rotation from the gyro
    return _odometry_groups(r, "rotation_summary", "odometry (legs) [deg]", "gyro rotation [deg]", "gyro halved")


def _game(r: Results) -> str:
    c = "real-time factor (per CPU s)"
    return (f"4 v 4 {r.cell('game_realtime', 'realtime', '4 v 4', c)}x, 7 v 7 "
            f"{r.cell('game_realtime', 'realtime', '7 v 7', c)}x real time per CPU second")


def _game_falls(r: Results) -> str:
    c = "falls per robot-minute"
    return (f"{r.cell('game_falls', 'falls', 'smooth', c)} falls per robot-minute with the smooth speed control vs "
            f"{r.cell('game_falls', 'falls', 'full', c)} at the engine's full speed")


def _plan(r: Results) -> str:
    c = "median cpu ms"
    return (f"RRT {r.cell('plan_blocked', 'blocked', 'rrt', c)} ms vs OMPL RRTConnect "
            f"{r.cell('plan_blocked', 'blocked', 'ompl_RRTConnect', c)} ms per plan (CPU, median, blocked scenes)")


def _servo(r: Results) -> str:
    t = r.table("servo_step_bench", "steps")
    j = t["columns"].index("faster [%]")
    bench = [row[j] for row in t["rows"] if row[1] == "bench"]
    return f"FFPID settles {min(bench)}-{max(bench)} % faster than PID (same gains)"


def _executor(r: Results) -> str:
    c = "speed-up"
    return (f"TestBench {r.cell('executor_speedup', 'speedup', 'TestBench subset', c)}x, walk-tuning generation "
            f"{r.cell('executor_speedup', 'speedup', 'walk-tuning generation', c)}x (machine ceiling "
            f"{r.cell('executor_speedup', 'speedup', 'reference', c)}x)")


def _decide(r: Results) -> str:
    return (f"fastest robot picked {r.cell('behavior_decide_sim', 'sim', 0.0, 'weight (sim)')} (weight) vs "
            f"{r.cell('behavior_decide_sim', 'sim', 0.0, 'distance-only (sim)')} (distance only), no pose noise")


ROWS: list[Row] = [
    ("Camera settings (3.1)", "fraction of the reference optimum after the day", "day_bench",
     _day("camera settings: of optimum"), ">= 95 %"),
    ("Camera settings (3.1)", "f1 after 100 evaluations, held-out venues", "camera_lowbudget", _lowbudget,
     "report: (3+9)-EA best of its TestBench"),
    ("Camera matrix (3.2), field lines", "offset error, held-out robots, MuJoCo-rendered shots, realistic sensors, "
     "one pose, planned sweep", "camera_lines_bench",
     _lines, "<= 0.1 deg RMS, <= 0.25 deg worst"),
    ("Camera matrix (3.2), chessboard", "offset error on MuJoCo-rendered shots, robots of the line bench",
     "camera_chessboard", _chessboard, "report: chessboards + a 5-parameter EA; target: the honest floor, reported"),
    ("Camera matrix in the day", "worst camera offset error per robot [deg]", "day_bench",
     _day("camera offsets: worst error [deg]"), "<= 0.1 deg each"),
    ("Leg offsets (4.3)", "RMS error over all 11 leg joints per robot [deg]", "day_bench",
     _day("leg offsets: RMS all 11 [deg]"), "<= 0.25 deg"),
    ("Leg offsets (4.3)", "second posture on fresh realistic robots", "legs_fresh", _legs_fresh,
     "report: straight template only; target <= 0.25 deg"),
    ("Straight walk (4.4)", "deviation before -> after the day", "day_bench",
     _day("walk deviation before -> after [deg/mm]"), "report: 0.0118 -> 0.0019 deg/mm; target <= 0.002"),
    ("Straight walk (4.4), realistic robot", "run-to-run: zero / factory / calibrated", "realism_straight", _straight,
     "calibrated clearly below factory"),
    ("Walking at 350 mm/s (4.1)", "falls, 30 s walks", "walk_falls", _falls, "0 falls in 20 runs"),
    ("Fastest Walk, hsl2026-small", "touchline to touchline (6 m)", "walk_speed", _fastest,
     "no fall; ideal: 6 m at 350 mm/s"),
    ("Pushes at 300 mm/s", "20 N / 0.1 s, four directions", "walk_push", _push, ">= 18/20"),
    ("Instability stop (7.1)", "falls without -> with the stop; speed loss on undisturbed walks", "behavior_guard", _guard,
     "falls halved at <= 10 % speed loss"),
    ("Get-up", "successes from front / back", "sim_getup", _getup, ">= 9/10 each"),
    ("Odometry table (4.1)", "heading error after 1 m, held-out walks", "walk_odometry_lut", _lut, "at least halved"),
    ("Odometry rotation from the gyro (default)", "the same walks: legs -> gyro heading error after 1 m",
     "walk_odometry_lut", _gyro, "report: table only"),
    ("One MuJoCo world", "whole games, every robot on the walking engine", "game_realtime", _game, "4 v 4 >= 1.0x"),
    ("Falls in games", "4 v 4, 60 s, held-out game seeds", "game_falls", _game_falls, "fewer falls, same walking"),
    ("RRT path planning (5)", "200 cluttered scenes, blocked ones", "plan_blocked", _plan,
     "report: RRT too slow to use"),
    ("Ball-approach decision (7.2)", "judged on walks in the simulator", "behavior_decide_sim", _decide,
     "report: distance only"),
    ("OpenServo FFPID (8)", "step responses, weighted lever", "servo_step_bench", _servo, "report: never built"),
    ("Scale-out", "2 workers vs serial, same results", "executor_speedup", _executor, ">= 1.7x"),
]


def build(results: Path) -> dict:
    r = Results(results)
    rows, missing = [], []
    for system, what, bench, read, ref in ROWS:
        try:
            figure = read(r)
            seeds = _seeds(r, bench)
        except Missing as exc:
            missing.append(str(exc))
            continue
        rows.append([system, what, figure, ref, seeds, f"results/{bench}.json"])
    if missing:
        raise Missing("; ".join(dict.fromkeys(missing)))
    return {"tables": [{"name": "headlines",
                        "title": "Headlines (simulator; each figure read from the named result file)",
                        "columns": ["system (report chapter)", "measured", "naokit", "2012 report / target",
                                    "seeds", "source"],
                        "rows": rows}],
            "command": "python scripts/headlines.py",
            "sources": sorted({f"results/{row[2]}.json" for row in ROWS})}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--results", default=str(ROOT / "results"), help="folder of the result JSON files")
    ap.add_argument("--check", action="store_true", help="fail when results/headlines.json is stale; write nothing")
    a = ap.parse_args(argv)
    folder = Path(a.results)
    try:
        data = build(folder)
    except Missing as exc:
        print(f"headlines: missing: {exc}", file=sys.stderr)
        return 2
    out = folder / "headlines.json"
    if a.check:
        current = json.loads(out.read_text()) if out.exists() else None
        if current != data:
            print(f"{out} is stale (run python scripts/headlines.py, then scripts/render_results.py)", file=sys.stderr)
            return 1
        print(f"{out} up to date")
        return 0
    sys.path.insert(0, str(ROOT / "src"))
    from naokit.fileio import atomic_write_json

    atomic_write_json(out, data)
    print(f"wrote {out} ({len(data['tables'][0]['rows'])} headlines)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
