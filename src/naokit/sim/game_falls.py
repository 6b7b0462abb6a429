"""Falls in whole games in one MuJoCo world, over seeds and variants (`benchmarks/game_falls.py`).

Each job is one `naokit.sim.world_game.run_world_game` (by default 4 v 4, 60 s, on hsl2026-small)
with its own UDP ports, so games can run side by side on the executor without hearing each
other. A variant is a speed control (`world_game.SPEED_CONTROLS`: how the path controller's
speeds become walking-engine requests) optionally followed by changes to it (``speed.forward``,
``speed.turn_coupling`` 0/1, ``speed.turn_filter``: `naokit.plan.walkmodel.SpeedShaping`) and to
the walking-engine parameters: ``smooth``, ``full``, ``full/gait.startRampTime=0.6``,
``full/speed.forward=0.3`` (several ``/group.key=value`` allowed).

Per variant: falls of all robots and of the own team, falls per robot-minute, get-ups, the
distance the robots walked (a variant that falls less by walking less shows it here), goals, and
what the robots were doing in the second before each fall (`world_game.FallRecord.cause`).
"""

from __future__ import annotations

from collections import Counter

from naokit.errors import InputError

CAUSES = ("contact", "stopping", "turning at speed", "fast", "other")


def parse_variant(text: str) -> tuple[str, dict]:
    """'CONTROL[/group.key=value...]' -> (control, {group: {key: value}}), values checked by the
    walk-parameter validation (group "speed": the speed control's fields)."""
    from naokit.sim.world_game import SPEED_CONTROLS
    from naokit.walk.params import params_from_dict

    control, *sets = [p.strip() for p in text.strip().split("/")]
    if control not in SPEED_CONTROLS:
        raise InputError(f"variant {text!r}: the speed control must be one of {', '.join(SPEED_CONTROLS)}")
    table: dict = {}
    for item in sets:
        key, eq, value = item.partition("=")
        group, dot, name = key.strip().partition(".")
        if not (eq and dot and group and name):
            raise InputError(f"variant {text!r}: expected /group.key=value, got {item!r}")
        try:
            table.setdefault(group, {})[name] = float(value)
        except ValueError:
            raise InputError(f"variant {text!r}: {key} must be a number, got {value!r}") from None
    shaping(control, table.get("speed", {}), text)
    params_from_dict({g: t for g, t in table.items() if g != "speed"}, where=f"variant {text!r}")
    return control, table


def shaping(control: str, changes: dict, text: str = ""):
    """The speed control `control` with `changes` ({field: value}) applied."""
    import dataclasses

    from naokit.plan.walkmodel import SpeedShaping
    from naokit.sim.world_game import SPEED_CONTROLS

    fields = {f.name for f in dataclasses.fields(SpeedShaping)}
    for key in changes:
        if key not in fields:
            raise InputError(f"variant {text!r}: unknown field speed.{key} (expected one of {', '.join(sorted(fields))})")
    if "turn_coupling" in changes:
        changes = changes | {"turn_coupling": bool(changes["turn_coupling"])}
    return dataclasses.replace(SPEED_CONTROLS[control], **changes)


def play_one(variant: str, seed: int, players: int, opponents: int, seconds: float) -> dict:
    """One game (an executor job): its falls, causes, distance and goals."""
    import warnings

    from naokit.net.udp import free_udp_port
    from naokit.sim.world_game import run_world_game
    from naokit.walk.params import params_from_dict

    control, table = parse_variant(variant)
    walk = {g: t for g, t in table.items() if g != "speed"}
    params = params_from_dict(walk) if walk else None
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        r = run_world_game(players, opponents, seconds, seed=seed, speed_control=shaping(control, table.get("speed", {})),
                           walk_params=params,
                           gc_port=free_udp_port(), return_port=free_udp_port(),
                           team_port_override=free_udp_port())
    causes = Counter(f.cause for f in r.fall_records)
    return {"variant": variant, "seed": seed, "falls": r.falls, "getups": r.getups,
            "own_falls": sum(s.falls for s in r.per_robot if s.team == "own"),
            "distance_m": round(sum(s.distance_m for s in r.per_robot), 2), "goals": [r.goals_own, r.goals_opponent],
            "kicks": r.kicks, "robot_contact_s": r.robot_contact_s, "causes": {c: causes.get(c, 0) for c in CAUSES},
            "falls_at": [[f.t, f.team, f.player, f.cause] for f in r.fall_records],
            "cpu_realtime_factor": r.cpu_realtime_factor}


def bench_game_falls(variants: list[str], seeds: list[int], players: int = 4, opponents: int = 4,
                     seconds: float = 60.0, executor=None, progress=None) -> dict:
    from naokit.executor import Job, run_jobs

    if not variants or not seeds:
        raise InputError("game falls: give at least one variant and one seed")
    if len(set(variants)) != len(variants) or len(set(seeds)) != len(seeds):
        raise InputError("game falls: each variant and each seed once")
    for v in variants:
        parse_variant(v)
    jobs = [Job(f"{v}/{s}", play_one, (v, s, players, opponents, seconds), seed=s) for v in variants for s in seeds]
    sweep = run_jobs(jobs, executor, progress=progress or False, close=False)
    if sweep.failures:
        f = sweep.failures[0]
        raise RuntimeError(f"game {f['key']} failed: {f['error']}")
    games = sweep.results
    robot_min = (players + opponents) * seconds / 60.0
    rows, cause_rows, per_seed = [], [], []
    summary = {}
    for v in variants:
        g = [x for x in games if x["variant"] == v]
        falls = sum(x["falls"] for x in g)
        dist = sum(x["distance_m"] for x in g)
        summary[v] = {"games": len(g), "falls": falls, "own_falls": sum(x["own_falls"] for x in g),
                      "falls_per_robot_minute": round(falls / (robot_min * len(g)), 3),
                      "metres_per_robot_minute": round(dist / (robot_min * len(g)), 2)}
        rows.append([v, len(g), falls, summary[v]["own_falls"], falls - summary[v]["own_falls"],
                     summary[v]["falls_per_robot_minute"], sum(x["getups"] for x in g),
                     summary[v]["metres_per_robot_minute"], sum(x["goals"][0] + x["goals"][1] for x in g)])
        cause_rows.append([v] + [sum(x["causes"][c] for x in g) for c in CAUSES])
        per_seed.append([v] + [next(x["falls"] for x in g if x["seed"] == s) for s in seeds])
    game = f"{players} v {opponents}, {seconds:g} s"
    contiguous = len(seeds) > 1 and seeds == list(range(seeds[0], seeds[-1] + 1))
    seed_text = f"{seeds[0]}-{seeds[-1]}" if contiguous else ",".join(map(str, seeds))
    return {
        "scene_set": f"hsl2026-small field, {game}, own team (Player) v opponents (chase), kick-off positions",
        "seeds": seed_text, "variants": variants, "summary": summary, "games": games,
        "tables": [
            {"name": "falls", "title": f"Falls in whole games ({game}, game seeds {seed_text}, every robot on its "
                                       f"own walking engine)",
             "columns": ["variant", "games", "falls", "own team", "opponents", "falls per robot-minute", "get-ups",
                         "walked [m per robot-minute]", "goals"], "rows": rows},
            {"name": "causes", "title": "What the robot was asked to do in the second before it fell",
             "columns": ["variant", *CAUSES], "rows": cause_rows},
            {"name": "seeds", "title": "Falls per game seed", "columns": ["variant", *map(str, seeds)],
             "rows": per_seed},
        ],
    }
