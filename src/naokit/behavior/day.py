"""Day stage "behavior": the ball-approach decision benchmark on 150 seeded scenes, a short
simulated game with a GameController stand-in and team messages on loopback (ephemeral
ports, so it never collides with a real GameController), and a codec self-check of every
supported GameController version. Takes about 10-20 s of CPU."""

from __future__ import annotations

from pathlib import Path

from naokit.behavior.decide_bench import run_decide_bench
from naokit.behavior.demo import run_game
from naokit.net import gamecontrol as gc
from naokit.net.udp import free_udp_port


def run_day_stage(out_dir: Path, seed: int) -> dict:
    bench = run_decide_bench(150, seed=seed, noise_levels=((0.0, 0.0), (0.25, 10.0), (0.5, 20.0)))
    game = run_game(players=3, seconds=30.0, seed=seed, out_dir=Path(out_dir) / "behavior",
                    gc_port=free_udp_port(), return_port=free_udp_port(), team_port_override=free_udp_port(),
                    penalty_at=16.0)
    codec = {}
    for v in gc.SUPPORTED_VERSIONS:
        data = gc.encode(gc.make_packet(v, (5, 6), state=3))
        codec[v] = len(data) == gc.LAYOUTS[v].size and gc.decode(data).state_name == "playing"
    return {
        "summary": (f"decision {bench.weight_pick_rate:.1%} vs distance-only {bench.distance_pick_rate:.1%} "
                    f"({bench.scenes} scenes); game: {game.summary}; codecs v12-19 {'ok' if all(codec.values()) else 'FAILED'}"),
        "decide_bench": {"weight_pick_rate": bench.weight_pick_rate, "distance_pick_rate": bench.distance_pick_rate,
                         "by_noise": [vars(n) for n in bench.by_noise]},
        "game": {k: v for k, v in vars(game).items()},
        "codec_versions_ok": codec,
    }
