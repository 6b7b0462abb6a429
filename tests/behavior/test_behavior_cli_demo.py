"""CLI commands and the simulated game demo (real UDP on loopback, ephemeral ports)."""

from __future__ import annotations

import json

import pytest

from naokit.behavior.demo import run_game
from naokit.cli import main
from naokit.net.udp import UdpEndpoint


def _port():
    ep = UdpEndpoint("127.0.0.1", 0)
    p = ep.port
    ep.close()
    return p


def test_decide_bench_json_small(capsys):
    assert main(["behavior", "decide-bench", "--scenes", "12", "--seed", "3", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) >= {"weight_pick_rate", "distance_pick_rate", "by_noise"}
    assert len(out["by_noise"]) == 5 and 0.0 <= out["weight_pick_rate"] <= 1.0


def test_weight_command_and_bad_input(capsys):
    assert main(["behavior", "weight", "--pose", "1200,0,0", "--ball", "2000,0", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["kick"]["kind"] in ("left_foot", "right_foot")
    assert main(["behavior", "weight", "--pose", "1,2", "--ball", "0,0"]) == 2
    assert "--pose" in capsys.readouterr().err


def test_config_write_and_use(tmp_path, capsys):
    p = tmp_path / "behavior.toml"
    assert main(["behavior", "config", "--write", str(p)]) == 0
    assert "[approach]" in p.read_text()
    assert main(["behavior", "weight", "--pose", "0,0,0", "--ball", "1000,0", "--config", str(p)]) == 0
    p.write_text("[approach]\nw_distance = nan\n")
    assert main(["behavior", "weight", "--pose", "0,0,0", "--ball", "1000,0", "--config", str(p)]) == 2
    assert "w_distance must be a finite number" in capsys.readouterr().err


def test_game_demo_three_players(tmp_path):
    res = run_game(players=3, seconds=30.0, seed=2, out_dir=tmp_path, gc_port=_port(), return_port=_port(),
                   team_port_override=_port(), penalty_at=16.0, render=False)
    assert res.gc_packets_sent == 61 and all(n == res.gc_packets_sent for n in res.gc_packets_received)
    assert res.return_packets_received > 0 and sum(res.team_messages_sent) > 0
    assert all(r > 0 for r in res.team_messages_received)
    assert res.states_seen[:4] == ["initial", "ready", "set", "playing"]
    assert res.longest_double_chase <= 1.0  # hand-over time
    # event-driven: far fewer messages than a 2 Hz periodic sender would use
    assert sum(res.team_messages_sent) < 3 * 30 * 2 / 2


@pytest.mark.parametrize("rules, version", [("hsl2026", 19), ("spl2025", 18)])
def test_game_speaks_the_leagues_gamecontroller_by_default(tmp_path, rules, version):
    """Without --gc-version the stand-in sends the version of the league whose team-message rules
    the config names (HSL 2026: 19, 198-byte packets; SPL 2025: 18, 118 bytes), and every robot
    accepts every packet of it (the receivers check the header's version and length)."""
    from naokit.behavior.config import BehaviorConfig
    from naokit.net import gamecontrol as gc
    from naokit.net.gc_versions import version_for_league

    assert version_for_league(rules) == version
    cfg = BehaviorConfig()
    cfg.team.message_rules = rules
    res = run_game(players=2, seconds=16.0, seed=2, out_dir=tmp_path, gc_port=_port(), return_port=_port(),
                   team_port_override=_port(), render=False, cfg=cfg)
    assert res.gc_version == version and gc.LAYOUTS[version].size == (198 if version == 19 else 118)
    assert res.gc_packets_sent > 0 and all(n == res.gc_packets_sent for n in res.gc_packets_received)
    assert version_for_league("hsl2026-small") == 19 and version_for_league("spl2025") == 18


def test_game_cli_bad_players():
    assert main(["game", "--players", "9"]) == 2


@pytest.mark.slow
def test_game_cli_renders(tmp_path, capsys):
    assert main(["game", "--players", "3", "--seconds", "20", "--out", str(tmp_path), "--gc-port", str(_port()),
                 "--return-port", str(_port()), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert (tmp_path / "game.gif").stat().st_size > 1000 and (tmp_path / "game.png").exists()
    assert out["players"] == 3


@pytest.mark.slow
def test_decision_target_on_300_scenes():
    from naokit.behavior.decide_bench import run_decide_bench

    res = run_decide_bench(300, seed=11)
    assert res.weight_pick_rate >= 0.95
    assert all(n.weight_pick_rate > n.distance_pick_rate for n in res.by_noise)


@pytest.mark.slow
def test_fit_walk_on_simulator():
    from naokit.behavior.walkfit import fit_walk

    fit = fit_walk(seconds=5.0)
    assert fit.available
    for k in ("v_forward", "v_side", "v_turn"):
        assert 0.3 * fit.requested[k] < fit.measured[k] <= 1.1 * fit.requested[k]


@pytest.mark.slow
def test_guard_bench_runs_on_simulator(tmp_path):
    from naokit.behavior.guard_bench import run_guard_bench

    res = run_guard_bench(trials=2, seconds=4.0, seed=1, out_dir=tmp_path, free_trials=1)
    assert res.available and [r.direction for r in res.rows] == ["from the right", "from the left"]
    assert res.trials == 2 and res.falls_without == sum(r.falls_without for r in res.rows)
    assert res.free_falls_without == 0 and res.speed_without > 0.2  # an undisturbed 300 mm/s walk
    pushes = next(t for t in res.tables if t["name"] == "pushes")  # the headline level per direction
    assert pushes["rows"][-1][:4] == ["all", 2, res.falls_without, res.falls_with]
    assert (tmp_path / "guard_trace.png").exists()
